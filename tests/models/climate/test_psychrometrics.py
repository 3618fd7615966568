"""Psychrometrics against published reference values (ASHRAE Fundamentals 2017 ch. 1; IAPWS)."""

import numpy as np
import pytest

from models.climate import psychrometrics as ps

P_QAZVIN = 86_860.0  # Pa, physics sheet 3.4 [C] from ASHRAE eq. 3 at 1,280 m


@pytest.mark.parametrize(
    "z_m, p_kpa",
    # ASHRAE Fundamentals 2017, ch. 1, Table 1 (standard atmosphere)
    [(0.0, 101.325), (500.0, 95.461), (1000.0, 89.875), (1500.0, 84.556), (2000.0, 79.495)],
)
def test_standard_atmosphere_pressure_matches_ashrae_table_1(z_m, p_kpa):
    assert ps.site_pressure_pa(z_m) / 1000.0 == pytest.approx(p_kpa, abs=0.005)


def test_site_pressure_at_qazvin_is_86_9_kpa():
    assert ps.site_pressure_pa(1280.0) / 1000.0 == pytest.approx(86.86, abs=0.01)


@pytest.mark.parametrize(
    "t_c, p_kpa",
    # saturation pressure over liquid water (IAPWS-95 / ASHRAE 2017 Table 3)
    [(0.01, 0.61165), (10.0, 1.2282), (20.0, 2.3393), (25.0, 3.1699), (30.0, 4.2470), (40.0, 7.3849)],
)
def test_saturation_pressure_matches_steam_tables(t_c, p_kpa):
    assert ps.p_ws_pa(t_c) / 1000.0 == pytest.approx(p_kpa, rel=1e-3)


def test_saturation_over_ice_below_freezing():
    # IAPWS sublimation pressure at -10 degC: 259.9 Pa; at -20 degC: 103.3 Pa
    assert ps.p_ws_pa(-10.0, over_ice=True) == pytest.approx(259.9, rel=2e-3)
    assert ps.p_ws_pa(-20.0, over_ice=True) == pytest.approx(103.3, rel=2e-3)


def test_ashrae_example_1_at_sea_level():
    """ASHRAE Fundamentals 2017 ch. 1, Example 1: 40 degC db, 20 degC wb, 101.325 kPa -> W = 0.00652,
    RH = 14 %, dew point about 7.7 degC."""
    p = 101_325.0
    w = 0.00652
    assert ps.wet_bulb(40.0, w, p) == pytest.approx(20.0, abs=0.1)
    assert ps.relative_humidity(40.0, w, p) == pytest.approx(14.2, abs=0.5)
    assert ps.dew_point(w, p) == pytest.approx(7.7, abs=0.2)
    # W_s* from the steam-table p_ws(20 degC) = 2.3393 kPa and ASHRAE eq. 23
    assert ps.w_sat(20.0, p) == pytest.approx(0.621945 * 2.3393 / (101.325 - 2.3393), rel=1e-3)


@pytest.mark.parametrize(
    "t_c, rh, w_gkg",
    # physics sheet 3.4 [C], W at 86.9 kPa
    [(0.0, 80.0, 3.52), (10.0, 70.0, 6.22), (20.0, 60.0, 10.21), (35.0, 25.0, 10.24)],
)
def test_humidity_ratio_at_87_kpa(t_c, rh, w_gkg):
    assert ps.humidity_ratio(t_c, rh, 86_900.0) * 1000.0 == pytest.approx(w_gkg, abs=0.02)


def test_humidity_ratio_formula_is_0622_pv_over_p_minus_pv():
    pv = 1500.0
    assert ps.humidity_ratio_from_pv(pv, P_QAZVIN) == pytest.approx(0.621945 * pv / (P_QAZVIN - pv))


def test_wet_bulb_at_qazvin_summer_afternoon():
    # physics sheet 3.4: wet bulb at 35 degC / 25 % and 86.9 kPa is 19.5 degC
    w = ps.humidity_ratio(35.0, 25.0, 86_900.0)
    assert ps.wet_bulb(35.0, w, 86_900.0) == pytest.approx(19.5, abs=0.15)


def test_wet_bulb_satisfies_the_psychrometric_equation_independently():
    rng = np.random.default_rng(1)
    t = rng.uniform(0, 45, 200)
    rh = rng.uniform(5, 100, 200)
    p = rng.uniform(80_000, 101_325, 200)
    w = ps.humidity_ratio(t, rh, p)
    tw = ps.wet_bulb(t, w, p)
    # ASHRAE eq. 33 with saturation from Buck (1981), an independent saturation formula
    pws = 611.21 * np.exp((18.678 - tw / 234.5) * (tw / (257.14 + tw)))
    ws = 0.621945 * pws / (p - pws)
    w_back = ((2501 - 2.326 * tw) * ws - 1.006 * (t - tw)) / (2501 + 1.86 * t - 4.186 * tw)
    assert np.max(np.abs(w_back - w)) < 2e-5
    assert np.all(tw <= t + 1e-9)
    assert np.all(tw >= ps.dew_point(w, p) - 1e-9)


def test_dew_point_is_where_air_saturates():
    rng = np.random.default_rng(2)
    w = rng.uniform(0.0005, 0.03, 100)
    td = ps.dew_point(w, P_QAZVIN)
    assert np.allclose(ps.w_sat(td, P_QAZVIN), w, rtol=1e-9)


def test_dry_air_density_at_altitude():
    # physics sheet 3.4: dry-air density at 20 degC is 1.032 kg/m3 at 86.9 kPa (1.204 at sea level)
    assert ps.dry_air_density(20.0, 0.0, 86_900.0) == pytest.approx(1.032, abs=0.002)
    assert ps.dry_air_density(20.0, 0.0, 101_325.0) == pytest.approx(1.204, abs=0.002)


@pytest.mark.parametrize("t, rh, thi", [(22.0, 60.0, 68.6), (25.0, 50.0, 71.8)])
def test_thi_nrc_examples(t, rh, thi):
    assert ps.thi_nrc(t, rh) == pytest.approx(thi, abs=0.05)


def test_enthalpy_ashrae_form():
    # h = 1.006 t + W (2501 + 1.86 t) kJ/kg, at 25 degC, W = 0.010 -> 25.15 + 25.475 = 50.625 kJ/kg
    assert ps.enthalpy_j_kg(25.0, 0.010) / 1000.0 == pytest.approx(50.625, abs=1e-6)


def test_wet_bulb_newton_agrees_with_bisection():
    rng = np.random.default_rng(3)
    t = rng.uniform(-25, 48, 5000)
    rh = rng.uniform(1, 100, 5000)
    p = rng.uniform(80_000, 101_325, 5000)
    w = ps.humidity_ratio(t, rh, p)
    lo, hi = ps.dew_point(w, p) - 1.0, t.copy()
    for _ in range(60):  # plain bisection on ASHRAE eq. 33
        mid = 0.5 * (lo + hi)
        ws = ps.w_sat(mid, p)
        wm = ((2501 - 2.326 * mid) * ws - 1.006 * (t - mid)) / (2501 + 1.86 * t - 4.186 * mid)
        hi = np.where(wm > w, mid, hi)
        lo = np.where(wm > w, lo, mid)
    assert np.max(np.abs(ps.wet_bulb(t, w, p) - 0.5 * (lo + hi))) < 1e-6


def test_fast_wet_bulb_is_close_and_never_below():
    rng = np.random.default_rng(4)
    t = rng.uniform(-25, 48, 20000)
    rh = rng.uniform(1, 100, 20000)
    p = rng.uniform(80_000, 101_325, 20000)
    w = ps.humidity_ratio(t, rh, p)
    d = ps.wet_bulb_fast(t, w, p) - ps.wet_bulb(t, w, p, iterations=8)
    assert d.min() > -1e-9 and d.max() < 0.01


def test_scalar_calls_equal_the_array_calls_bit_for_bit():
    """The loops call the psychrometrics one row at a time (numpy float64 or Python floats): the
    same values, bit for bit, as the array calls element by element."""
    rng = np.random.default_rng(5)
    t, rh = rng.uniform(-30, 50, 300), rng.uniform(1, 100, 300)
    rh[:8] = [0.0, -0.0, -5.0, 100.0, 120.0, np.nan, 1e-300, 99.99999999]   # the clip to 0..100 %
    p = rng.uniform(80e3, 101e3, 300)
    w = ps.humidity_ratio(t, rh, p)
    arrays = {"p_ws": ps.p_ws_pa(t), "w": w, "rh": ps.relative_humidity(t, w, p), "thi": ps.thi_nrc(t, rh),
              "wb": ps.wet_bulb_fast(t, w, p)}
    for i in range(len(t)):
        for conv in (np.float64, float):
            ti, rhi, pi, wi = conv(t[i]), conv(rh[i]), conv(p[i]), conv(w[i])
            one = {"p_ws": ps.p_ws_pa(ti), "w": ps.humidity_ratio(ti, rhi, pi),
                   "rh": ps.relative_humidity(ti, wi, pi), "thi": ps.thi_nrc(ti, rhi), "wb": ps.wet_bulb_fast(ti, wi, pi)}
            for name, v in one.items():
                a = arrays[name][i]
                assert np.float64(v).view(np.uint64) == a.view(np.uint64) or (np.isnan(v) and np.isnan(a)), (name, i)
