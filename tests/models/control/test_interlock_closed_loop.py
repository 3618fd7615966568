"""Never heat and cool at once, in closed loop on a trace that asks for both: a hot afternoon
(35 degC, sun) then a cold front (-20 degC by dawn, held through the next morning), the
continental swing of the Qazvin plain in spring and autumn, with a batch of 120 calves at entry (80 kg: too little body heat to keep
the barn in its band on a frosty night, so heating is really wanted). Each controller must cool in the afternoon and heat at night, so the
"never both" assertion is tested on steps next to both kinds of demand, not on a trace where the
heater never runs. And on a cold trace B1 (MPC) burns no more heater fuel than B0 (thermostat)
while both really heat.
"""

import numpy as np
import pytest

from models.climate.simulator import HerdLoad
from models.control.command import I_COOL, I_HEAT, Guidance
from models.control.factory import make_controller
from models.engine.run import run_closed_loop

W_SITE = 868.6  # hPa at the barn (~1280 m), as the other control tests

STEPS_PER_H = 12


def hot_day_cold_night() -> tuple[np.ndarray, np.ndarray]:
    """(K, 5) outdoor rows and local hours: 10-16 h at 35 degC with sun, then a fall to -20 degC
    by 04 h, held to 16 h (dry continental air, light wind)."""
    hours = np.arange(10.0, 40.0, 1.0 / STEPS_PER_H)
    t = np.interp(hours, [10, 16, 22, 28, 40], [35, 35, 0, -20, -20])
    ghi = np.clip(850 * np.sin(np.pi * (hours - 6.0) / 12.0), 0, None) * (hours < 18)
    rh = np.clip(70 - 1.5 * t, 10, 95)
    W = np.column_stack([t, rh, np.full_like(t, 1.5), ghi, np.full_like(t, W_SITE)])
    return W, hours % 24.0


@pytest.fixture(scope="module")
def calves():
    """120 calves of 80 kg gaining 0.7 kg/d."""
    return HerdLoad(120, 80.0, 0.7)


@pytest.fixture(scope="module")
def swing_runs(spec, calves):
    W, hours = hot_day_cold_night()
    load = calves
    return {name: run_closed_loop(make_controller(name, spec), W, load, spec, Guidance(), hours_local=hours)
            for name in ("b0", "b1")}


@pytest.mark.parametrize("name", ["b0", "b1"])
def test_heats_and_cools_on_the_swing_but_never_at_once(swing_runs, name):
    u = swing_runs[name]["u"]
    heating, cooling = u[:, I_HEAT] > 0, u[:, I_COOL] > 0
    assert heating.sum() >= STEPS_PER_H, f"{name} never heats in a -20 degC morning"
    assert cooling.sum() >= STEPS_PER_H, f"{name} never cools on a 35 degC afternoon"
    assert not np.any(heating & cooling), np.flatnonzero(heating & cooling)[:10]


def test_b1_burns_no_more_heater_fuel_than_b0_on_a_cold_trace(spec, calves):
    """Two cold winter days (-12..-2 degC): both heat; the climate MPC (B1) burns no more fuel
    than the climate computer (B0, heater deadband). This failed with the paper objective's B1
    against the thermostat (2,068 against 1,810 kWh); with the EUR objectives B1 burns 1,216
    against B0's 1,410 kWh."""
    from models.weather.synthetic import synthetic_weather

    W = synthetic_weather(days=2, t_mean_c=-7.0, t_amp_k=5.0, rh_mean_pct=70.0, ghi_max_wm2=350.0)
    fuel = {n: run_closed_loop(make_controller(n, spec), W, calves, spec, Guidance())["e_kwh"][:, 1].sum()
            for n in ("b0", "b1")}
    assert fuel["b0"] > 0 and fuel["b1"] > 0, fuel  # both really heat: the comparison is not 0 <= 0
    assert fuel["b1"] <= fuel["b0"], fuel
