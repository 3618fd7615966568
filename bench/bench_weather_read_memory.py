"""Benchmark: peak memory of reading a large one-minute weather file (normalized CSV).

Writes an N-row one-minute normalized CSV (default 4.3 M rows, ~8.2 years; values from a smooth
synthetic diurnal/seasonal cycle, only the size matters here), then reads it with
``models.weather.pipeline.read_files`` in a fresh subprocess and prints that process's peak RSS
against two baselines measured in the same run on the same machine: the process after importing
the reader (no file read) and the in-memory size of the frame the read returns.

    .venv/bin/python bench/bench_weather_read_memory.py [rows]
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]

CHILD = """
import resource, sys
sys.path.insert(0, {repo!r})
from pathlib import Path
from models.weather.pipeline import ChainParams, read_files
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
if {read}:
    df = read_files([Path({path!r})], ChainParams(format="normalized_csv"))
    frame_mb = df.memory_usage(deep=True).sum() / 2**20
    rows = len(df)
else:
    frame_mb, rows = 0.0, 0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(base / 1024, peak / 1024, frame_mb, rows)
"""


def write_minute_file(path: Path, rows: int) -> None:
    """A one-minute normalized CSV of ``rows`` rows from 2015-01-01 UTC, written in blocks."""
    block = 500_000
    t0 = pd.Timestamp("2015-01-01", tz="UTC")
    with open(path, "w") as fh:
        fh.write("time_utc,temp_c,rh_pct,wind_ms,wind_dir_deg,pressure_hpa,rain_mm,cloud_frac\n")
        for start in range(0, rows, block):
            i = np.arange(start, min(rows, start + block))
            day = i / 1440.0
            temp = 14 + 12 * np.sin(2 * np.pi * (day - 110) / 365.25) + 6 * np.sin(2 * np.pi * (day % 1 - 0.375))
            rh = np.clip(55 - 1.5 * (temp - 14), 5, 100)
            df = pd.DataFrame({
                "time_utc": (t0 + pd.to_timedelta(i, unit="min")).strftime("%Y-%m-%dT%H:%M:%SZ"),
                "temp_c": temp.round(1), "rh_pct": rh.round(0), "wind_ms": (2 + np.sin(i / 97.0)).round(1),
                "wind_dir_deg": (i % 360).astype(float), "pressure_hpa": (870 + np.sin(i / 5000.0)).round(1),
                "rain_mm": 0.0, "cloud_frac": ((np.sin(i / 3000.0) + 1) / 2).round(2)})
            df.to_csv(fh, header=False, index=False)


def measure(path: Path, read: bool) -> tuple[float, float, float, int]:
    code = CHILD.format(repo=str(REPO), path=str(path), read=read)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    base, peak, frame, rows = out.stdout.split()
    return float(base), float(peak), float(frame), int(rows)


def main() -> None:
    rows = int(sys.argv[1]) if len(sys.argv) > 1 else 4_300_000
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "minute.csv"
        write_minute_file(path, rows)
        size_mb = path.stat().st_size / 2**20
        base, _, _, _ = measure(path, read=False)
        _, peak, frame_mb, n = measure(path, read=True)
    print(f"file: {n:,} rows, {size_mb:.0f} MB")
    print(f"after import (baseline): {base:8.0f} MB RSS")
    print(f"peak while reading     : {peak:8.0f} MB RSS")
    print(f"frame returned         : {frame_mb:8.0f} MB")
    print(f"read cost              : {(peak - base) / frame_mb:8.2f} x the returned frame "
          f"({(peak - base) * 2**20 / n:.0f} bytes/row above the baseline)")


if __name__ == "__main__":
    main()
