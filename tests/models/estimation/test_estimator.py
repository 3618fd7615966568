"""The barn estimator on a simulated barn whose parameters differ from the barn file's: it
learns them from sensors, commands and weather alone, with honest uncertainty."""

import math

import numpy as np
import pytest

from models.climate.actuators import ActuatorBank
from models.climate.herd_load import HerdLoad
from models.climate.spec import load_barn_spec
from models.control.command import Command
from models.engine.faults import Fault, sensor_drift
from models.engine.observe import observe
from models.engine.plant import Plant
from models.engine.sensor import SensorStage
from models.engine.uncertainty import SENSOR_SIGMA, mismatched_spec
from models.estimation.estimator import BarnEstimator, estimator_params

SPEC = load_barn_spec("config/barn_default.yaml")
LOAD = HerdLoad(120, 450.0, 1.2)


def _weather(k):
    """A hot day: 24-38 degC, dry, sun by day (5-min steps)."""
    h = (k * 300.0 / 3600.0) % 24.0
    t = 31.0 + 7.0 * math.sin((h - 9.0) / 24.0 * 2 * math.pi)
    return np.array([t, 25.0, 2.0, max(0.0, 800.0 * math.sin((h - 6.0) / 12.0 * math.pi)), 880.0])


def _command(k):
    """Ventilation stepping between 0.3 and 1 every 2 h, pads on in the afternoon."""
    h = (k * 300.0 / 3600.0) % 24.0
    vent = 0.3 + 0.7 * ((k // 24) % 2)
    return np.array([vent, 0.0, 0.6 if 12 <= h < 18 else 0.0, 0.3 + 0.7 * vent, 0.0])


def run(plant: Plant, days: float, seed: int = 1, est: BarnEstimator | None = None, k0: int = 0,
        x0=None, sensor: SensorStage | None = None):
    """(estimator, its estimates per step, the plant state after) over ``days`` of the hot-day
    weather and commands; the commands as the actuators follow them (a controller's copy of the
    actuator models), as every controller that uses the estimator plans."""
    est = est or BarnEstimator(SPEC, 300.0, estimator_params())
    sensor = sensor or SensorStage(noise=SENSOR_SIGMA, seed=seed, state_from_reading=True)
    bank = ActuatorBank(SPEC.actuators, 300.0)
    u = _command(k0)
    bank.reset(u)
    x = plant.initial_state(_weather(k0), LOAD, u) if x0 is None else x0
    if x0 is not None:
        plant.actuators.reset(u)
    out = []
    for k in range(k0, k0 + int(days * 288)):
        w = _weather(k)
        obs = est.correct(sensor(k, x, w, w[None, :], Command.from_array(u), LOAD, 12.0))
        out.append(obs.extra["estimate"])
        u, _ = bank.follow(_command(k), w)
        u_in, _ = plant.applied(u, k, 12.0, w)
        est.predict(u, w, LOAD)
        x, _ = plant.step_row(x, u_in, w, LOAD)
    return est, out, x


@pytest.fixture(scope="module")
def weak_fans():
    """A barn whose fans deliver 0.8 of the file's capacity and whose envelope loses 1.15x."""
    truth = {"fan_capacity": 0.8, "envelope_ua": 1.15}
    return truth, run(Plant(mismatched_spec(SPEC, truth)), 4.0)


def test_the_fan_capacity_is_learned(weak_fans):
    truth, (_, est, _) = weak_fans
    e = est[-1]
    f, sd = e.factors[0], e.sd[0]
    assert abs(f - truth["fan_capacity"]) <= 0.5 * abs(1.0 - truth["fan_capacity"])
    assert abs(f - truth["fan_capacity"]) <= 2.0 * sd
    assert e.valid and not e.fault


def test_the_uncertainty_is_honest(weak_fans):
    """The truth within 2 sd of every factor on (nearly) every hour of the last three days."""
    truth, (_, est, _) = weak_fans
    names = ("fan_capacity", "envelope_ua", "pad_efficiency", "thermal_mass", "herd")
    true = np.array([truth.get(n, 1.0) for n in names])
    hourly = est[288::12]
    inside = np.array([np.abs(e.factors - true) <= 2.0 * e.sd for e in hourly])
    assert inside.mean(axis=0).min() >= 0.9


def test_a_fan_bank_at_half_capacity_raises_the_alarm_within_two_hours(weak_fans):
    """The learned barn's fans drop to half at a step: the alarm names the fans within 24
    steps, none before; then the estimate follows the weaker bank."""
    truth, (est, _, x) = weak_fans
    twin = BarnEstimator(SPEC, 300.0, estimator_params())
    twin.set_state(est.get_state())
    k_fault = 4 * 288 + 10 * 12      # 10:00 of the fifth day
    plant = Plant(mismatched_spec(SPEC, truth), fault=Fault("fan", 0.5, k_fault))
    _, out, _ = run(plant, 1.0, seed=2, est=twin, k0=4 * 288, x0=x)
    alarms = [i for i, e in enumerate(out) if "fans" in e.fault]
    assert alarms, "no fan alarm"
    first = 4 * 288 + alarms[0]
    assert k_fault <= first <= k_fault + 24
    assert out[-1].factors[0] == pytest.approx(0.4, abs=0.1)


def test_an_estimate_outside_the_physical_range_is_refused():
    est = BarnEstimator(SPEC, 300.0, estimator_params())
    w = _weather(0)
    obs = observe(0.0, np.array([25.0, 25.0, 0.008, 1200.0]), w, w[None, :], Command.from_array(_command(0)),
                  LOAD, 12.0)
    est.correct(obs)
    est.predict(_command(0), w, LOAD)
    est.z_[4] = 1.7                       # the fan factor far outside 0.3-1.5
    e = est.correct(obs).extra["estimate"]
    assert not e.valid and "fan_capacity" in e.refused and "refused" in e.fault
    assert e.constants is None and e.herd_factor == 1.0
    assert est.z_[4] == 1.0               # restarted from the prior


def test_the_filter_state_round_trips(weak_fans):
    """A filter restored from get_state gives the same estimates as the one that went on."""
    truth, (est, _, x) = weak_fans
    one, two = BarnEstimator(SPEC, 300.0, estimator_params()), BarnEstimator(SPEC, 300.0, estimator_params())
    one.set_state(est.get_state())
    two.set_state(one.get_state())
    _, a, _ = run(Plant(mismatched_spec(SPEC, truth)), 0.1, seed=3, est=one, k0=4 * 288, x0=x)
    _, b, _ = run(Plant(mismatched_spec(SPEC, truth)), 0.1, seed=3, est=two, k0=4 * 288, x0=x)
    np.testing.assert_array_equal(np.array([e.factors for e in a]), np.array([e.factors for e in b]))


def test_a_drifting_temperature_sensor_is_named_within_two_days(weak_fans):
    """The indoor temperature sensor reads 0.5 K more each day: the estimator absorbs it as a heat
    the barn cannot have, and the daily check names the sensor within two days of the drift."""
    truth, (est, _, x) = weak_fans
    twin = BarnEstimator(SPEC, 300.0, estimator_params())
    twin.set_state(est.get_state())
    k0 = 4 * 288
    sensor = SensorStage(noise=SENSOR_SIGMA, seed=4, state_from_reading=True,
                         drift=lambda k: sensor_drift(Fault("t_in_c", 0.5, k0), k, 300.0))
    _, out, _ = run(Plant(mismatched_spec(SPEC, truth)), 3.0, seed=4, est=twin, k0=k0, x0=x, sensor=sensor)
    named = [i for i, e in enumerate(out) if "sensor t_in_c" in e.fault]
    assert named and named[0] <= 2 * 288 + 1
    assert not any(e.fault for e in out[:288])       # none on the first day of the drift (0-0.5 K)
