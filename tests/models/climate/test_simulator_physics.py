"""Physics the simulator must obey: property-based (hypothesis) over the input range."""

import numpy as np
from _climate_helpers import command, weather
from hypothesis import given, settings
from hypothesis import strategies as st

from models.climate import psychrometrics as ps
from models.climate.simulator import HerdLoad, derived, initial_state, step

fl = st.floats
T_OUT = fl(-20.0, 40.0)
RH = fl(5.0, 100.0)
WIND = fl(0.0, 10.0)
GHI = fl(0.0, 1000.0)
P_HPA = fl(820.0, 900.0)
MASS = fl(150.0, 900.0)
GAIN = fl(0.3, 1.5)
FRAC = fl(0.0, 1.0)


def _no_sinks(spec):
    """Barn whose only exchange with the outside is air and envelope: no ground, no sky deficit."""
    tm = spec.thermal_mass.model_copy(update={"ground_u_w_m2k": 0.0})
    so = spec.solar.model_copy(update={"delta_r_lw_wm2": 0.0})
    return spec.model_copy(update={"thermal_mass": tm, "solar": so})


@settings(max_examples=40, deadline=None)
@given(T_OUT, RH, WIND, GHI, P_HPA, MASS, GAIN, fl(30, 120))
def test_indoor_never_below_outdoor_at_full_ventilation(spec, t, rh, wind, ghi, p, m, g, n):
    """Herd and sun only add heat; without heating or cooling the air cannot end up colder than
    outdoors (ground and night-sky sinks removed so that the herd effect is isolated)."""
    sp = _no_sinks(spec)
    w = weather(t, rh, wind, ghi, p)
    u = command(vent=1.0, heat=0.0, cool=0.0, damper=1.0)
    x = initial_state(w, sp)
    load = HerdLoad(n, m, g)
    for _ in range(200):
        x, _ = step(x, u, w, load, sp)
        assert x[0] >= t - 1e-9
        assert x[1] >= t - 1e-9


@settings(max_examples=30, deadline=None)
@given(fl(-20.0, 38.0), RH, WIND, GHI, fl(250.0, 900.0), fl(0.8, 1.5))
def test_default_barn_steady_state_above_outdoor_at_full_ventilation(spec, t, rh, wind, ghi, m, g):
    """The default barn (cold ground, night sky included): bulls of 250 kg and more keep the steady
    indoor temperature above outdoors at full ventilation (physics sheet 3.6, summer floor)."""
    w = weather(t, rh, wind, ghi)
    u = command(vent=1.0, damper=1.0)
    x = initial_state(w, spec, HerdLoad(120, m, g), u)
    for _ in range(6):  # and the steady state really is one
        x2, _ = step(x, u, w, HerdLoad(120, m, g), spec)
    assert np.allclose(x2[:2], x[:2], atol=1e-3)
    assert x[0] > t


@settings(max_examples=40, deadline=None)
@given(T_OUT, RH, WIND, GHI, P_HPA, FRAC, FRAC, FRAC)
def test_evaporative_cooling_never_below_outdoor_wet_bulb(spec, load, t, rh, wind, ghi, p, vent, cool, damper):
    w = weather(t, rh, wind, ghi, p)
    u = command(vent=vent, cool=cool, damper=damper)
    x = initial_state(w, spec)
    _, f = step(x, u, w, load, spec)
    w_o = ps.humidity_ratio(t, rh, p * 100)
    t_wb = ps.wet_bulb(t, w_o, p * 100)
    assert f.t_supply_c >= t_wb - 1e-6
    assert f.t_supply_c <= t + 1e-9
    # supply air never supersaturated, water used only when cooling
    assert ps.relative_humidity(f.t_supply_c, f.w_supply_kgkg, p * 100) <= 100.0 + 1e-6
    assert f.water_l >= 0.0
    if cool == 0.0:
        assert f.water_l == 0.0


def test_full_pad_cooling_at_qazvin_summer_matches_sheet(spec, load):
    """Physics sheet 3.6: 80 % pad at 35 degC / 25 %, 86.9 kPa -> 22.6 degC supply air (~76 %)."""
    w = weather(35.0, 25.0, 0.0, 0.0, 869.0)
    spec_no_inf = spec.model_copy(update={"infiltration": spec.infiltration.model_copy(update={"ach_base": 1e-9, "ach_per_ms": 0.0})})
    _, f = step(initial_state(w, spec), command(vent=1.0, cool=1.0), w, load, spec_no_inf)
    assert abs(float(f.t_supply_c) - 22.6) < 0.3
    assert abs(float(ps.relative_humidity(f.t_supply_c, f.w_supply_kgkg, 86_900.0)) - 76.0) < 3.0
    # water = dry-air flow x humidity-ratio rise: about 85,000 m3/h x 1.0 kg/m3 x 4.9 g/kg ~ 400 L/h
    assert 250.0 < float(f.water_l) * 12 < 550.0


@settings(max_examples=40, deadline=None)
@given(fl(-20.0, 30.0), fl(60.0, 100.0), FRAC, FRAC, fl(15.0, 35.0), fl(0.9, 1.0))
def test_rh_never_exceeds_100_condensation_is_accounted(spec, load, t, rh, vent, damper, t_in0, sat0):
    """Start warm and nearly saturated, then ventilate with cold air: supersaturation is condensed
    (and counted), RH stays <= 100 %, and the moisture balance still closes."""
    w = weather(t, rh, 1.0, 0.0)
    p = 86_860.0
    x = np.array([t_in0, t_in0, sat0 * float(ps.w_sat(t_in0, p)), 1500.0])
    u = command(vent=vent, damper=damper)
    total_cond = 0.0
    for _ in range(24):
        w0 = x[2]
        x, f = step(x, u, w, load, spec)
        rh_in = derived(x, w, spec)["rh_in_pct"]
        assert rh_in <= 100.0 + 1e-6
        assert f.condensation_kg >= 0.0
        total_cond += float(f.condensation_kg)
        dm = spec.m_da_kg * (x[2] - w0)
        assert abs(dm - (f.m_vapour_prod_kg + f.m_vapour_vent_kg - f.condensation_kg)) < 1e-9 * spec.m_da_kg


def test_condensation_happens_when_saturated_air_is_chilled(spec, load):
    w = weather(-15.0, 90.0, 0.0, 0.0)
    # warm saturated air over a cold structure, fans off: the air cools faster than it is flushed
    x = np.array([25.0, -10.0, float(ps.w_sat(25.0, 86_860.0)) * 0.999, 800.0])
    x1, f = step(x, command(vent=0.0, damper=0.0), w, load, spec)
    assert f.condensation_kg > 1.0
    assert abs(derived(x1, w, spec)["rh_in_pct"] - 100.0) < 1e-6  # saturated, not beyond
    assert f.q_cond_w > 0.0  # latent heat released into the air


@settings(max_examples=25, deadline=None)
@given(T_OUT, RH, fl(0.02, 1.0), FRAC, MASS, GAIN)
def test_co2_steady_state_is_outdoor_plus_production_over_ventilation(spec, t, rh, vent, damper, m, g):
    load = HerdLoad(120, m, g)
    w = weather(t, rh, 2.0, 0.0)
    u = command(vent=vent, damper=damper)
    x = initial_state(w, spec, load, u)
    for _ in range(100):
        x, f = step(x, u, w, load, spec, dt_s=3600.0)
    # independent closed form: G (mol/s) from hpu x 0.185 m3/h at 20 degC/101.325 kPa,
    # molar ventilation p V / (R T) of the outdoor supply air
    t_in = np.clip(x[0], 5.0, 30.0)
    phi20 = 6.44 * m**0.70 + 13.3 * g * (6.28 + 0.0188 * m) / (1 - 0.3 * g)
    hpu = 120 * phi20 * (1 + 4e-5 * (20 - t_in) ** 3) / 1000.0
    g_mol = hpu * 101325 * 0.185 / (8.314462618 * 293.15) / 3600.0
    n_vent = 86_860.0 * (float(f.vent_m3h) / 3600.0) / (8.314462618 * (t + 273.15))
    ref = 420.0 + 1e6 * g_mol / n_vent
    assert abs(x[3] - ref) / (ref - 420.0) < 0.005


@settings(max_examples=30, deadline=None)
@given(T_OUT, RH, WIND, GHI, P_HPA, FRAC, FRAC, FRAC, FRAC, st.sampled_from([0.0, 1.0]), MASS, GAIN, st.sampled_from([60.0, 300.0, 3600.0]))
def test_stable_and_bounded_for_every_input_in_range(spec, t, rh, wind, ghi, p, v, h, c, d, li, m, g, dt):
    w = weather(t, rh, wind, ghi, p)
    u = command(v, h, c, d, li)
    x = initial_state(w, spec)
    load = HerdLoad(120, m, g)
    for _ in range(50):
        x, _ = step(x, u, w, load, spec, dt_s=dt)
        assert np.all(np.isfinite(x))
        # bounds from physics: nothing colder than the coldest source (outdoor -20, ground 14,
        # sky sink ~ -2 K), the hottest case (sealed barn, 60 kW heater, 40 degC outdoors) stays
        # below T_out + all gains / (UA + infiltration) ~ T_out + 70 K; RH <= 100 %
        assert -25.0 < x[0] < t + 75.0 and -25.0 < x[1] < t + 75.0
        assert x[2] >= 0.0 and derived(x, w, spec)["rh_in_pct"] <= 100.0 + 1e-6
        assert 400.0 <= x[3] < 100_000.0
