"""Reading validation: every fault kind is flagged, nothing raises, recovery after the fault."""

import math

import pytest

from models.edge.sensors import SensorValidator, ValidationParams, iter_raw_readings

T0 = "2026-01-10T00:00:00+00:00"


def reading(i: int, **over):
    """A plausible reading i * 5 min after T0 with tiny changes (so nothing looks stuck)."""
    from datetime import datetime, timedelta

    t = datetime.fromisoformat(T0) + timedelta(minutes=5 * i)
    r = {"time_utc": t.isoformat(), "t_in_c": 14.0 + 0.01 * (i % 7), "rh_in_pct": 60.0 + 0.1 * (i % 5),
         "co2_ppm": 1500.0 + (i % 3), "t_out_c": 2.0 + 0.02 * (i % 11), "rh_out_pct": 70.0 + 0.1 * (i % 4),
         "wind_ms": 2.0}
    r.update(over)
    return r


def feed(v, rows):
    return [v.check(r) for r in rows]


def test_clean_readings_are_not_flagged():
    v = SensorValidator()
    out = feed(v, [reading(i) for i in range(50)])
    assert all(not r.flags and not r.critical for r in out)
    assert out[-1].values["t_in_c"] == pytest.approx(14.0 + 0.01 * (49 % 7))


@pytest.mark.parametrize("over,flag", [
    ({"t_in_c": None}, "missing:t_in_c"),
    ({"t_in_c": ""}, "missing:t_in_c"),
    ({"co2_ppm": "NaN"}, "nan:co2_ppm"),
    ({"co2_ppm": "abc"}, "nan:co2_ppm"),
    ({"rh_in_pct": 130.0}, "range:rh_in_pct"),
    ({"t_out_c": -80.0}, "range:t_out_c"),
    ({"t_in_c": 30.0}, "jump:t_in_c"),
])
def test_each_fault_on_a_required_field_is_flagged_and_critical(over, flag):
    v = SensorValidator()
    feed(v, [reading(i) for i in range(5)])
    r = v.check(reading(5, **over))
    assert any(f.startswith(flag) for f in r.flags), r.flags
    assert r.critical
    assert math.isnan(r.values[flag.split(":")[1]])
    # the next normal reading is accepted again (recovery; the spike did not become the reference)
    r2 = v.check(reading(6))
    assert not r2.critical, r2.flags


def test_a_bad_optional_field_is_flagged_but_not_critical():
    v = SensorValidator()
    r = v.check(reading(0, air_speed_ms=-3.0, pressure_hpa="x"))
    assert "range:air_speed_ms=-3" in r.flags and "nan:pressure_hpa" in r.flags
    assert not r.critical


def test_stuck_sensor_is_flagged_from_the_nth_identical_value_until_it_moves():
    p = ValidationParams(stuck_n=6)
    v = SensorValidator(p)
    out = feed(v, [reading(i, co2_ppm=1800.0) for i in range(10)])
    stuck = [any(f.startswith("stuck:co2_ppm") for f in r.flags) for r in out]
    assert stuck == [False] * 5 + [True] * 5
    assert not v.check(reading(10, co2_ppm=1801.0)).critical


def test_rh_at_saturation_is_not_called_stuck():
    v = SensorValidator(ValidationParams(stuck_n=3))
    out = feed(v, [reading(i, rh_out_pct=100.0) for i in range(6)])
    assert not any(r.critical for r in out)


def test_rate_limit_scales_with_the_gap_since_the_last_accepted_value():
    v = SensorValidator()
    feed(v, [reading(i) for i in range(3)])
    # 30 min gap is stale, but a 6 K rise over it is within 3 K per 5 min -> not a jump
    r = v.check(reading(8, t_in_c=20.0))
    assert any(f.startswith("stale") for f in r.flags)
    assert not any(f.startswith("jump") for f in r.flags)


def test_out_of_order_and_duplicate_times_are_refused_then_a_reset_clock_is_trusted():
    v = SensorValidator(ValidationParams(reanchor_n=3))
    feed(v, [reading(i) for i in range(20)])
    assert v.check(reading(19)).flags[0].startswith("out_of_order")   # duplicate time
    back = [v.check(reading(i)) for i in (5, 6, 7)]                    # clock set back 70 min
    assert all(r.critical for r in back)
    assert "clock_reset:re-anchored" in back[-1].flags
    assert not v.check(reading(8)).critical


def test_garbled_lines_and_times_are_flagged_never_raised():
    v = SensorValidator()
    assert v.check({"_garbled": "{oops"}).critical
    r = v.check(reading(0, time_utc="yesterday-ish"))
    assert r.critical and r.flags == ("garbled:time_utc",)
    assert v.check({"t_in_c": 12}).flags == ("missing:time_utc",)
    assert v.check("not a dict").critical


def test_csv_and_json_lines_parse_with_garbled_rows_kept_as_flags():
    csv_lines = ["time_utc,t_in_c,co2_ppm\n", "2026-01-10T00:00:00Z,14.0,1500\n", "broken,row,with,too,many\n", "\n"]
    rows = list(iter_raw_readings(csv_lines))
    assert rows[0] == {"time_utc": "2026-01-10T00:00:00Z", "t_in_c": "14.0", "co2_ppm": "1500"}
    assert "_garbled" in rows[1] and len(rows) == 2
    js = ['{"time_utc": "2026-01-10T00:00:00Z", "t_in_c": 14.0}\n', '{"time_utc": \n', "[1, 2]\n"]
    rows = list(iter_raw_readings(js))
    assert rows[0]["t_in_c"] == 14.0 and "_garbled" in rows[1] and "_garbled" in rows[2]
    with pytest.raises(ValueError, match="time_utc"):
        list(iter_raw_readings(["a,b\n", "1,2\n"]))


def test_a_stuck_outdoor_sensor_is_a_warning_and_indoor_rh_needs_twice_as_long():
    v = SensorValidator(ValidationParams(stuck_n=4))
    out = feed(v, [reading(i, t_out_c=5.0, rh_in_pct=61.0) for i in range(9)])
    assert any(f.startswith("stuck:t_out_c") for f in out[4].flags) and not out[4].critical
    assert out[4].values["t_out_c"] == 5.0                       # the value is still used
    assert [r.critical for r in out] == [False] * 7 + [True] * 2  # RH: 2 x 4 identical readings
