"""The one closed-loop engine: plant, sensors and observation, the control step (models/engine/
step.py), recorder (models/engine/loop.py); the day cycle around it (models/engine/day.py); the
seeded uncertainty of plant and sensors in models/engine/uncertainty.py."""

from models.engine.loop import ClosedLoop
from models.engine.observe import observe
from models.engine.plant import Plant
from models.engine.recorder import Recorder
from models.engine.sensor import SensorStage
from models.engine.step import ControlStep, Estimator

__all__ = ["ClosedLoop", "ControlStep", "Estimator", "Plant", "Recorder", "SensorStage", "observe"]
