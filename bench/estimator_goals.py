"""The goals of the learning twin read from an evaluation's runs (one row per run, every seed and
price scenario): per period and price scenario, paired by seed, B3 against B0 and B1.

Goals: B3's hours at THI >= 72 no more than B0's at every seed, at <= 0.70x B0's HVAC energy;
B3's margin at least B0's and B1's as a paired mean over the seeds (with its 95 % interval,
Student's t); no more heat-limited days than B0; the estimates consistent (the truth within 2 sd
on >= 90 % of the days, every factor); the fan-capacity error at the end at most half its
nominal error; no fault alarm without a fault. Prints a Markdown table of each goal with its
figures, and what each of B3's layers buys (B3 minus each B3-no_* ablation, paired by seed).

    .venv/bin/python bench/estimator_goals.py RUNS [--write runs.csv]

RUNS: a runs.csv (as written by --write) or the segments folder of an evaluation
(``.../studies/runs/site=default``), whose row.parquet files it reads.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

FACTORS = ("fan_capacity", "envelope_ua", "pad_efficiency", "thermal_mass", "herd")


def read_runs(path: Path) -> pd.DataFrame:
    """One row per run: the runs.csv or every run=*/row.parquet of a segments folder, with the
    run's period ('full' or the window of its start date) from its key."""
    if path.is_file():
        return pd.read_csv(path)
    rows = []
    for d in sorted(path.glob("run=*")):
        if (d / "row.parquet").exists():
            r = pd.read_parquet(d / "row.parquet")
            r["run"] = d.name.removeprefix("run=")
            rows.append(r)
    return pd.concat(rows, ignore_index=True)


def _paired(a: pd.Series, b: pd.Series) -> tuple[float, float, float, int]:
    """(mean of a - b over the shared seeds, its 95 % interval low and high, n)."""
    d = (a - b).dropna()
    n = len(d)
    if n < 2:
        return float(d.mean()) if n else np.nan, np.nan, np.nan, n
    half = stats.t.ppf(0.975, n - 1) * d.std(ddof=1) / np.sqrt(n)
    return float(d.mean()), float(d.mean() - half), float(d.mean() + half), n


def goals(runs: pd.DataFrame, period: str, prices: str) -> list[tuple[str, str, str]]:
    """(goal, met / missed, figures) of one period and price scenario."""
    sel = runs[(runs["period"] == period) & (runs["price_scenario"] == prices)]
    by = {s: g.set_index("seed") for s, g in sel.groupby("scenario")}
    if not {"B0", "B3"} <= set(by):
        return []
    b0, b3, b1 = by["B0"], by["B3"], by.get("B1")
    out = []
    hot = b3["welfare_thi72_h"] <= b0["welfare_thi72_h"]
    out.append(("B3 hours at THI >= 72 <= B0's, every seed", _met(hot.all()),
                " / ".join(f"{a:.0f} vs {b:.0f}" for a, b in zip(b3["welfare_thi72_h"], b0["welfare_thi72_h"], strict=True))))
    ratio = b3["energy_kwh_head_day"] / b0["energy_kwh_head_day"]
    out.append(("B3 HVAC energy <= 0.70x B0's, every seed", _met((ratio <= 0.70).all()),
                " / ".join(f"{r:.2f}x" for r in ratio)))
    for name, other in (("B0", b0), ("B1", b1)):
        if other is None:
            continue
        m, lo, hi, n = _paired(b3["margin_per_head_day"], other["margin_per_head_day"])
        out.append((f"B3 margin >= {name}'s (paired mean over {n} seeds)", _met(m >= 0),
                    f"{m:+.4f} EUR/head-d, 95 % interval {lo:+.4f} .. {hi:+.4f}"))
    if "heat_stress_days" in b3:
        out.append(("B3 heat-limited days <= B0's, every seed",
                    _met((b3["heat_stress_days"] <= b0["heat_stress_days"]).all()),
                    " / ".join(f"{a:.0f} vs {b:.0f}" for a, b in zip(b3["heat_stress_days"], b0["heat_stress_days"], strict=True))))
    if "est_in_2sd_min_pct" in b3:
        worst = {f: b3[f"est_in_2sd_pct_{f}"].min() for f in FACTORS}
        out.append(("B3 estimates within 2 sd on >= 90 % of the days, every factor and seed",
                    _met(min(worst.values()) >= 90.0), ", ".join(f"{f} {v:.0f} %" for f, v in worst.items())))
        out.append(("B3 fan error at the end <= half its nominal error, every seed",
                    _met((b3["est_fan_error_ratio"] <= 0.5).all()),
                    " / ".join(f"{r:.2f}" for r in b3["est_fan_error_ratio"])))
        out.append(("no fault alarm without a fault (B3)", _met((b3["fault_alarm_days"].fillna(0) == 0).all()),
                    f"{b3['fault_alarm_days'].fillna(0).sum():.0f} alarm days"))
    return out


def layer_pairs(runs: pd.DataFrame, period: str, prices: str) -> list[tuple[str, str, str, str]]:
    """What each of B3's layers buys: B3 minus each ablation (B3-no_*) paired by seed, with 95 %
    intervals: (ablation, margin EUR/head-d, hours at THI >= 72, HVAC kWh/head-d)."""
    sel = runs[(runs["period"] == period) & (runs["price_scenario"] == prices)]
    by = {s: g.set_index("seed") for s, g in sel.groupby("scenario")}
    if "B3" not in by:
        return []
    out = []
    for name in sorted(s for s in by if s.startswith("B3-no_")):
        cells = []
        for col, fmt in (("margin_per_head_day", "{:+.4f}"), ("welfare_thi72_h", "{:+.0f}"),
                         ("energy_kwh_head_day", "{:+.3f}")):
            m, lo, hi, n = _paired(by["B3"][col], by[name][col])
            cells.append(f"{fmt.format(m)} ({fmt.format(lo)} .. {fmt.format(hi)}, n={n})")
        out.append((name, *cells))
    return out


def _met(ok) -> str:
    return "met" if bool(ok) else "**missed**"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", type=Path)
    ap.add_argument("--write", type=Path, help="write the runs as one CSV")
    a = ap.parse_args()
    runs = read_runs(a.runs)
    if "period" not in runs:
        runs["period"] = np.where(runs["run"].str.contains(r"\.1000d\."), "full",
                                  np.where(runs["run"].str.contains(r"\.127d\."), "summer", "peak_heat"))
    if a.write:
        runs.to_csv(a.write, index=False)
    for period in sorted(runs["period"].unique()):
        for prices in sorted(runs["price_scenario"].unique()):
            rows = goals(runs, period, prices)
            if rows:
                print(f"\n### {period}, {prices}\n\n| goal | | figures |\n|---|---|---|")
                for g, m, f in rows:
                    print(f"| {g} | {m} | {f} |")
            pairs = layer_pairs(runs, period, prices)
            if pairs:
                print(f"\n### What each layer buys B3: B3 minus the ablation, paired by seed ({period}, {prices})\n\n"
                      "| ablation | margin, EUR/head-d | hours at THI >= 72 | HVAC kWh/head-d |\n|---|---|---|---|")
                for row in pairs:
                    print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    sys.exit(main())
