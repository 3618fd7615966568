"""B0 thermostat: staging, hysteresis, no chatter at a constant temperature."""

import numpy as np

from models.control.baselines import Thermostat, ThermostatParams, b1_params
from models.control.command import Command, Guidance, Observation
from models.control.metrics import smoothness


def obs_t(t):
    x = np.array([t, t, 0.006, 1500.0]); w = np.array([t - 4.0, 50, 2, 0, 868.6])  # barn ~4 K above outdoor
    return Observation(0.0, x, w, np.tile(w, (12, 1)), Command(), t_in_c=t, co2_ppm=1500.0)


def run(temps, th=None):
    th = th or Thermostat()
    return np.array([th.decide(obs_t(t), Guidance()).as_array() for t in temps])


def test_constant_temperature_at_setpoints_does_not_chatter():
    p = ThermostatParams()
    for t in (p.t_fan_c, p.t_fan_c + p.band_k / 3, p.t_heat_on_c, p.t_heat_off_c, p.t_cool_on_c):
        u = run(np.full(200, t))
        assert smoothness(u[1:])["changes"] == 0, t


def test_noise_within_hysteresis_does_not_switch():
    p = ThermostatParams()
    rng = np.random.default_rng(0)
    temps = p.t_fan_c + 0.1 + 0.4 * p.hysteresis_k * rng.uniform(-1, 1, 500)
    temps = np.maximum(temps, p.t_fan_c - 0.45 * p.hysteresis_k)
    u = run(np.r_[p.t_fan_c + 0.2, temps])
    assert smoothness(u)["changes"] == 0


def test_stages_rise_with_temperature_and_heater_below_setpoint():
    p = ThermostatParams()
    vents = [run([t])[0][0] for t in (p.t_fan_c - 2, p.t_fan_c + 0.1, p.t_fan_c + p.band_k + 1)]
    assert vents[0] < vents[1] < vents[2] and vents[2] == 1.0
    cold = run([p.t_heat_on_c - 1])[0]
    assert cold[1] > 0 and cold[2] == 0
    hot = run([p.t_cool_on_c + 1])[0]
    assert hot[2] > 0 and hot[1] == 0


def test_b1_has_no_bio_and_fixed_guidance():
    p = b1_params()
    assert not p.use_bio and p.fixed_guidance is not None and not p.growth_feedback
