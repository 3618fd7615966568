"""Cost terms against hand-computed values of simple trajectories."""

import numpy as np

from models.control.command import Guidance
from models.control.cost import (
    SafetyLimits,
    SwitchingWeights,
    Tariff,
    bio_benefit,
    comfort_cost,
    conflict_cost,
    energy_cost,
    safety_cost,
    switching_cost,
)

G = Guidance(t_low_c=10, t_high_c=20, thi_max=74, rh_max_pct=80, rh_min_pct=40)


def test_comfort_zero_inside_band_and_kh_outside():
    H = 12
    t = np.array([np.full(H, 15.0), np.full(H, 22.0)])
    thi = np.full((2, H), 60.0); rh = np.full((2, H), 60.0)
    c = comfort_cost(t, thi, rh, G)
    assert c[0] == 0.0
    # 1 h out of band (1) plus 2 K for 1 h (2 K h)
    assert np.isclose(c[1], 1.0 + 2.0)


def test_energy_cost_uses_tariff_per_kind():
    e = np.zeros((1, 12, 4)); e[0, :, 0] = 1.0; e[0, :, 1] = 2.0
    tar = Tariff(electricity_per_kwh=1.0, fuel_per_kwh=0.5)
    cost, kwh = energy_cost(e, tar, np.full(12, 12.0))
    assert np.isclose(kwh[0], 36.0) and np.isclose(cost[0], 12 * 1.0 + 24 * 0.5)
    night = Tariff(night_factor=0.5, night_start_h=22, night_end_h=6).prices(np.array([23.0, 12.0]))
    assert night[0, 0] == 0.5 and night[1, 0] == 1.0


def test_safety_hard_violation_only_beyond_limits():
    lim = SafetyLimits()
    H = 4
    t = np.full((2, H), 15.0); rh = np.full((2, H), 60.0); thi = np.full((2, H), 65.0)
    co2 = np.array([np.full(H, 2000.0), np.full(H, 3500.0)])
    soft, hard = safety_cost(t, co2, rh, thi, lim)
    assert soft[0] == 0 and hard[0] == 0
    assert hard[1] > 0 and soft[1] > 0


def test_conflict_counts_heat_with_excess_vent_and_heat_with_cool():
    U = np.zeros((3, 12, 5))
    U[0, :, 0] = 0.2; U[0, :, 1] = 1.0          # heat at ventilation need: no conflict
    U[1, :, 0] = 0.6; U[1, :, 1] = 1.0          # heat with 0.6 vent vs need 0.2
    U[2, :, 1] = 0.5; U[2, :, 2] = 0.5; U[2, :, 0] = 0.2
    c = conflict_cost(U, 0.2)
    assert c[0] == 0.0
    assert np.isclose(c[1], 1.0 * (0.6 - 0.22))
    assert np.isclose(c[2], 0.25)


def test_switching_penalises_change_sudden_and_reversal():
    w = SwitchingWeights(change=1, sudden=10, reversal=100, tv=0)
    u_prev = np.array([0.5, 0, 0, 0, 0])
    U = np.array([u_prev, [0.6, 0, 0, 0, 0], [0.8, 0, 0, 0, 0], [0.4, 0, 0, 0, 0]])
    last_dir = np.array([1.0, 0, 0, 0, 0])  # vent last went up
    s = switching_cost(U, u_prev, last_dir, w)
    assert list(s) == [0, 1, 11, 101]


def test_bio_benefit_prefers_thermoneutral():
    g = Guidance(tnz_low_c=5, tnz_high_c=22)
    t = np.array([np.full(12, 15.0), np.full(12, 0.0), np.full(12, 27.0)])
    thi = np.full((3, 12), 60.0)
    b = bio_benefit(t, thi, g)
    assert b[0] == 0.0 and np.isclose(b[1], -5.0) and np.isclose(b[2], -5.0)
