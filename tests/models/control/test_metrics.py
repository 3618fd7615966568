"""Metric definitions (section 5.3) against hand-counted sequences."""

import numpy as np

from models.control.command import Guidance
from models.control.metrics import comfort_pct, smoothness, tdis_kh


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


