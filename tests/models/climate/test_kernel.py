"""The compiled step (models/climate/kernel.py) against the numpy implementation of the same
actuator and psychrometric equations, and its array front ends against single steps.

Random states, commands and weather over the barn's whole operating range (frost to 45 degC,
dry to saturated, pad on and off, condensation cases included). The physics of the step itself
(balances closing to round-off, steady state, time constants) is tested in test_simulator_*.py.
"""

import numpy as np
import pytest

from models.climate import psychrometrics as psy
from models.climate import simulator as sim
from models.climate.simulator import FLOW_NAMES, HerdLoad


def _draws(rng, n):
    t_out = rng.uniform(-20, 45, n)
    rh_out = rng.uniform(3, 100, n)
    p_hpa = rng.uniform(840, 900, n)
    w = np.column_stack([t_out, rh_out, rng.uniform(0, 12, n), rng.uniform(0, 1000, n), p_hpa])
    t_in = rng.uniform(-5, 40, n)
    # indoor humidity from dry to 102 % of saturation (supersaturated rows exercise condensation)
    w_in = psy.w_sat(t_in, p_hpa * 100.0) * rng.uniform(0.05, 1.02, n)
    x = np.column_stack([t_in, t_in + rng.normal(0, 3, n), w_in, rng.uniform(400, 6000, n)])
    u = rng.uniform(0, 1, (n, 5))
    u[rng.uniform(size=n) < 0.5, 2] = 0.0   # pad off on half of the rows
    u[rng.uniform(size=n) < 0.2, 1] = 0.0
    return x, u, w


@pytest.mark.parametrize("hp", [None, 900.0])
def test_kernel_supply_air_and_energy_match_the_numpy_actuators(spec, hp):
    """The kernel's actuator/supply-air/energy numbers equal the numpy implementation of the
    same equations (simulator._actuators, _prepare; gas LHV 9.6 kWh/m3), row by row, pad on
    and off; energy_flows (the QLPV's energy) gives the same numbers."""
    rng = np.random.default_rng(3)
    x, u, w = _draws(rng, 400)
    load = HerdLoad(120, 450.0, 1.2, hp, 1.1)
    pr = sim._prepare(u, w, spec)
    a = sim._actuators(u, w, spec)
    j = 300.0 / 3.6e6
    gas = spec.heater.kind in ("direct_gas", "indirect_gas")
    ref = {"e_fan_kwh": a.p_fan * j, "e_heat_kwh": a.q_heat * j, "fuel_kwh": a.fuel_w * j,
           "gas_m3": a.fuel_w * j / 9.6 * gas, "e_cool_kwh": a.pump_w * j, "e_light_kwh": a.light_w * j,
           "water_l": a.water_kg_s * 300.0, "vent_m3h": (a.q_fan_m3s + a.q_inf) * 3600.0, "dp_pa": a.dp}
    ef = sim.energy_flows(u, w, spec, 300.0)
    cond = 0
    for i in range(len(x)):
        _, f = sim.step(x[i], u[i], w[i], load, spec, 300.0)
        np.testing.assert_allclose(f.t_supply_c, pr.t_sup[i], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(f.w_supply_kgkg, pr.w_sup[i], rtol=1e-12)
        np.testing.assert_allclose(f.q_solar_w, pr.q_sol[i], rtol=1e-12, atol=1e-9)
        for name in ("e_fan_kwh", "e_heat_kwh", "fuel_kwh", "gas_m3", "e_cool_kwh", "e_light_kwh",
                     "water_l", "vent_m3h", "dp_pa"):
            np.testing.assert_allclose(getattr(f, name), ref[name][i], rtol=1e-12, atol=1e-12, err_msg=name)
            np.testing.assert_allclose(getattr(ef, name)[i], ref[name][i], rtol=1e-12, atol=1e-12,
                                       err_msg=name)
        cond += float(f.condensation_kg) > 0
    assert cond > 10   # the draws reached the condensation branch


def test_batch_step_and_rollout_equal_single_steps(spec):
    """The array front ends change nothing: a batch step is the single steps, and a rollout is
    the step repeated (models/climate/API.md), for shared and per-candidate weather."""
    rng = np.random.default_rng(4)
    x, u, w = _draws(rng, 16)
    load = HerdLoad(120, 300.0, 1.3, None, 0.9)
    X1, F1 = sim.step(x, u, w, load, spec, 300.0)
    for i in range(16):
        xi, fi = sim.step(x[i], u[i], w[i], load, spec, 300.0)
        np.testing.assert_allclose(X1[i], xi, rtol=1e-13, atol=1e-15)
        for name in FLOW_NAMES:
            np.testing.assert_allclose(getattr(F1, name)[i], getattr(fi, name), rtol=1e-12, atol=1e-12)
    H = 6
    U = np.repeat(u[:, None, :], H, axis=1)
    U[:, 3:, 1] = rng.uniform(0, 1, (16, H - 3))
    for W in (w[:H], np.repeat(w[None, :H], 16, axis=0)):
        X, F = sim.rollout(x[0], U, W, load, spec, 300.0)
        for c in (0, 7, 15):
            xc = x[0]
            for h in range(H):
                xc, fc = sim.step(xc, U[c, h], (W if W.ndim == 2 else W[c])[h], load, spec, 300.0)
                np.testing.assert_allclose(X[c, h + 1], xc, rtol=1e-13, atol=1e-15)
                np.testing.assert_allclose(F.e_fan_kwh[c, h], fc.e_fan_kwh, rtol=1e-13)
                np.testing.assert_allclose(F.q_vent_w[c, h], fc.q_vent_w, rtol=1e-12, atol=1e-9)


def test_rollout_indices_equal_derived(spec):
    """rollout(indices=True) RH and THI are derived() of the predicted states."""
    rng = np.random.default_rng(6)
    x, u, w = _draws(rng, 20)
    U = np.repeat(u[:, None, :], 8, axis=1)
    X, _, rh, thi = sim.rollout(x[0], U, w[:8], HerdLoad(120, 500.0, 1.1), spec, 300.0, indices=True)
    d = sim.derived(X[:, 1:], np.broadcast_to(w[:8], (20, 8, 5)), spec)
    np.testing.assert_allclose(rh, d["rh_in_pct"], rtol=1e-12)
    np.testing.assert_allclose(thi, d["thi_in"], rtol=1e-12)


def test_step_row_is_step_as_one_row(spec):
    """simulator.step_row (the plant's one-row step) gives step()'s state and every flow, bit for
    bit, in FLOW_NAMES order; herds alternating between steps keep their own heat."""
    rng = np.random.default_rng(9)
    x, u, w = _draws(rng, 12)
    loads = (HerdLoad(120, 300.0, 1.3, None, 0.9), HerdLoad(120, 650.0, 0.9, 1350.0, 1.1))
    for i in range(12):
        load = loads[i % 2]
        x1, fl = sim.step(x[i], u[i], w[i], load, spec, 300.0)
        x2, row = sim.step_row(x[i], u[i], w[i], load, spec, 300.0)
        np.testing.assert_array_equal(x1.view(np.uint64), x2.view(np.uint64))
        np.testing.assert_array_equal(np.array([getattr(fl, n) for n in FLOW_NAMES]).view(np.uint64),
                                      row.view(np.uint64))
    with pytest.raises(ValueError, match="one barn"):
        sim.step_row(x[:2], u[:2], w[:2], loads[0], spec, 300.0)
