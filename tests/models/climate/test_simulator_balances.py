"""Heat and moisture balances, closed-form steady states, batching and integration accuracy."""

import numpy as np
import pytest
from _climate_helpers import command, weather

from models.climate import psychrometrics as ps
from models.climate.simulator import HerdLoad, derived, initial_state, rollout, steady_state, step

HEAT_IN = ("q_herd_w", "q_heat_w", "q_light_w", "q_fan_w", "q_solar_w", "q_env_w", "q_vent_w", "q_ground_w", "q_cond_w")


def _week(seed=0, n=7 * 288):
    """A synthetic Qazvin-like week with diurnal swings, a cold snap and random commands."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    hour = (k * 5 / 60) % 24
    t = 8 + 12 * np.sin(2 * np.pi * (hour - 9) / 24) - 15 * (k > n // 2) + rng.normal(0, 0.5, n)
    rh = np.clip(60 - 30 * np.sin(2 * np.pi * (hour - 9) / 24), 5, 100)
    ghi = np.maximum(0, 900 * np.sin(2 * np.pi * (hour - 6) / 24))
    W = np.stack([t, rh, rng.uniform(0, 6, n), ghi, np.full(n, 868.0)], axis=1)
    U = np.repeat(rng.random((n // 12 + 1, 5)), 12, axis=0)[:n]
    U[:, 4] = (U[:, 4] > 0.5).astype(float)
    return W, U


def test_heat_and_moisture_balances_close_over_a_week(spec):
    W, U = _week()
    load = HerdLoad(120, 300.0, 1.2)
    x = initial_state(W[0], spec)
    x_start = x.copy()
    dt = 300.0
    heat_in = 0.0
    gross = 0.0
    vap_in = 0.0
    vap_gross = 0.0
    cond = 0.0
    for k in range(len(W)):
        x, f = step(x, U[k], W[k], load, spec, dt)
        q = sum(float(getattr(f, n)) for n in HEAT_IN) * dt
        heat_in += q
        gross += sum(abs(float(getattr(f, n))) for n in HEAT_IN) * dt
        vap = float(f.m_vapour_prod_kg + f.m_vapour_vent_kg - f.condensation_kg)
        vap_in += vap
        vap_gross += abs(float(f.m_vapour_prod_kg)) + abs(float(f.m_vapour_vent_kg)) + float(f.condensation_kg)
        cond += float(f.condensation_kg)
    stored = spec.c_air_j_k * (x[0] - x_start[0]) + spec.thermal_mass.structure_capacity_j_k * (x[1] - x_start[1])
    assert abs(stored - heat_in) <= 1e-3 * abs(stored) + 1e-9 * gross  # 0.1 % of the change
    assert abs(stored - heat_in) <= 1e-3 * 1e-3 * gross
    stored_w = spec.m_da_kg * (x[2] - x_start[2])
    assert abs(stored_w - vap_in) <= 1e-3 * abs(stored_w) + 1e-9 * vap_gross


def test_air_and_structure_balances_close_separately(spec, load):
    W, U = _week(seed=3, n=288)
    x = initial_state(W[0], spec)
    for k in range(len(W)):
        x0 = x
        x, f = step(x, U[k], W[k], load, spec)
        air_in = sum(float(getattr(f, n)) for n in HEAT_IN if n != "q_ground_w") - float(f.q_struct_w)
        assert spec.c_air_j_k * (x[0] - x0[0]) == pytest.approx(air_in * 300.0, rel=1e-6, abs=1e-3)
        struct_in = float(f.q_struct_w + f.q_ground_w)
        assert spec.thermal_mass.structure_capacity_j_k * (x[1] - x0[1]) == pytest.approx(struct_in * 300.0, rel=1e-6, abs=1e-3)


def _closed_form_steady(spec, u, w, q_herd_total_per_head, n_head):
    """Independent steady state for constant total herd heat (sensible split by CIGR eq. 29).

    Air: 0 = Phi_s(T) + q_sol + UA (T_o - T) + G_v (T_sup - T) + G_sg (T_g - T), G_sg = series of
    hA and ground; then W = W_o + m_w / m_da and T_s = (hA T + G_g T_g)/(hA + G_g).
    """
    t_o, rh, wind, ghi, p_hpa = w
    p = p_hpa * 100
    w_o = ps.humidity_ratio(t_o, rh, p)
    rho = ps.dry_air_density(t_o, w_o, p)
    # ventilation from the fan curve/inlet intersection, derived here from the spec directly
    f, inl = spec.fans, spec.inlet
    q_free = f.capacity_m3h / 3600 / (1 - f.design_static_pa / f.shutoff_pa)
    cda = inl.cd * inl.area_max_m2 * (inl.min_open_frac + (1 - inl.min_open_frac) * u[3])
    # solve Q = n q_free (1 - dp/(n^2 p0)), dp = rho/2 (Q/cda)^2 by bisection
    lo, hi = 0.0, u[0] * q_free
    for _ in range(100):
        q = 0.5 * (lo + hi)
        resid = u[0] * q_free * (1 - 0.5 * rho * (q / cda) ** 2 / (u[0] ** 2 * f.shutoff_pa)) - q
        lo, hi = (q, hi) if resid > 0 else (lo, q)
    q_inf = spec.geometry.volume_m3 * (spec.infiltration.ach_base + spec.infiltration.ach_per_ms * wind) / 3600
    m_v = rho * (q + q_inf)
    g_v = m_v * (1006 + 1860 * w_o)
    ua = sum(pt.u_w_m2k * pt.area_m2 for pt in spec.envelope)
    ua_roof = sum(pt.u_w_m2k * pt.area_m2 for pt in spec.envelope if pt.sol_air)
    s = spec.solar
    q_sol = ua_roof * s.r_se_m2k_w * (s.roof_absorptance * ghi - s.roof_emissivity * s.delta_r_lw_wm2) + s.aperture_m2 * ghi
    tm = spec.thermal_mass
    g_g = tm.ground_u_w_m2k * spec.geometry.floor_area_m2
    g_sg = tm.h_s_a_s_w_k * g_g / (tm.h_s_a_s_w_k + g_g)
    total = q_herd_total_per_head * n_head

    def sens(t):
        return total * np.clip(0.8 - 0.38e-3 * max(t, 0.0) ** 2, 0, 0.8)

    lo, hi = -50.0, 80.0
    for _ in range(100):
        t = 0.5 * (lo + hi)
        bal = sens(t) + q_sol + ua * (t_o - t) + g_v * (t_o - t) + g_sg * (tm.ground_temp_c - t)
        lo, hi = (t, hi) if bal > 0 else (lo, t)
    t_s = (tm.h_s_a_s_w_k * t + g_g * tm.ground_temp_c) / (tm.h_s_a_s_w_k + g_g)
    latent = total - sens(t)
    w_in = w_o + latent / (2.501e6 - 2360 * t) / m_v
    return t, t_s, w_in


@pytest.mark.parametrize(
    "w, u",
    [
        (weather(-10.0, 80.0, 1.0, 0.0), command(vent=0.12, damper=0.2)),
        (weather(5.0, 70.0, 3.0, 200.0), command(vent=0.3, damper=0.5)),
        (weather(30.0, 25.0, 2.0, 800.0), command(vent=1.0, damper=1.0)),
        (weather(38.0, 15.0, 0.0, 950.0), command(vent=0.6, damper=0.8)),
    ],
)
def test_steady_state_matches_closed_form(spec, w, u):
    load = HerdLoad(120, 450.0, 1.3, hp_total_w_per_head=870.0)
    t_ref, ts_ref, w_ref = _closed_form_steady(spec, u, w, 870.0, 120)
    x = initial_state(w, spec)
    for _ in range(400):  # 400 h with hourly steps, long after the ~8 h structure time constant
        x, _ = step(x, u, w, load, spec, dt_s=3600.0)
    assert x[0] == pytest.approx(t_ref, abs=0.01)
    assert x[1] == pytest.approx(ts_ref, abs=0.01)
    assert x[2] == pytest.approx(w_ref, rel=1e-3)
    xs = steady_state(u, w, load, spec)
    assert xs[0] == pytest.approx(t_ref, abs=0.01) and xs[2] == pytest.approx(w_ref, rel=1e-3)


def test_summer_floor_of_sheet_3_6(spec):
    """Sheet 3.6: at 700 m3/h/head and 25 degC, T_in - T_out >= Phi_s / (rho c_p V + UA) ~ 2.3 K."""
    load = HerdLoad(120, 450.0, 1.3)
    w = weather(25.0, 40.0, 0.0, 0.0)
    x = steady_state(command(vent=1.0, damper=1.0), w, load, spec)
    assert 1.5 < x[0] - 25.0 < 3.0


def test_rollout_equals_repeated_step(spec, load):
    rng = np.random.default_rng(7)
    U = rng.random((8, 12, 5))
    W = np.tile(weather(33.0, 20.0, 2.0, 700.0), (12, 1))
    W[:, 0] += np.linspace(0, 2, 12)
    x0 = initial_state(W[0], spec, load, command())
    X, F = rollout(x0, U, W, load, spec)
    assert X.shape == (8, 13, 4) and F.e_fan_kwh.shape == (8, 12)
    for i in (0, 5):
        x = x0
        for k in range(12):
            x, f = step(x, U[i, k], W[k], load, spec)
            assert np.allclose(X[i, k + 1], x, rtol=1e-12, atol=1e-12)
            assert f.water_l == pytest.approx(F.water_l[i, k])
            assert f.e_fan_kwh == pytest.approx(F.e_fan_kwh[i, k])
    # per-candidate weather (N, H, 5) gives the same as shared weather
    X2, _ = rollout(x0, U, np.broadcast_to(W, (8, 12, 5)), load, spec)
    assert np.allclose(X, X2)


def test_five_minute_step_agrees_with_fine_substeps(spec, load):
    """Freezing ventilation/herd over the step costs little: 5-min vs 10 x 30 s over a day."""
    W, U = _week(seed=5, n=288)
    xa = xb = initial_state(W[0], spec, load, U[0])
    err = 0.0
    for k in range(len(W)):
        xa, _ = step(xa, U[k], W[k], load, spec, 300.0)
        for _ in range(10):
            xb, _ = step(xb, U[k], W[k], load, spec, 30.0)
        err = max(err, abs(xa[0] - xb[0]))
    assert err < 0.2  # K; hourly random command jumps of up to full range
    assert abs(xa[3] - xb[3]) / xb[3] < 0.01


def test_energy_accounting_is_physically_plausible(spec, load):
    w = weather(20.0, 50.0, 0.0, 0.0)
    x = initial_state(w, spec)
    _, full = step(x, command(vent=1.0, damper=1.0), w, load, spec)
    _, half = step(x, command(vent=0.5, damper=1.0), w, load, spec)
    p_full_kw = float(full.e_fan_kwh) * 12
    # sheet 3.5: 24-39 W per 1000 m3/h at ~25 Pa; 1.4-3.6 kW at 72,000 m3/h
    sfp = p_full_kw * 1000 / (float(full.vent_m3h) / 1000)
    assert 20.0 < sfp < 40.0
    assert 70_000 < float(full.vent_m3h) < 100_000
    assert 0.12 < float(half.e_fan_kwh) / float(full.e_fan_kwh) < 0.3  # VFD: 15-25 % at 50 % flow
    _, heat = step(x, command(vent=0.1, heat=1.0, damper=0.3, light=1.0), w, load, spec)
    assert float(heat.e_heat_kwh) == pytest.approx(spec.heater.capacity_kw / 12)
    assert float(heat.fuel_kwh) == pytest.approx(spec.heater.capacity_kw / 12 / spec.heater.efficiency)
    assert float(heat.gas_m3) == pytest.approx(float(heat.fuel_kwh) / 9.6)
    assert float(heat.e_light_kwh) == pytest.approx(spec.lights.power_w / 1000 / 12)
    _, cool = step(x, command(vent=1.0, cool=1.0), weather(35.0, 20.0), load, spec)
    assert float(cool.e_cool_kwh) == pytest.approx(spec.cooler.pump_kw / 12)
    # water = dry-air mass flow x humidity-ratio rise across the pad
    w_o = ps.humidity_ratio(35.0, 20.0, 86_860.0)
    assert float(cool.water_l) > 0
    assert float(cool.water_l) < float(cool.vent_m3h) / 12 * 1.0 * (ps.w_sat(35.0, 86_860.0) - w_o)


def test_direct_gas_heater_adds_co2_and_moisture(spec, load):
    w = weather(-5.0, 70.0, 0.0, 0.0)
    u0 = command(vent=0.15, heat=0.0, damper=0.3)
    u1 = command(vent=0.15, heat=1.0, damper=0.3)
    x0 = steady_state(u0, w, load, spec)
    x1 = steady_state(u1, w, load, spec)
    assert x1[3] > x0[3] + 100  # sheet 3.5: 30 kW at 9,600 m3/h -> about +390 ppm
    assert x1[0] > x0[0]


def test_derived_quantities(spec):
    w = weather(25.0, 50.0, 0.0, 0.0)
    p = 86_860.0
    x = np.array([25.0, 25.0, float(ps.humidity_ratio(25.0, 50.0, p)), 800.0])
    d = derived(x, w, spec, command(vent=1.0))
    assert d["rh_in_pct"] == pytest.approx(50.0, abs=1e-6)
    assert d["thi_in"] == pytest.approx(71.8, abs=0.05)
    assert d["dewpoint_c"] == pytest.approx(13.86, abs=0.1)  # Magnus/ASHRAE: 25 degC, 50 % -> 13.9 degC
    assert 0.2 < d["air_speed_ms"] < 1.0
    batch = derived(np.tile(x, (3, 1)), w, spec)
    assert batch["rh_in_pct"].shape == (3,)


def test_bad_shapes_raise_clear_errors(spec, load):
    with pytest.raises(ValueError, match="last axis"):
        step(np.zeros(3), command(), weather(), load, spec)
    with pytest.raises(ValueError, match="U must have shape"):
        rollout(np.zeros(4), np.zeros((12, 5)), np.zeros((12, 5)), load, spec)


def test_spec_copy_recomputes_derived_constants(spec):
    _ = spec.g_ground_w_k, spec.ua_env_w_k
    tm = spec.thermal_mass.model_copy(update={"ground_u_w_m2k": 0.0})
    sp = spec.model_copy(update={"thermal_mass": tm})
    assert sp.g_ground_w_k == 0.0 and spec.g_ground_w_k > 0.0


def test_bad_barn_file_names_file_and_field(tmp_path):
    import yaml

    from models.climate.spec import BarnSpecError, default_barn_path, load_barn_spec

    raw = yaml.safe_load(default_barn_path().read_text())
    raw["barn"]["fans"]["capacity_m3h"] = -1.0
    raw["barn"]["inlet"]["cd"] = "wide"
    bad = tmp_path / "bad_barn.yaml"
    bad.write_text(yaml.safe_dump(raw))
    with pytest.raises(BarnSpecError) as ei:
        load_barn_spec(bad)
    msg = str(ei.value)
    assert "bad_barn.yaml" in msg and "fans.capacity_m3h" in msg and "inlet.cd" in msg
    with pytest.raises(BarnSpecError, match="cannot read"):
        load_barn_spec(tmp_path / "missing.yaml")
