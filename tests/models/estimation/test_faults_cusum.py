"""The fault detector's CUSUM step against its definition: Page's test on the log-likelihood
ratio of the readings under each hypothesis against the estimator's prediction, computed here with
scipy's multivariate normal density (Basseville & Nikiforov 1993, ch. 2)."""

import math

import numpy as np
from scipy.stats import multivariate_normal

from models.estimation.faults import cusum_step


def _llr(y, y_h, y0, S):
    keep = np.isfinite(y) & np.isfinite(np.diag(S))
    if not keep.any():
        return 0.0
    Sk = S[np.ix_(keep, keep)]
    return (multivariate_normal(y_h[keep], Sk).logpdf(y[keep])
            - multivariate_normal(y0[keep], Sk).logpdf(y[keep]))


def test_the_cusum_adds_each_active_hypothesis_llr_floored_at_zero():
    rng = np.random.default_rng(7)
    for _ in range(50):
        A = rng.normal(size=(3, 3))
        S = A @ A.T + np.diag([0.1, 4.0, 2500.0])
        y, y0 = rng.normal(size=3) * [1, 3, 80], rng.normal(size=3) * [1, 3, 80]
        if rng.random() < 0.3:
            y[rng.integers(3)] = math.nan   # a missing reading leaves its row out
        Y_h = y0 + rng.normal(size=(3, 3)) * [1, 3, 80]
        g0 = rng.random(3) * 5.0
        active = rng.random(3) < 0.7
        g = g0.copy()
        cusum_step(g, active, y, Y_h, y0, S)
        for i in range(3):
            expected = max(0.0, g0[i] + (_llr(y, Y_h[i], y0, S) if active[i] else 0.0))
            assert math.isclose(g[i], expected, rel_tol=1e-9, abs_tol=1e-9), (i, g[i], expected)


def test_a_reading_nearer_the_hypothesis_raises_its_sum():
    S = np.diag([0.09, 4.0, 2500.0])
    y0 = np.array([25.0, 50.0, 1500.0])
    Y_h = np.array([[26.0, 48.0, 1700.0], y0 + 0.0, y0 + 0.0])
    g = np.zeros(3)
    cusum_step(g, np.array([True, True, False]), Y_h[0].copy(), Y_h, y0, S)
    assert g[0] > 0.0 and g[1] == 0.0 and g[2] == 0.0
