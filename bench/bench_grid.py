"""Grid load shedding on the Qazvin hot week: B0 and the bio-economic MPC (B3), with and without the
look-ahead tail that lets the MPC see the shedding window and pre-cool.

Runs ``barntwin simulate`` (in process) from 2018-07-10 for 7 days with ``--grid shed=12-16``
(no grid power for fans, pads and lights from 12:00 to 16:00 local, no generator unless
``--generator-kw``) for B0 and for the MPC at each ``--tails`` value (hours; 0 = the MPC blind
to the schedule, as before), and prints per run: hours at THI >= 72 and >= 79, the largest THI
and indoor temperature inside the shedding windows, the mean indoor and structure temperature
in the hour before them, HVAC energy (fan + heater fuel + pad pump, kWh), diesel (L), the margin
per head-day (EUR; docs/metrics.md #9, with the herd's gain and intake the growth response
table gives for each 5-minute climate, models/control/bioeconomic.GrowthPricer, the same
response the MPC prices), the first alarm's lead before a window (min) and the wall time.

    .venv/bin/python bench/bench_grid.py [--prices eu] [--days 7] [--tails 0,4,8,12] [--generator-kw 0]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
from bench.bench_bioeconomic import WEEKS, _figures

SHED = "shed=12-16"


def _run(controller: str, days: int, prices: str, grid: str, tail: int | None, out: Path) -> tuple[pd.DataFrame, float]:
    from pipelines.commands.simulate import simulate_command

    t0 = time.perf_counter()
    df = simulate_command(weather="default", start=WEEKS["hot"], days=days, controller=controller, prices=prices,
                          grid=grid, tail_hours=tail, out=str(out))
    return df, time.perf_counter() - t0


def _margin(df: pd.DataFrame, pr, diesel_l: float) -> float:
    """Margin per head-day, EUR: gain and intake from the growth response of every step's climate."""
    from models.climate.spec import default_barn
    from models.control.bioeconomic import GrowthPricer
    from models.evaluation.metrics import money_per_head_day
    from models.guidance.sarg import herd_guidance

    hd = default_barn().herd_default
    g = herd_guidance(hd.mass_kg, hd.gain_kg_d)
    fa, fd = GrowthPricer(hd.mass_kg).fractions(df["t_in_c"], df["rh_in_pct"], df["air_speed_ms"])
    days = len(df) * 300.0 / 86400.0
    adg = np.full(max(1, round(days)), g.adg_tn_kg_d * float(np.mean(fa)))
    dmi = np.full(adg.size, g.dmi_tn_kg_d * float(np.mean(fd)))
    grid_kwh = float((df["e_fan_kwh"] + df["e_cool_kwh"] + df["e_light_kwh"])[~df["off_grid"]].sum())
    m = money_per_head_day(adg, dmi, grid_kwh, float(df["fuel_kwh"].sum()), float(df["water_l"].sum()),
                           hd.n_head, pr)
    return m["margin_per_head_day"] - pr.diesel_eur_l * diesel_l / (hd.n_head * adg.size)


def _event_figures(df: pd.DataFrame) -> dict:
    """THI and T inside the windows, the hour before them, and the first alarm's lead."""
    off = df["off_grid"].to_numpy(bool)
    start = np.flatnonzero(off & ~np.r_[False, off[:-1]])
    before = np.zeros(len(df), bool)
    for s in start:
        before[max(0, s - 12):s] = True
    lead = []
    alarm = df["grid_alarm"].to_numpy(bool) if "grid_alarm" in df else np.zeros(len(df), bool)
    for s in start:   # the 12 h before a window (the previous one ended 20 h before)
        a = np.flatnonzero(alarm[max(0, s - 144):s])
        lead.append((min(s, 144) - a[0]) * 5.0 if a.size else 0.0)
    return {"THI max shed": df["thi_in"][off].max(), "T_in max shed C": df["t_in_c"][off].max(),
            "T_in h before C": df["t_in_c"][before].mean(), "T_struct h before C": df["t_struct_c"][before].mean(),
            "CO2 max shed ppm": df["co2_ppm"][off].max(), "alarm lead min": float(np.mean(lead)) if lead else 0.0}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--prices", default="eu")
    ap.add_argument("--days", type=int, default=7)
    ap.add_argument("--tails", default="0,4,8,12", help="the MPC's tail hours to run, comma list")
    ap.add_argument("--generator-kw", type=float, default=0.0)
    a = ap.parse_args()
    from models.control.prices import price_scenario

    pr = price_scenario(a.prices)
    grid = SHED + (f",generator_kw={a.generator_kw:g}" if a.generator_kw > 0 else "")
    runs = [("b0", None)] + [("mpc", int(t)) for t in a.tails.split(",")]
    cols = {}
    with tempfile.TemporaryDirectory() as tmp:
        for ctrl, tail in runs:
            name = "B0" if ctrl == "b0" else f"B3 tail {tail} h"
            df, wall = _run(ctrl, a.days, a.prices, grid, tail, Path(tmp) / f"{ctrl}_{tail}.csv")
            f = _figures(df, pr)
            diesel = float(df["diesel_l"].sum())
            cols[name] = {"h THI>=72": f["h THI>=72"], "h THI>=79": f["h THI>=79"], **_event_figures(df),
                          "HVAC kWh": f["HVAC kWh"], "diesel L": diesel,
                          "margin EUR/head-day": _margin(df, pr, diesel), "wall s": wall}
            print(f"  {name}: done in {wall:.0f} s", flush=True)
    t = pd.DataFrame(cols)
    print(f"\nhot week from {WEEKS['hot']}, {a.days} d, grid {grid}, prices {a.prices}")
    print(t.to_string(float_format=lambda v: f"{v:,.2f}"))
    base = t.get("B3 tail 0 h")
    if base is not None:
        for c in t.columns:
            if c.startswith("B3 tail") and c != "B3 tail 0 h":
                d = t[c] - base
                print(f"{c} - tail 0: h THI>=79 {d['h THI>=79']:+.2f}, THI max shed {d['THI max shed']:+.2f}, "
                      f"T_in max shed {d['T_in max shed C']:+.2f} K, margin {d['margin EUR/head-day']:+.4f} EUR/head-day")
    return 0


if __name__ == "__main__":
    sys.exit(main())
