"""The twin options of `barntwin simulate` (pipelines/commands/simulate_twin.py): what each builds
and how a bad value is refused, naming the option."""

import pandas as pd
import pytest

from models.climate.spec import default_barn
from models.engine.plant import Plant
from models.engine.uncertainty import draw_mismatch
from pipelines.commands.simulate_twin import parse_seed, twin_parts

TIMES = pd.date_range("2018-07-10", periods=576, freq="300s", tz="UTC")
SPEC = default_barn()


@pytest.mark.parametrize("uncertainty, estimator, fault, says", [
    ("seed=x", "on", None, "--uncertainty"), ("seed=-1", "on", None, "--uncertainty"),
    ("none", "maybe", None, "--estimator"), ("none", "on", "fan=2@2018-07-11T08:00", "--fault"),
    ("none", "on", "door=open@2018-07-11T08:00", "--fault"),
])
def test_a_bad_value_is_refused_naming_its_option(uncertainty, estimator, fault, says):
    with pytest.raises(ValueError, match=says):
        twin_parts(SPEC, Plant(SPEC), uncertainty, estimator, fault, TIMES)


def test_seed_n_is_the_evaluations_plant_sensors_and_forecast():
    parts = twin_parts(SPEC, Plant(SPEC), "seed=3", "on", None, TIMES)
    f = draw_mismatch(3, 0.2)
    assert parts.plant.herd_factor == f["herd"]
    assert parts.plant.spec.fans.capacity_m3h == pytest.approx(SPEC.fans.capacity_m3h * f["fan_capacity"])
    assert parts.sensor is not None and parts.sensor.bias and parts.forecast is not None
    cols = parts.trace_columns(4)
    assert cols["plant_f_fan_capacity"].tolist() == [f["fan_capacity"]] * 4


def test_none_and_off_leave_the_plant_and_the_readings_alone():
    parts = twin_parts(SPEC, Plant(SPEC), "none", "off", None, TIMES)
    assert parts.plant.spec == SPEC and parts.sensor is None and parts.estimator is None
    assert parse_seed(" None ") is None and parse_seed("seed=12") == 12
