"""Metric definitions (section 5.3) against hand-counted sequences."""

import numpy as np

from models.control.command import Guidance
from models.control.metrics import comfort_pct, run_report, smoothness, tdis_kh


def test_smoothness_counts_by_definition():
    vent = [0.2, 0.2, 0.5, 0.505, 0.4, 0.4, 0.7, 0.7]  # changes: +.3, -.1, +.3 (0.005 ignored)
    u = np.zeros((len(vent), 5)); u[:, 0] = vent
    s = smoothness(u)
    assert s["changes"] == 3 and s["sudden"] == 2 and s["reversals"] == 2
    assert np.isclose(s["tv"], 0.3 + 0.005 + 0.105 + 0.3)


def test_comfort_and_tdis():
    g = Guidance(t_low_c=10, t_high_c=20)
    t = np.array([15.0, 22.0, 8.0, 15.0])
    thi = np.array([60, 60, 60, 76.0]); rh = np.full(4, 60.0)
    assert comfort_pct(t, thi, rh, g) == 25.0
    assert np.isclose(tdis_kh(t, g), (2 + 2) * 300 / 3600)


def test_run_report_on_a_trace():
    K = 288
    tr = {"t_in_c": np.full(K, 15.0), "thi_in": np.full(K, 60.0), "rh_in_pct": np.full(K, 60.0),
          "co2_ppm": np.full(K, 1000.0), "u_vent": np.full(K, 0.2), "u_heat": np.zeros(K),
          "u_cool": np.zeros(K), "u_damper": np.full(K, 0.3), "u_light": np.zeros(K),
          "e_fan_kwh": np.full(K, 0.1), "e_heat_kwh": np.zeros(K), "e_cool_kwh": np.zeros(K),
          "e_light_kwh": np.zeros(K), "t_out_c": np.full(K, 30.0), "rh_out_pct": np.full(K, 20.0)}
    r = run_report(tr, n_head=120)
    assert r["comfort_pct"] == 100.0 and r["changes"] == 0 and r["outdoor_comfort_pct"] == 0.0
    assert np.isclose(r["energy_kwh_per_head_day"], 28.8 / 120)
