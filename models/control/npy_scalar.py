"""numpy's element rules for one float64 inside compiled code (numba): np.clip, np.maximum and
np.minimum as numpy computes them on this machine's SIMD loops, NaN and signed-zero ties
included, so that a compiled loop gives the array code's values bit for bit."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def clip(x, lo, hi):
    """np.clip of one float64: a NaN passes and x wins a tie with a bound (a signed zero kept)."""
    t = lo if lo > x else x  # noqa: FURB136 (numpy's tie and NaN rule, explicit)
    return hi if hi < t else t  # noqa: FURB136


@njit(cache=True)
def maximum(a, b):
    """np.maximum of two float64: a NaN wins, b wins a tie (a signed zero)."""
    if math.isnan(a):
        return a
    return a if a > b else b  # noqa: FURB136


@njit(cache=True)
def minimum(a, b):
    """np.minimum of two float64: a NaN wins, b wins a tie (a signed zero)."""
    if math.isnan(a):
        return a
    return a if a < b else b  # noqa: FURB136
