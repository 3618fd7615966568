"""The twin parts of `barntwin simulate`: the plant mismatch, sensors, forecast and barn estimator
of ``--uncertainty seed=N``, ``--estimator`` and ``--fault``."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from models.climate.factors import FACTOR_NAMES
from models.control.forecast import make_forecast
from models.engine.faults import SENSOR_KINDS, Fault, parse_fault, sensor_drift
from models.engine.plant import Plant
from models.engine.sensor import SensorStage
from models.engine.uncertainty import SENSOR_SIGMA, draw_mismatch, draw_sensor_bias, mismatched_spec
from models.episode.config import UNCERTAINTY_PRESETS
from models.estimation.estimator import BarnEstimator, estimator_params
from models.estimation.trace import TracedEstimator

_UNCERTAIN = UNCERTAINTY_PRESETS["uncertain"]


@dataclass
class TwinParts:
    """The closed loop's plant, sensor stage, forecast (None: perfect) and estimator, with the
    plant's true factors and fault for the trace."""

    plant: Plant
    sensor: SensorStage | None
    forecast: object
    estimator: TracedEstimator | None
    factors: dict
    fault: Fault | None

    def trace_columns(self, n: int) -> pd.DataFrame:
        """est_* and fault columns of the estimator (none without one) and plant_f_* of the plant:
        the drawn factors, the fan factor times a fan fault's from its step on."""
        cols = {}
        for name in FACTOR_NAMES:
            v = np.full(n, float(self.factors.get(name, 1.0)))
            if name == "fan_capacity" and self.fault is not None and self.fault.kind == "fan":
                v[self.fault.step:] *= self.fault.value
            cols[f"plant_f_{name}"] = v
        plant = pd.DataFrame(cols)
        if self.estimator is None:
            return plant
        return pd.concat([self.estimator.frame(), plant], axis=1)


def parse_seed(text: str) -> int | None:
    """The seed of 'seed=N', None for 'none' (ValueError otherwise)."""
    t = text.strip().lower()
    if t == "none":
        return None
    if t.startswith("seed=") and t[5:].isdigit():
        return int(t[5:])
    raise ValueError(f"--uncertainty {text!r}: give none or seed=N (e.g. seed=0)")


def twin_parts(spec, plant: Plant, uncertainty: str, estimator: str, fault: str | None,
               times_utc: pd.DatetimeIndex) -> TwinParts:
    """The parts of the options' closed loop (ValueError naming the option)."""
    seed = parse_seed(uncertainty)
    if estimator not in ("on", "off"):
        raise ValueError(f"--estimator {estimator!r}: give on or off")
    f = None
    if fault:
        try:
            f = parse_fault(fault, times_utc)
        except ValueError as e:
            raise ValueError(f"--fault: {e}") from None
    factors = {} if seed is None else draw_mismatch(seed, _UNCERTAIN["plant_mismatch"])
    in_plant = f if f is not None and f.kind not in SENSOR_KINDS else None
    plant = replace(plant, spec=mismatched_spec(spec, factors) if factors else plant.spec,
                    herd_factor=factors.get("herd", 1.0), fault=in_plant)
    drift = (lambda k: sensor_drift(f, k, plant.dt_s)) if f is not None and in_plant is None else None
    sensor = None
    if seed is not None or drift is not None:
        sensor = SensorStage(noise=SENSOR_SIGMA if seed is not None else None,
                             bias=draw_sensor_bias(seed) if seed is not None else None, seed=seed or 0,
                             state_from_reading=True, dt_s=plant.dt_s, drift=drift)
    forecast = None if seed is None else make_forecast(_UNCERTAIN["forecast"], seed)
    est = TracedEstimator(BarnEstimator(spec, plant.dt_s, estimator_params())) if estimator == "on" else None
    return TwinParts(plant, sensor, forecast, est, factors, f)
