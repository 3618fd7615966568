"""Child process of test_kstore_faults.py: one write window that replaces weather_daily by
``n`` rows; the parent sets BARNTWIN_KSTORE_FAULT so the process is killed inside it."""

import sys

import pandas as pd

from warehouse.kstore import KStore, replace_table

if __name__ == "__main__":
    path, n = sys.argv[1], int(sys.argv[2])
    df = pd.DataFrame({"date": pd.date_range("2021-01-01", periods=n, freq="D").date,
                       "tmean_c": [float(i) for i in range(n)]})
    with KStore(path).writer() as con:
        replace_table(con, "weather_daily", df)
