"""Bit-for-bit frame comparison for the tests of the chunked weather chain."""

import numpy as np
import pandas as pd


def assert_bits_equal(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Same columns, dtypes and values; floats compared by bit pattern (NaN, -0.0 included)."""
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    for c in a.columns:
        assert a[c].dtype == b[c].dtype, c
        x, y = a[c], b[c]
        if pd.api.types.is_float_dtype(x.dtype):
            i = np.flatnonzero(x.to_numpy().view(np.int64) != y.to_numpy().view(np.int64))
            assert i.size == 0, f"{c}: {i.size} values differ, first at row {i[:1]}: {x.iloc[i[0]]!r} vs {y.iloc[i[0]]!r}"
        else:
            pd.testing.assert_series_equal(x.reset_index(drop=True), y.reset_index(drop=True), check_exact=True)
