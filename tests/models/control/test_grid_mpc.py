"""Grid events in the MPC: the power schedule in the observation, the look-ahead tail that pre-cools
on the barn's thermal mass, the compiled path equal to the array path with the tail, and the
safety filter's early alarm."""

import numpy as np
import pandas as pd
import pytest

from models.control.base import ControllerBase
from models.control.command import Guidance
from models.control.factory import make_controller
from models.control.forecast import PersistenceForecast
from models.control.mpc_candidate import MPCParams
from models.control.prices import price_scenario
from models.control.safety import SafetyFilter, SafetyParams
from models.engine.grid import parse_grid
from models.engine.plant import Plant
from models.engine.run import run_closed_loop

SHED = "shed=12-16"


def _local_times(hours: np.ndarray, day: str = "2023-07-20") -> pd.DatetimeIndex:
    """Naive local times of the real summer trace (its local hours, rolling over midnight)."""
    days = np.cumsum(np.r_[0, np.diff(hours) < 0])
    return pd.DatetimeIndex(pd.Timestamp(day) + pd.to_timedelta(days, "D") + pd.to_timedelta(hours, "h"))


def _grid_plant(spec, hours, text=SHED) -> tuple[Plant, np.ndarray]:
    lim = parse_grid(text).limits(_local_times(hours), spec)
    return Plant(spec, 300.0, power_limit=lambda k, _h: lim[k]), lim


def _mpc(spec, tail: int, objective: str = "bioeconomic", compiled: bool = True):
    ctrl = make_controller("mpc", spec, objective=objective,
                           mpc_params=MPCParams(objective=objective, prices=price_scenario("eu"), tail_hours=tail))
    ctrl.compiled = compiled
    return ctrl


class _Spy(ControllerBase):
    """A controller that records what it is shown and keeps the previous command."""

    name, forecast_steps = "spy", 60

    def __init__(self):
        self.reset()

    def reset(self):
        super().reset()
        self.seen = []

    def decide(self, obs, guidance):
        self.seen.append(obs)
        return obs.u_prev


def test_observation_carries_the_grid_schedule_over_the_forecast(weather_of, spec, load):
    """Rows of the observation's u_max inside 12:00-16:00 local have fans, pads and lights off and
    the heater free, outside the window every actuator free: the schedule itself, whatever the
    weather forecast (here persistence)."""
    W, hours = weather_of("summer", days=0.5)
    plant, _ = _grid_plant(spec, hours)
    spy = _Spy()
    run_closed_loop(spy, W, load, spec, Guidance(), hours_local=hours, plant=plant, forecast=PersistenceForecast())
    for obs in spy.seen[:len(W) - 60:7]:   # horizons inside the trace (past its end the last row is held)
        assert obs.u_max.shape == (60, 5) and obs.W.shape[0] == 60
        h = (np.round(obs.hour_local * 12.0) + np.arange(60)) / 12.0 % 24.0   # the trace's hours are rounded
        off = (h >= 12.0) & (h < 16.0)
        np.testing.assert_array_equal(obs.u_max[:, [0, 2, 4]], np.where(off, 0.0, 1.0)[:, None] * np.ones(3))
        np.testing.assert_array_equal(obs.u_max[:, [1, 3]], 1.0)
    assert any(o.u_max[:, 0].min() == 0.0 and o.u_max[0, 0] == 1.0 for o in spy.seen)   # an event seen ahead


def test_without_a_schedule_the_tail_changes_nothing(weather_of, spec, load):
    """tail_hours > 0 with no grid event: the same run, bit for bit, as tail_hours = 0."""
    W, hours = weather_of("summer", days=0.5)
    a = run_closed_loop(_mpc(spec, 0), W, load, spec, Guidance(), hours_local=hours)
    b = run_closed_loop(_mpc(spec, 6), W, load, spec, Guidance(), hours_local=hours)
    np.testing.assert_array_equal(a["u"], b["u"])
    np.testing.assert_array_equal(a["x"], b["x"])


def test_tail_zero_is_blind_to_the_schedule(weather_of, spec, load):
    """tail_hours = 0 under a grid event decides exactly as an MPC shown no schedule ahead, only
    the present step's power limit (which its copy of the actuators needs to stop with the
    plant's; the plant caps both the same way)."""
    W, hours = weather_of("summer", days=0.6)
    plant, _ = _grid_plant(spec, hours)

    class _NoSchedule(Plant):
        def limits_ahead(self, k, hour_local, n, k_last=None):
            now = super().limits_ahead(k, hour_local, n, k_last)
            return None if now is None else now[:1]

    blind = _NoSchedule(spec, 300.0, power_limit=plant.power_limit)
    a = run_closed_loop(_mpc(spec, 0), W, load, spec, Guidance(), hours_local=hours, plant=plant)
    b = run_closed_loop(_mpc(spec, 0), W, load, spec, Guidance(), hours_local=hours, plant=blind)
    np.testing.assert_array_equal(a["u"], b["u"])
    np.testing.assert_array_equal(a["x"], b["x"])


@pytest.mark.parametrize("objective", ["bioeconomic", "paper"])
def test_compiled_equals_the_array_path_with_the_tail(weather_of, spec, load, objective):
    """The morning before a shed and its start (the tail active, capped rows, the alarm): every
    command, state, cost column and intervention the same on both paths."""
    W, hours = weather_of("summer", days=0.45)
    plant, _ = _grid_plant(spec, hours)
    runs = [run_closed_loop(_mpc(spec, 3, objective, compiled=c), W, load, spec, Guidance(), hours_local=hours,
                            plant=plant) for c in (False, True)]
    ref, new = (r["recorder"] for r in runs)
    assert any("alarm:" in t for t in ref.interventions)
    for name, col in ref.columns().items():
        if name != "decide_s":
            np.testing.assert_array_equal(new.columns()[name], col, err_msg=name)
    assert ref.interventions == new.interventions


def test_the_tail_precools_the_barn_before_a_shed(weather_of, spec, load):
    """On a hot Qazvin day (outdoor above 30 degC by noon) the MPC that sees the 12:00-16:00 cut
    goes into it with a cooler structure (the thermal mass that buffers the sealed barn) than the
    MPC blind to it, by spending more fan and pad energy in the morning; it raises the alarm
    hours ahead, since 120 bulls in a sealed barn for 4 h cross THI 79 (physics, not a tuned
    number: ~150 kW of animal heat against infiltration alone)."""
    W, hours = weather_of("summer", days=0.5)
    assert W[(hours >= 11.0) & (hours < 12.0), 0].mean() > 30.0
    plant, lim = _grid_plant(spec, hours)
    blind = run_closed_loop(_mpc(spec, 0), W, load, spec, Guidance(), hours_local=hours, plant=plant)
    seer = run_closed_loop(_mpc(spec, 6), W, load, spec, Guidance(), hours_local=hours, plant=plant)
    s = int(np.flatnonzero(lim[:, 0] == 0.0)[0])           # first step of the cut
    assert seer["x"][s, 1] < blind["x"][s, 1] - 0.1       # structure at the cut, degC
    morning = slice(max(0, s - 72), s)
    e = lambda r: float((r["e_fan_kwh"] + r["e_cool_kwh"])[morning].sum())
    assert e(seer) > e(blind)
    alarm = [i for i, t in enumerate(seer["recorder"].interventions) if "alarm:" in t]
    assert alarm and alarm[0] <= s - 48                    # at least 4 h ahead
    assert blind["thi_in"][s:s + 48].max() > 79.0
    assert not any("alarm:" in t for t in blind["recorder"].interventions)


def test_event_alarm_only_for_a_crossing_on_a_limited_step():
    """The alarm names the first crossing's lead; a crossing with full power, or a limited step
    inside the limits, raises nothing."""
    f = SafetyFilter(SafetyParams())
    thi = np.r_[np.full(12, 75.0), np.full(12, 85.0)]
    co2 = np.full(24, 1500.0)
    limited = np.r_[np.zeros(12, bool), np.ones(12, bool)]
    msg = f.event_alarm(thi, co2, limited, 300.0)
    assert msg is not None and "in 65 min" in msg and f.alarm_ == msg
    assert f.event_alarm(thi, co2, np.zeros(24, bool), 300.0) is None and f.alarm_ is None
    assert f.event_alarm(np.full(24, 78.0), co2, limited, 300.0) is None
    assert f.event_alarm(np.full(24, 70.0), np.r_[co2[:12], np.full(12, 3500.0)], limited, 300.0) is not None
