import numpy as np

from models.control.forecast import (
    NoisyForecast,
    PerfectForecast,
    PersistenceClimatologyForecast,
    PersistenceForecast,
)

W = np.column_stack([np.linspace(0, 10, 50), np.full(50, 50.0), np.full(50, 2.0),
                     np.r_[np.zeros(25), np.full(25, 500.0)], np.full(50, 870.0)])


def test_perfect_and_persistence():
    f = PerfectForecast()(W, 45, 12)
    assert f.shape == (12, 5) and np.array_equal(f[:5], W[45:50]) and np.all(f[5:] == W[49])
    p = PersistenceForecast()(W, 10, 12)
    assert np.all(p == W[10])


def test_noisy_is_seeded_exact_now_and_grows_with_lead():
    a = NoisyForecast(seed=3)(W, 10, 12)
    b = NoisyForecast(seed=3)(W, 10, 12)
    c = NoisyForecast(seed=4)(W, 10, 12)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.array_equal(a[0], W[10])
    n = 2000
    errs = np.array([NoisyForecast(seed=s)(W, 10, 12)[:, 0] - W[10:22, 0] for s in range(n)])
    sd = errs.std(axis=0, ddof=1)
    assert sd[1] < sd[6] < sd[11]
    # the AR(1) error started at 0 has variance 1 - phi^(2j) after j steps, scaled by
    # sigma_1h * sqrt(j / 12): sd_j = 1 K * sqrt(j / 12) * sqrt(1 - 0.9^(2j)) (0.91 K at j = 11);
    # a sample sd of n normal draws has relative standard error 1 / sqrt(2 (n - 1)): allow 5 of them
    j = np.arange(1, 12)
    expected = 1.0 * np.sqrt(j / 12) * np.sqrt(1 - 0.9 ** (2 * j))
    tol = 5 * expected / np.sqrt(2 * (n - 1))
    assert np.all(np.abs(sd[1:] - expected) < tol), (sd[1:], expected, tol)



# ---- persistence plus diurnal climatology ----------------------------------------------------

def _series(n_days: int, spd: int = 24, phi: float = 0.95, seed: int = 0) -> np.ndarray:
    """Hourly rows: a fixed diurnal cycle plus an AR(1) anomaly of coefficient phi in every column."""
    rng = np.random.default_rng(seed)
    n = n_days * spd
    h = np.arange(n) % spd
    cycle = np.column_stack([15 + 6 * np.sin(2 * np.pi * h / spd), 50 - 15 * np.sin(2 * np.pi * h / spd),
                             3 + np.cos(2 * np.pi * h / spd), np.maximum(0, 800 * np.sin(np.pi * (h - 6) / 12)),
                             np.full(n, 870.0)])
    a = np.zeros((n, 5))
    for i in range(1, n):
        a[i] = phi * a[i - 1] + rng.standard_normal(5) * (1.0, 3.0, 0.3, 20.0, 0.5)
    return cycle + a


def test_persistence_climatology_is_the_damped_anomaly_on_the_past_days_climatology():
    spd, days, k, H = 24, 60, 60 * 24 + 7, 12          # day 60, 07:00
    W = _series(62, spd)
    f = PersistenceClimatologyForecast(days=days, steps_per_day=spd)(W, k, H)
    # the formula written out: c = mean of days 0..59 at each hour; rho = lag-1 autocorrelation
    past = W[:days * spd]
    c = np.array([past[s::spd].mean(axis=0) for s in range(spd)])
    anom = past - c[np.arange(days * spd) % spd]
    rho = (anom[:-1] * anom[1:]).sum(axis=0) / (anom[:-1] ** 2).sum(axis=0)
    lead = np.arange(H)[:, None]
    expect = c[(k + np.arange(H)) % spd] + rho ** lead * (W[k] - c[k % spd])
    expect = np.clip(expect, [-60, 0, 0, 0, 500], [60, 100, 60, 1400, 1100])
    expect[:, 3] = np.where(c[(k + np.arange(H)) % spd, 3] <= 0, 0.0, expect[:, 3])
    assert np.allclose(f, expect, rtol=0, atol=1e-9)
    assert np.array_equal(f[0], W[k])                                     # now is now
    # independent expectations: rho estimates the generating AR(1) coefficient, and the
    # climatology the diurnal cycle (sd of a 60-day mean of an AR(1) anomaly, well under 2 K)
    assert np.all(np.abs(rho[:3] - 0.95) < 0.05)
    assert abs(c[6, 0] - 21.0) < 2.0 and abs(c[18, 0] - 9.0) < 2.0


def test_persistence_climatology_never_reads_the_future_and_starts_as_persistence():
    spd, H = 24, 12
    W = _series(10, spd, seed=1)
    fc = PersistenceClimatologyForecast(days=5, steps_per_day=spd)
    for k in (3, 2 * spd + 5, 7 * spd + 23):
        a = fc(W, k, H)
        W2 = W.copy()
        W2[k + 1:] += np.random.default_rng(k).normal(0, 5, W2[k + 1:].shape)   # another future
        b = PersistenceClimatologyForecast(days=5, steps_per_day=spd)(W2, k, H)
        assert np.array_equal(a, b)
    assert np.array_equal(fc(W, 5, H), np.repeat(W[5][None, :], H, axis=0))   # day 0: no past day
    # deterministic and independent of the call history (the per-day cache)
    x1 = fc(W, 6 * spd + 3, H)
    fc(W, 2 * spd, H)
    assert np.array_equal(fc(W, 6 * spd + 3, H), x1)
    assert np.array_equal(x1, PersistenceClimatologyForecast(days=5, steps_per_day=spd)(W, 6 * spd + 3, H))


def test_persistence_climatology_beats_persistence_at_long_leads_on_a_diurnal_series():
    """Murphy (1992): the combination is at least as accurate as persistence; at a 12 h lead of a
    series dominated by the diurnal cycle it must be clearly better."""
    spd, H = 24, 13
    W = _series(40, spd, phi=0.9, seed=2)
    pc = PersistenceClimatologyForecast(days=14, steps_per_day=spd)
    e_pc, e_p = [], []
    for k in range(20 * spd, 39 * spd):
        e_pc.append(pc(W, k, H)[12, 0] - W[k + 12, 0])
        e_p.append(W[k, 0] - W[k + 12, 0])
    assert np.sqrt(np.mean(np.square(e_pc))) < 0.5 * np.sqrt(np.mean(np.square(e_p)))


def test_persistence_climatology_rows_equal_the_formula_bit_for_bit():
    """The forecast from the day's kept rows (one slice, rho^lead once a day) against the formula
    on the slots (k + j) mod steps_per_day: the same bits at every step of two days, slots across
    midnight and horizons longer than a day included."""
    spd = 24
    W = _series(12, spd)
    fc = PersistenceClimatologyForecast(days=5, steps_per_day=spd)
    for k in range(6 * spd, 8 * spd):
        for H in (1, 12, 30, 60):
            got = fc(W, k, H)
            c, rho = fc.climatology(W, k // spd)
            slots = (k + np.arange(H)) % spd
            want = c[slots] + rho[None, :] ** np.arange(H)[:, None] * (W[k] - c[k % spd])[None, :]
            want = np.clip(want, [-60, 0, 0, 0, 500], [60, 100, 60, 1400, 1100])
            want[:, 3] = np.where(c[slots, 3] <= 0.0, 0.0, want[:, 3])
            want[0] = W[k]
            np.testing.assert_array_equal(got.view(np.uint64), want.view(np.uint64))
