"""The fault texts of `simulate --fault` and what each does to the plant and the sensors."""

import numpy as np
import pandas as pd
import pytest

from models.engine.faults import Fault, faulty_command, parse_fault, sensor_drift

TIMES = pd.date_range("2018-07-10", periods=576, freq="300s", tz="UTC")


@pytest.mark.parametrize("text, kind, value, step", [
    ("fan=0.5@2018-07-11T12:00", "fan", 0.5, 432),
    ("damper=stuck@2018-07-10T00:05", "damper", np.nan, 1),
    ("pad=off@2018-07-11T00:00+03:30", "pad", np.nan, 246),   # 20:30 UTC the day before
    ("co2_ppm=50@2018-07-10T01:00", "co2_ppm", 50.0, 12),
])
def test_a_fault_text_gives_its_kind_value_and_first_step(text, kind, value, step):
    f = parse_fault(text, TIMES)
    assert (f.kind, f.step) == (kind, step)
    assert (np.isnan(f.value) and np.isnan(value)) or f.value == value


@pytest.mark.parametrize("text, says", [
    ("fan=1.5@2018-07-11T12:00", "fraction"), ("door=open@2018-07-11", "kind"), ("fan=0.5", "KIND=VALUE@TIME"),
    ("pad=on@2018-07-11", "'off'"), ("fan=0.5@2018-08-01", "after the run"), ("t_in_c=x@2018-07-11", "number"),
])
def test_a_bad_fault_text_is_refused_saying_why(text, says):
    with pytest.raises(ValueError, match=says):
        parse_fault(text, TIMES)


def test_a_stuck_damper_stays_and_a_failed_pump_stops_from_the_fault_on():
    u_before, u = np.array([0.5, 0.0, 0.4, 0.3, 0.0]), np.array([0.9, 0.0, 0.8, 0.9, 0.0])
    stuck, pump = Fault("damper", np.nan, 10), Fault("pad", np.nan, 10)
    np.testing.assert_array_equal(faulty_command(stuck, 9, u, u_before), u)
    assert faulty_command(stuck, 10, u, u_before)[3] == 0.3
    assert faulty_command(pump, 10, u, u_before)[2] == 0.0 and faulty_command(pump, 10, u, u_before)[0] == 0.9


def test_a_drifting_sensor_adds_its_rate_times_the_days_since():
    f = Fault("t_in_c", 0.5, 100)
    assert sensor_drift(f, 99, 300.0) == {}
    assert sensor_drift(f, 100 + 288, 300.0) == {"t_in_c": pytest.approx(0.5)}
    assert sensor_drift(f, 100 + 144, 300.0)["t_in_c"] == pytest.approx(0.25)
