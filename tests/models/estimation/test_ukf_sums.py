"""The UKF's in-place sums give numpy's expressions bit for bit (the filter's numbers must not
move when its temporaries go)."""

import numpy as np

from models.estimation import ukf


def test_add_outer_and_symmetric_are_numpys_expressions():
    rng = np.random.default_rng(3)
    for n, q in ((13, 13), (13, 3), (3, 3)):
        A = rng.normal(size=(n, q))
        a, b, w = rng.normal(size=n), rng.normal(size=q), float(rng.normal())
        expected = A + w * np.outer(a, b)
        got = A.copy()
        ukf._add_outer(got, w, a, b)
        np.testing.assert_array_equal(got, expected)
    P = rng.normal(size=(13, 13))
    np.testing.assert_array_equal(ukf._symmetric(P.copy()), 0.5 * (P + P.T))
