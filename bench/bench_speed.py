"""Benchmark: the issue-15 speed and memory figures, the current tree beside a baseline revision
measured in the same run on the same machine (interleaved, so load on a shared machine hits
both alike), printed as ratios.

Cases, each in a fresh subprocess per tree (its peak RSS its own):
  episode     a B3 episode (default MPC: 46 candidates x H 12, bio-economic objective) of N days
              after an untimed pass of each tree (its numba cache) and one untimed warm-up day;
              steps/s over the days after the first S (the calves enter at ~42 kg, below the
              growth-response table, for a few days), extrapolated to 1000 days
  loop        the default MPC in the closed loop on real Qazvin summer and winter steps
              (tests/models/control/data): CPU (process) time per step, the least load-sensitive
  breakdown   one day of that episode under cProfile: ms per decision in candidates, rollout and
              cost terms, safety filter, recorder, plant, the rest of the loop and the daily work
  weather     the weather chain alone (read, clean, sync, 5-min grid, daily, CCLL): wall, peak RSS
  single      `barntwin run --select '*single_episode' --days D` (weather chain + episode through
              Dagster): wall and peak RSS (/usr/bin/time -v)
  late        (--late D1,D2,..) windows late in the default 1000-day episode (the single_episode
              config): the current tree runs the episode once to the last D, keeping the
              checkpoint of each D (untimed); then both trees resume from the same checkpoints
              (after an untimed pass that fills each tree's numba cache) and run --late-window days (7: one tuner proposal per window, the tuner's share
              of a day grows with its history); steps/s (wall and CPU) over days 2..N of each
              window (the set-up and the first day, printed apart, left out), extrapolated to
              1000 days from the periods' mean
  windows     (--windows DATE:BW:UNCERTAINTY,..) B3 episodes of --window-days days from DATE with
              the herd entering at BW kg (empty: the configured entry) under the uncertainty preset
              ('uncertain': the evaluation's persistence-climatology forecast, plant mismatch and
              sensor noise; 'none'), both trees interleaved after an untimed pass of every window
              (each tree's numba cache starts empty: functions first called on a later day would
              compile inside the timed days): CPU steps/s and CPU s per day after an
              untimed warm-up day, timed over days 2..N (the set-up and the first day left
              out), and whether the two trees' steps and days frames are equal bit
              for bit (a hash of every value's bytes, floats as their bit patterns)
  gas         (--gas DATE:BW:UNCERTAINTY,..) B3 windows of the current tree with the gas layer off
              and on, interleaved: CPU steps/s and their ratio (the layer's cost)
  full        (--full) the real 1000-day B3 episode of the current tree

    .venv/bin/python bench/bench_speed.py [--baseline-rev main] [--days 3] [--repeats 2]
        [--single-days 30] [--late 150,500,850] [--late-window 7] [--full] [--skip single,weather]
        [--windows 2017-07-01:500:uncertain,2016-03-01::none] [--window-days 7]
        [--gas 2017-01-05:450:none,2017-07-01:500:uncertain]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _revs import git, revision_tree

REPO = Path(__file__).resolve().parents[1]

PREP = r"""
import json, sys
sys.path.insert(0, {tree!r})
from pipelines.commands.evaluate import prepare_inputs
inp = prepare_inputs()
inp["weather_5min"].to_parquet({tmp!r} + "/w5.parquet")
inp["ccll_daily"].drop(columns=["vector_json"], errors="ignore").to_parquet({tmp!r} + "/ccll.parquet")
print(json.dumps({{}}))
"""

EPISODE = r"""
import json, resource, sys, time
sys.path.insert(0, {tree!r})
import pandas as pd
from assets.settings import episode_config, load_settings
from models.episode import reference_growth, run_episode
from models.guidance.sarg import sarg_reference
w5, ccll = pd.read_parquet({tmp!r} + "/w5.parquet"), pd.read_parquet({tmp!r} + "/ccll.parquet")
cfg = episode_config(load_settings()).model_copy(update={{"n_days": {days}, "start_date": "2016-03-01",
                                                         "scenario": "B3"}})
t = time.perf_counter()
ref = sarg_reference(reference_growth(cfg), cfg.n_days)
ref_s = time.perf_counter() - t
run_episode(w5, ccll, ref, cfg.model_copy(update={{"n_days": 1}}))   # numba cache, imports
marks = []
def on_day(day, steps, row, ck):
    marks.append((time.perf_counter(), 0.0, float(row.get("bw_kg", float("nan")))))
t = time.perf_counter()
res = run_episode(w5, ccll, ref, cfg, on_day=on_day)
wall = time.perf_counter() - t
(t_a, _, bw_a), (t_b, _, _) = marks[{skip} - 1], marks[-1]
late = ({days} - {skip}) * cfg.steps_per_day
print(json.dumps({{"wall_s": wall, "ref_s": ref_s, "steps_per_s": late / (t_b - t_a),
                  "decide_s": res.meta["decide_s"] / ({days} * cfg.steps_per_day), "bw_at_skip_kg": bw_a,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "comfort_pct": float(res.days["comfort_pct"].mean())}}))
"""

CHECKPOINTS = r"""
import json, sys
sys.path.insert(0, {tree!r})
import pandas as pd
from assets.settings import episode_config, load_settings
from models.episode import run_episode
w5, ccll = pd.read_parquet({tmp!r} + "/w5.parquet"), pd.read_parquet({tmp!r} + "/ccll.parquet")
cfg = episode_config(load_settings()).model_copy(update={{"n_days": 1000}})   # --days 1000
days, cks = {days!r}, {{}}
class Done(Exception):
    pass
def on_day(day, steps, row, ck):
    if day in days:
        cks[day] = {{"checkpoint": ck(), "date": row["date"], "bw_kg": row["bw_kg"]}}
    if day >= max(days):
        raise Done
try:
    run_episode(w5, ccll, None, cfg, on_day=on_day)
except Done:
    pass
json.dump(cks, open({tmp!r} + "/late_checkpoints.json", "w"))
print(json.dumps({{"n_days": cfg.n_days, "scenario": cfg.scenario, "forecast": cfg.forecast,
                  "sensor_noise": cfg.sensor_noise, "plant_mismatch": cfg.plant_mismatch}}))
"""

LATE = r"""
import hashlib, json, sys, time
sys.path.insert(0, {tree!r})
import pandas as pd
from assets.settings import episode_config, load_settings
from models.episode import run_episode
w5, ccll = pd.read_parquet({tmp!r} + "/w5.parquet"), pd.read_parquet({tmp!r} + "/ccll.parquet")
cfg = episode_config(load_settings()).model_copy(update={{"n_days": 1000}})
ck = json.load(open({tmp!r} + "/late_checkpoints.json"))[str({day})]["checkpoint"]
run_episode(w5, ccll, None, cfg.model_copy(update={{"n_days": 1}}))   # numba cache, imports
class Done(Exception):
    pass
rows, marks = [], []
def on_day(day, steps, row, ck):
    rows.append(row)
    marks.append((time.perf_counter(), time.process_time()))
    if len(rows) == {window}:
        raise Done
t, c = time.perf_counter(), time.process_time()
try:
    run_episode(w5, ccll, None, cfg, on_day=on_day, resume=ck)
except Done:
    pass
setup_cpu = marks[0][1] - c   # the episode's set-up (SARG reference, growth tables) and the first day
wall, cpu = marks[-1][0] - marks[0][0], marks[-1][1] - marks[0][1]
n = (len(rows) - 1) * cfg.steps_per_day
print(json.dumps({{"steps_per_s": n / wall, "steps_per_cpu_s": n / cpu, "setup_and_day1_cpu_s": setup_cpu,
                  "days": hashlib.sha256(pd.util.hash_pandas_object(pd.DataFrame(rows)).to_numpy().tobytes()).hexdigest()}}))
"""

WINDOW = r"""
import hashlib, json, os, sys, time
sys.path.insert(0, {tree!r})
import numpy as np
import pandas as pd
from assets.settings import episode_config, load_settings
from models.episode import run_episode
w5, ccll = pd.read_parquet({tmp!r} + "/w5.parquet"), pd.read_parquet({tmp!r} + "/ccll.parquet")
fields = {{k: v for k, v in episode_config(load_settings()).model_dump().items()
          if k not in ("forecast", "plant_mismatch", "sensor_noise")}}
fields.update(n_days={days}, start_date={date!r}, scenario="B3", uncertainty={unc!r})
if "gas" in type(episode_config(load_settings())).model_fields:
    fields["gas"] = {gas!r}
if {bw!r}:
    fields["entry_bw_kg"] = float({bw!r})
cfg = type(episode_config(load_settings()))(**fields)
run_episode(w5, ccll, None, cfg.model_copy(update={{"n_days": 1}}))   # imports (the numba cache: _windows)
def cal():   # the machine's speed now: CPU s of a fixed pure-Python loop
    t = time.process_time()
    s = 0
    for i in range(3_000_000):
        s += i * i
    return time.process_time() - t
steps, rows, marks = [], [], []
def on_day(day, sdf, row, ck):
    marks.append(time.process_time())
    steps.append(sdf)
    rows.append(row)
cal0 = cal()
run_episode(w5, ccll, None, cfg, on_day=on_day)
cal1 = cal()
cpu = marks[-1] - marks[0]   # days 2..N: the episode's set-up and first day left out
h = hashlib.sha256()
for df in (pd.concat(steps, ignore_index=True), pd.DataFrame(rows)):
    for col in df.columns:
        v = df[col].to_numpy()
        h.update(col.encode())
        h.update(v.tobytes() if v.dtype.kind in "fiub" else repr(v.tolist()).encode())
print(json.dumps({{"steps_per_cpu_s": ({days} - 1) * cfg.steps_per_day / cpu, "cpu_s_per_day": cpu / ({days} - 1),
                  "load": os.getloadavg()[0], "hash": h.hexdigest(), "cal_s": 0.5 * (cal0 + cal1)}}))
"""

#: cProfile cumulative-time buckets of one decision (function name suffixes, first match wins)
BUCKETS = {
    "candidates": ("mpc_candidate.py:_candidates", "safety.py:pad_allowed", "safety.py:pad_must_run"),
    "rollout + cost terms + argmin": ("mpc_candidate.py:score", "mpc_candidate.py:score_compiled"),
    "safety filter": ("safety.py:apply",),
    "recorder": ("recorder.py:record",),
    "plant step": ("plant.py:step",),
    "observe + forecast": ("observe.py:observe", "forecast.py:__call__"),
    "day (growth, guidance, learners)": ("loop.py:end_day", "loop.py:start_day"),
}

BREAKDOWN = r"""
import cProfile, json, pstats, sys
sys.path.insert(0, {tree!r})
import pandas as pd
from assets.settings import episode_config, load_settings
from models.episode import run_episode
w5, ccll = pd.read_parquet({tmp!r} + "/w5.parquet"), pd.read_parquet({tmp!r} + "/ccll.parquet")
cfg = episode_config(load_settings()).model_copy(update={{"n_days": 1, "start_date": "2016-07-01", "scenario": "B3"}})
run_episode(w5, ccll, None, cfg)
pr = cProfile.Profile()
pr.enable()
res = run_episode(w5, ccll, None, cfg)
pr.disable()
st = pstats.Stats(pr).stats
out = {{}}
for (path, line, fn), (cc, nc, tt, ct, callers) in st.items():
    out[path.rsplit("/", 1)[-1] + ":" + fn] = out.get(path.rsplit("/", 1)[-1] + ":" + fn, 0.0) + ct
out["_total"] = sum(v[2] for v in st.values())
out["_steps"] = cfg.steps_per_day
print(json.dumps(out))
"""

LOOP = r"""
import json, sys, time
sys.path.insert(0, {tree!r})
import pandas as pd
from models.climate.herd_load import HerdLoad
from models.climate.spec import default_barn
from models.control.command import Guidance
from models.control.factory import make_controller
from models.engine.run import run_closed_loop
spec, out = default_barn(), {{}}
for season in ("summer_2023-07-20", "winter_2024-01-15"):
    df = pd.read_csv({tree!r} + f"/tests/models/control/data/qazvin_{{season}}_3d_5min.csv").iloc[:{steps}]
    W = df[["t_out_c", "rh_out_pct", "wind_ms", "ghi_wm2", "pressure_hpa"]].to_numpy(float)
    ctrl = make_controller("mpc", spec)
    load = HerdLoad(120, 450.0, 1.2, None, 1.0)
    run_closed_loop(ctrl, W[:12], load, spec, Guidance(), hours_local=df["hour_local"].to_numpy(float)[:12])
    t, c = time.perf_counter(), time.process_time()
    r = run_closed_loop(ctrl, W, load, spec, Guidance(), hours_local=df["hour_local"].to_numpy(float))
    out[season.split("_")[0]] = {{"wall_ms": (time.perf_counter() - t) / len(W) * 1e3,
                                 "cpu_ms": (time.process_time() - c) / len(W) * 1e3,
                                 "decide_ms": float(r["decide_s"].mean() * 1e3)}}
print(json.dumps(out))
"""

WEATHER = r"""
import json, resource, sys, time
sys.path.insert(0, {tree!r})
t = time.perf_counter()
from pipelines.commands.evaluate import prepare_inputs
inp = prepare_inputs()
print(json.dumps({{"wall_s": time.perf_counter() - t, "rows_5min": len(inp["weather_5min"]),
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""

SINGLE = ("import sys; sys.path.insert(0, {tree!r}); from pipelines.cli import main; "
          "sys.argv = ['barntwin', 'run', '--select', '*single_episode', '--days', '{days}', '--kstore', {kstore!r}]; "
          "main()")


def _py(code: str, tree: Path, env: dict | None = None) -> dict:
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tree, check=False,
                       env=env or _env(tree))
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or [f"rc {p.returncode}"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def _env(tree: Path, **extra) -> dict:
    return {**os.environ, "PYTHONPATH": str(tree), **extra}


def _single(tree: Path, days: int, tmp: str) -> dict:
    """`barntwin run --select '*single_episode'` of a tree: wall and peak RSS of the largest process."""
    home = Path(tempfile.mkdtemp(dir=tmp))
    code = SINGLE.format(tree=str(tree), days=days, kstore=str(home / "k.duckdb"))
    t = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v", sys.executable, "-c", code], capture_output=True, text=True, cwd=tree,
                       check=False, env=_env(tree, DAGSTER_HOME=str(home)))
    wall = time.perf_counter() - t
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["?"])[-3:]}
    return {"wall_s": wall, "peak_rss_mb": int(m.group(1)) / 1024 if m else float("nan")}


def _buckets(prof: dict) -> dict[str, float]:
    """ms per step of each bucket (cumulative times, the first named function found per bucket)."""
    n = prof["_steps"]
    out = {}
    for name, fns in BUCKETS.items():
        out[name] = sum(prof.get(f, 0.0) for f in fns) / n * 1e3
    out["closed loop, all of it"] = prof.get("loop.py:run", 0.0) / n * 1e3
    out["episode incl. its set-up"] = prof.get("loop.py:run_episode", prof["_total"]) / n * 1e3
    return out


def _interleaved(trees: dict, items: list, repeats: int, run) -> dict:
    """{(tree name, item): results} of run(tree, item) for every item and tree, interleaved, over
    repeats + 1 passes: the first untimed (it fills each tree's numba cache, which starts empty
    for a revision tree), kept only for its errors."""
    res = {(k, i): [] for k in trees for i in items}
    for rep in range(repeats + 1):
        for i in items:
            for k, tree in trees.items():
                r = run(tree, i)
                if rep > 0 or "error" in r:
                    res[k, i].append(r)
    return res


def _late(trees: dict, tmp: str, days: list[int], window: int, repeats: int) -> None:
    """The late-episode case (module docstring): steps/s by period, both trees, and whether their
    day records of each window are equal (a hash of every value)."""
    info = _py(CHECKPOINTS.format(tree=str(REPO), tmp=tmp, days=days), REPO)
    if "error" in info:
        print(f"\nlate windows: checkpoint run ERROR {info['error']}")
        return
    cks = json.loads(Path(tmp, "late_checkpoints.json").read_text())
    res = _interleaved(trees, days, repeats,
                       lambda tree, d: _py(LATE.format(tree=str(tree), tmp=tmp, day=d, window=window), tree))
    print(f"\nlate windows of the default episode ({info}): days D+1..D+{window} resumed from the "
          f"current tree's checkpoint at D, median of {repeats} interleaved runs; steps/s wall (CPU)")
    print(f"{'from day':>8s} {'date':>10s} {'BW kg':>6s} {'baseline':>15s} {'current':>15s} {'CPU ratio':>9s} "
          f"{'records':>8s}")
    cpu_step = {k: [] for k in trees}
    for d in days:
        rs = {k: res[k, d] for k in trees}
        if any("error" in r for v in rs.values() for r in v):
            print(f"{d:8d} ERROR {[r['error'] for v in rs.values() for r in v if 'error' in r][:1]}")
            continue
        cell = {k: (_med(v, "steps_per_s"), _med(v, "steps_per_cpu_s")) for k, v in rs.items()}
        same = len({r["days"] for v in rs.values() for r in v}) == 1
        setup = {k: _med(v, "setup_and_day1_cpu_s") for k, v in rs.items()}
        for k in trees:
            cpu_step[k].append(1.0 / cell[k][1])
        print(f"{d:8d} {cks[str(d)]['date']:>10s} {cks[str(d)]['bw_kg']:6.0f} "
              f"{cell['baseline'][0]:6.0f} ({cell['baseline'][1]:6.0f}) {cell['current'][0]:6.0f} "
              f"({cell['current'][1]:6.0f}) {cell['current'][1] / cell['baseline'][1]:8.2f}x "
              f"{'equal' if same else 'DIFFER':>8s}  set-up + day 1 CPU s {setup['baseline']:.1f} / {setup['current']:.1f}")
    for k, v in cpu_step.items():
        if v:
            print(f"  {k}: 1000 days at the periods' mean CPU time per step: {288000 * statistics.mean(v):.0f} CPU s")


def _windows(trees: dict, tmp: str, spec: str, days: int, repeats: int) -> None:
    """The windows case (module docstring): CPU steps/s of both trees and their records' equality."""
    wins = [tuple(w.split(":")) for w in spec.split(",") if w]
    res = _interleaved(trees, wins, repeats, lambda tree, w: _py(
        WINDOW.format(tree=str(tree), tmp=tmp, days=days, date=w[0], bw=w[1], unc=w[2], gas=True), tree))
    print(f"\nB3 windows of {days} days (median of {repeats} interleaved runs): CPU steps/s (CPU s per day); ratio: "
          "the median of the back-to-back pairs' ratios, and their range (the machine's speed varies by "
          "+-20 % from run to run); per cal: the same with each run's steps per CPU second times the CPU "
          "time of a fixed Python loop timed around it in the same process")
    print(f"{'window':32s} {'baseline':>16s} {'current':>16s} {'ratio':>6s} {'range':>9s} {'per cal':>7s} "
          f"{'range':>9s} {'records':>8s} {'load':>5s}")
    for w in wins:
        rs = {k: res[k, w] for k in trees}
        errs = [r["error"] for v in rs.values() for r in v if "error" in r]
        if errs:
            print(f"{':'.join(w):32s} ERROR {errs[0]}")
            continue
        sps = {k: _med(v, "steps_per_cpu_s") for k, v in rs.items()}
        same = len({r["hash"] for v in rs.values() for r in v}) == 1
        pairs = sorted(c["steps_per_cpu_s"] / b["steps_per_cpu_s"] for b, c in zip(rs["baseline"], rs["current"]))
        norm = sorted(c["steps_per_cpu_s"] * c["cal_s"] / (b["steps_per_cpu_s"] * b["cal_s"])
                      for b, c in zip(rs["baseline"], rs["current"]))
        print(f"{':'.join(w):32s} " + " ".join(f"{sps[k]:7.0f} ({_med(rs[k], 'cpu_s_per_day'):5.3f} s)" for k in trees)
              + f" {statistics.median(pairs):5.2f}x {pairs[0]:5.2f}-{pairs[-1]:4.2f}"
              f" {statistics.median(norm):5.2f}x {norm[0]:5.2f}-{norm[-1]:4.2f} {'equal' if same else 'DIFFER':>8s}"
              f" {statistics.mean(r['load'] for v in rs.values() for r in v):5.1f}")


def _gas(tmp: str, spec: str, days: int, repeats: int) -> None:
    """The gas case: B3 windows of the current tree with the gas layer on and off, interleaved in
    the same run: CPU steps/s and the slowdown of the layer (docs/gas.md)."""
    wins = [tuple(w.split(":")) for w in spec.split(",") if w]
    res = {(g, w): [] for g in (False, True) for w in wins}
    for _ in range(repeats):
        for w in wins:
            for g in (False, True):
                res[g, w].append(_py(WINDOW.format(tree=str(REPO), tmp=tmp, days=days, date=w[0], bw=w[1], unc=w[2],
                                                   gas=g), REPO))
    print(f"\ngas layer, B3 windows of {days} days (median of {repeats} interleaved runs): CPU steps/s")
    print(f"{'window':32s} {'gas off':>9s} {'gas on':>9s} {'on/off':>7s} {'load':>5s}")
    for w in wins:
        rs = {g: res[g, w] for g in (False, True)}
        errs = [r["error"] for v in rs.values() for r in v if "error" in r]
        if errs:
            print(f"{':'.join(w):32s} ERROR {errs[0]}")
            continue
        off, on = _med(rs[False], "steps_per_cpu_s"), _med(rs[True], "steps_per_cpu_s")
        print(f"{':'.join(w):32s} {off:9.0f} {on:9.0f} {on / off:6.2f}x"
              f" {statistics.mean(r['load'] for v in rs.values() for r in v):5.1f}")


def _med(rs: list[dict], k: str) -> float:
    v = [r[k] for r in rs if k in r]
    return statistics.median(v) if v else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline-rev", default=None, help="default: where this branch left main (git merge-base)")
    ap.add_argument("--current-rev", default=None, help="measure this revision instead of the working tree")
    ap.add_argument("--days", type=int, default=10)
    ap.add_argument("--skip-days", type=int, default=7, help="days left out of the steps/s (see above)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--single-days", type=int, default=30)
    ap.add_argument("--loop-steps", type=int, default=144, help="steps per season of the closed-loop case")
    ap.add_argument("--late", default="", help="comma list of days of the 1000-day episode to resume from")
    ap.add_argument("--late-window", type=int, default=7, help="days run from each late checkpoint")
    ap.add_argument("--full", action="store_true", help="also the real 1000-day B3 episode of the current tree")
    ap.add_argument("--windows", default="", help="comma list of DATE:BW:UNCERTAINTY B3 windows (see above)")
    ap.add_argument("--window-days", type=int, default=7, help="days of each window")
    ap.add_argument("--gas", default="", help="comma list of DATE:BW:UNCERTAINTY B3 windows run with the gas "
                                              "layer off and on (the current tree)")
    ap.add_argument("--skip", default="", help="comma list of cases to leave out: episode,loop,breakdown,weather,single")
    a = ap.parse_args()
    skip = set(filter(None, a.skip.split(",")))
    base_rev = a.baseline_rev or git("merge-base", "HEAD", "main")
    print(f"baseline {git('rev-parse', '--short', base_rev)} vs current "
          f"{git('rev-parse', '--short', a.current_rev) if a.current_rev else 'working tree'} "
          f"(HEAD {git('rev-parse', '--short', 'HEAD')}); {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": revision_tree(base_rev, tmp, "baseline"),
                 "current": revision_tree(a.current_rev, tmp, "current") if a.current_rev else REPO}
        print("inputs:", _py(PREP.format(tree=str(REPO), tmp=tmp), REPO) or "ok")
        if "episode" not in skip:
            runs = _interleaved(trees, [None], a.repeats, lambda tree, _: _py(
                EPISODE.format(tree=str(tree), tmp=tmp, days=a.days, skip=a.skip_days), tree))
            res = {k: v for (k, _), v in runs.items()}
            print(f"\nB3 episode, {a.days} days x {a.repeats} interleaved runs (median; steps/s over days "
                  f"{a.skip_days + 1}..{a.days}, decide ms over all days, BW at day {a.skip_days}):")
            print(f"{'tree':10s} {'steps/s':>9s} {'wall s':>8s} {'1000 d s':>9s} {'decide ms':>10s} {'RSS MB':>7s} "
                  f"{'comfort %':>9s} {'BW kg':>6s}")
            for k, rs in res.items():
                errs = [r["error"] for r in rs if "error" in r]
                if errs:
                    print(f"{k:10s} ERROR {errs[0]}")
                    continue
                sps = _med(rs, "steps_per_s")
                print(f"{k:10s} {sps:9.0f} {_med(rs, 'wall_s'):8.1f} {288000 / sps:9.0f}"
                      f" {_med(rs, 'decide_s') * 1e3:10.3f} {_med(rs, 'peak_rss_mb'):7.0f}"
                      f" {_med(rs, 'comfort_pct'):9.2f} {_med(rs, 'bw_at_skip_kg'):6.1f}")
            if all("error" not in r for rs in res.values() for r in rs):
                print(f"speed-up (steps/s current / baseline): "
                      f"{_med(res['current'], 'steps_per_s') / _med(res['baseline'], 'steps_per_s'):.2f}x")
        if "loop" not in skip:
            lp = {k: [] for k in trees}
            for _ in range(a.repeats):
                for k, t in trees.items():
                    lp[k].append(_py(LOOP.format(tree=str(t), steps=a.loop_steps), t))
            print(f"\nclosed loop, default MPC, {a.loop_steps} real Qazvin steps per season, CPU time per step "
                  f"(process time: the least load-sensitive figure; median of {a.repeats}):")
            for season in ("summer", "winter"):
                row = {k: statistics.median(r[season]["cpu_ms"] for r in v) for k, v in lp.items()
                       if all("error" not in r for r in v)}
                dec = {k: statistics.median(r[season]["decide_ms"] for r in v) for k, v in lp.items()
                       if all("error" not in r for r in v)}
                if len(row) == 2:
                    print(f"  {season}: CPU ms/step baseline {row['baseline']:.3f}, current {row['current']:.3f} "
                          f"({row['baseline'] / row['current']:.2f}x); decide wall ms {dec['baseline']:.3f} -> "
                          f"{dec['current']:.3f}")
                else:
                    print(f"  {season}: ERROR {[r for v in lp.values() for r in v if 'error' in r][:1]}")
        if "breakdown" not in skip:
            b = {k: _py(BREAKDOWN.format(tree=str(t), tmp=tmp), t) for k, t in trees.items()}
            print("\nper step, one summer day under cProfile (ms; the profiler inflates Python calls):")
            rows = {k: _buckets(v) for k, v in b.items() if "error" not in v}
            for k, v in b.items():
                if "error" in v:
                    print(f"{k}: ERROR {v['error']}")
            if rows:
                names = list(next(iter(rows.values())))
                print(f"{'bucket':34s} " + " ".join(f"{k:>10s}" for k in rows))
                for n in names:
                    print(f"{n:34s} " + " ".join(f"{rows[k][n]:10.3f}" for k in rows))
        if "weather" not in skip:
            print("\nweather chain (read, clean, sync, 5-min, daily, CCLL):")
            for k, t in trees.items():
                print(f"  {k:10s} {_py(WEATHER.format(tree=str(t)), t)}")
        if "single" not in skip:
            print(f"\nbarntwin run --select '*single_episode' --days {a.single_days}:")
            for k, t in trees.items():
                print(f"  {k:10s} {_single(t, a.single_days, tmp)}")
        if a.late:
            _late(trees, tmp, sorted(int(v) for v in a.late.split(",")), a.late_window, a.repeats)
        if a.windows:
            _windows(trees, tmp, a.windows, a.window_days, a.repeats)
        if a.gas:
            _gas(tmp, a.gas, a.window_days, a.repeats)
        if a.full:
            r = _py(EPISODE.format(tree=str(REPO), tmp=tmp, days=1000, skip=a.skip_days), REPO)
            print(f"\nB3 1000-day episode, current tree: {r}")


if __name__ == "__main__":
    main()
