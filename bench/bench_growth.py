"""Growth model timings: 1000 days for one animal (original mode and barn mode) and for the
120-head herd (barn mode), CPU seconds (process_time: robust to other jobs) and ratios.

Baselines: the single-animal original mode measured in this run, and the original R program's
own simulation time for the published case a (2.094 s for 615 days, runtime_s of
shared/data/ligaps/reference/a_charolais_diet1_housed_summary.csv; about 12 s per whole run).
Target (issue 4): the herd-year (120 head x 365 days) under 1 s.

Run: .venv/bin/python bench/bench_growth.py [--days 1000]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from models.growth.barn_mode import BarnGrowthModel, load_herd_config
from models.growth.simulate import run_original
from models.growth.weather_input import read_original_weather

R_SIM_S_615_DAYS = 2.094     # the original's runtime_s for case a (see docstring)


def cpu(fn):
    t = time.process_time()
    w = time.perf_counter()
    out = fn()
    return time.process_time() - t, time.perf_counter() - w, out


def indoor(days: int) -> pd.DataFrame:
    doy = np.arange(days)
    t = 18 + 8 * np.sin(2 * np.pi * (doy - 100) / 365)        # Qazvin-like barn year
    return pd.DataFrame({"t_mean_c": t, "rh_pct": 55.0, "air_speed_ms": 0.6})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=int, default=1000)
    ap.add_argument("--head", type=int, default=120)
    a = ap.parse_args()
    w = read_original_weather(REPO / "data" / "ligaps" / "FRACHA19982012.csv")
    cfg = load_herd_config(REPO / "config" / "herd_default.yaml")
    ind = indoor(a.days)
    rows = []
    c, wall, r = cpu(lambda: run_original(w, diet=1, housing="stable", n_days=a.days))
    base = c / len(r.daily)
    rows.append(("original mode, 1 animal (scalar, exact)", len(r.daily), 1, c, wall))
    c, wall, _ = cpu(lambda: BarnGrowthModel.run(cfg, ind, n_head=1, seed=0))
    rows.append(("barn mode, 1 animal", a.days, 1, c, wall))
    for tnz in ("per_animal", "herd_mean", "off"):
        cf = cfg.model_copy(update={"tnz": tnz})
        c, wall, _ = cpu(lambda cf=cf: BarnGrowthModel.run(cf, ind, n_head=a.head, seed=0))
        rows.append((f"barn mode, herd (tnz={tnz})", a.days, a.head, c, wall))
    print(f"{'case':44s} {'days':>5s} {'head':>5s} {'cpu_s':>8s} {'wall_s':>8s} "
          f"{'ms/day':>8s} {'herd-yr_s':>9s} {'x orig/day':>10s}")
    for name, days, head, c, wall in rows:
        per_day = c / days
        print(f"{name:44s} {days:5d} {head:5d} {c:8.2f} {wall:8.2f} {per_day * 1e3:8.2f} "
              f"{per_day * 365 * (120 / head if head > 1 else 1):9.2f} {per_day / base:10.2f}")
    print(f"original R program, case a: {R_SIM_S_615_DAYS / 615 * 1e3:.2f} ms/day "
          f"(one animal); python original mode: {base * 1e3:.2f} ms/day "
          f"({R_SIM_S_615_DAYS / 615 / base:.1f}x faster)")
    print("target: herd-year (120 head x 365 d) < 1 s cpu")


if __name__ == "__main__":
    main()
