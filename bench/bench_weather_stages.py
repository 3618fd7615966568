"""Benchmark: the pure weather -> CCLL stages (no Dagster) on the embedded 9.4-year Qazvin record.

Prints wall time per stage and, as the in-run baseline, one ``np.interp`` of a single column onto
the same 5-min grid (the floor of any resampler); ``to_5min`` is reported as a ratio to it.

    .venv/bin/python bench/bench_weather_stages.py
"""

from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from models.guidance.ccll import assign_contexts, fit_contexts
from models.weather.clean import clean_weather
from models.weather.daily import aggregate_daily
from models.weather.readers import read_meteomanz_synop
from models.weather.resample import to_5min
from models.weather.timeaxis import sync_time

EMBEDDED = REPO / "data" / "weather" / "qazvin_40731_synop_3h_2015-2024.csv.gz"


def timed(label, fn, *a, **kw):
    t0 = time.perf_counter()
    out = fn(*a, **kw)
    dt = time.perf_counter() - t0
    print(f"{label:<34s}: {dt:7.2f} s")
    return out, dt


def main() -> None:
    raw, _ = timed("read (reader, not a stage)", read_meteomanz_synop, EMBEDDED)
    res, t_clean = timed("clean_weather", clean_weather, raw)
    syn, t_sync = timed("sync_time", sync_time, res.clean)
    f5, t_5 = timed("to_5min (site GHI shaping)", to_5min, syn, 3.0, lat_deg=36.27, lon_deg=50.0)
    daily, t_d = timed("aggregate_daily", aggregate_daily, f5)
    model, t_f = timed("fit_contexts", fit_contexts, daily)
    _, t_a = timed("assign_contexts", assign_contexts, model, daily)
    t = syn["time_utc"].astype("int64").to_numpy() / 1e9
    g = f5["time_utc"].astype("int64").to_numpy() / 1e9
    t0 = time.perf_counter()
    np.interp(g, t, syn["temp_c"].to_numpy(float))
    base = time.perf_counter() - t0
    total = t_clean + t_sync + t_5 + t_d + t_f + t_a
    print(f"{'baseline np.interp, one column':<34s}: {base:7.3f} s")
    print(f"to_5min / baseline                : {t_5 / base:7.1f} x  ({len(f5):,} slots, "
          f"{f5.shape[1]} columns)")
    print(f"stages total (clean..assign)      : {total:7.2f} s;  peak RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
