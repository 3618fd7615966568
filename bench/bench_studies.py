"""Benchmark: a sweep's partitions through Dagster, in-process beside the worker pool and the
multiprocess executor, and the per-partition overhead (launch, imports, numba cache, inputs)
beside the compute.

Each executor runs the same sweep (`barntwin sweep`, scenarios x seeds, N days) in a fresh
DAGSTER_HOME and KStore, interleaved per repeat; a 1-day sweep of the same partitions measures
the overhead (its compute is 1/N of the long one's).

    .venv/bin/python bench/bench_studies.py [--scenarios B0,B3] [--seeds 0,1] [--days 7] [--repeats 1]
        [--executors in_process,pool,multiprocess]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BARNTWIN = Path(sys.executable).with_name("barntwin")


def sweep(tmp: str, executor: str, scenarios: str, seeds: str, days: int, workers: int) -> float:
    """Wall seconds of one `barntwin sweep` in its own DAGSTER_HOME and KStore."""
    home = Path(tempfile.mkdtemp(dir=tmp))
    cmd = [str(BARNTWIN), "sweep", "--scenarios", scenarios, "--seeds", seeds, "--days", str(days),
           "--executor", executor, "--workers", str(workers), "--kstore", str(home / "k.duckdb")]
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=False,
                       env={**os.environ, "DAGSTER_HOME": str(home)})
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{p.stderr[-2000:]}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenarios", default="B0,B3")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--days", type=int, default=7)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--executors", default="in_process,pool,multiprocess")
    a = ap.parse_args()
    executors = a.executors.split(",")
    n_runs = len(a.scenarios.split(",")) * len(a.seeds.split(","))
    print(f"{n_runs} partitions ({a.scenarios} x seeds {a.seeds}), {os.cpu_count()} CPUs, "
          f"load {os.getloadavg()[0]:.1f}")
    walls: dict[tuple[str, int], list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        sweep(tmp, "in_process", a.scenarios, a.seeds, 1, a.workers)   # untimed: numba cache, first imports
        for _ in range(a.repeats):
            for days in (1, a.days):
                for ex in executors:
                    walls.setdefault((ex, days), []).append(sweep(tmp, ex, a.scenarios, a.seeds, days, a.workers))
    med = {k: statistics.median(v) for k, v in walls.items()}
    print(f"{'executor':14s} {'1 d wall s':>10s} {f'{a.days} d wall s':>11s} {'overhead s/run':>14s} "
          f"{'compute s/run-day':>17s}")
    for ex in executors:
        w1, wn = med[ex, 1], med[ex, a.days]
        per_day = (wn - w1) / (a.days - 1) if a.days > 1 else float("nan")
        print(f"{ex:14s} {w1:10.1f} {wn:11.1f} {(w1 - per_day) / n_runs:14.1f} {per_day / n_runs:17.2f}")
    first = executors[0]
    for ex in executors[1:]:
        print(f"{ex} speed-up over {first} ({a.days} d): {med[first, a.days] / med[ex, a.days]:.2f}x")
    if {"pool", "multiprocess"} <= set(executors):
        print(f"pool speed-up over multiprocess ({a.days} d): {med['multiprocess', a.days] / med['pool', a.days]:.2f}x")


if __name__ == "__main__":
    main()
