import numpy as np

from models.control.forecast import NoisyForecast, PerfectForecast, PersistenceForecast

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
