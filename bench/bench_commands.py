"""Benchmark: the speed targets' commands, timed as ratios to a fixed CPU workload measured in the
same run (the machine's speed varies by +-20 % from run to run and by 2x over an hour).

Commands, each with a fresh KStore (the evaluation reuses finished runs) after an untimed short
run that fills the tree's numba cache:
  single    `barntwin run --days D --select '*single_episode'` (one busy process): the workload
            (`s=0; for i in range(20_000_000): s+=i*i`) runs in a loop on the other core for the
            whole command, and its mean is the command's baseline
  evaluate  `barntwin evaluate --days D` on the ten scenarios of the speed targets (eu prices,
            seed 0, no grid events; both cores busy): the workload timed right before and after

With --baseline-rev the same commands run on that revision's files too (through this virtualenv),
alternating with the current tree.

    .venv/bin/python bench/bench_commands.py [--commands single,evaluate] [--single-days 1000]
        [--eval-days 100] [--rounds 1] [--baseline-rev REV]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from _revs import revision_tree

REPO = Path(__file__).resolve().parents[1]
BARNTWIN = str(Path(sys.executable).with_name("barntwin"))
SCENARIOS = "B0,B1,B2,B3,B3-no_ccll,B3-no_sarg,B3-no_rl,B3-no_tuner,B3-no_switching_penalty,B3-qlpv_predictor"
WORKLOAD = ("import time\nt = time.process_time()\ns = 0\nfor i in range(20_000_000):\n    s += i * i\n"
            "print(time.process_time() - t)")


def workload_s() -> float:
    """CPU s of the fixed workload, in a process of its own."""
    out = subprocess.run([sys.executable, "-c", WORKLOAD], capture_output=True, text=True, check=True)
    return float(out.stdout)


def _args(cmd: str, days: int, kstore: str) -> list[str]:
    if cmd == "single":
        return ["run", "--days", str(days), "--select", "*single_episode", "--kstore", kstore]
    return ["evaluate", "--days", str(days), "--scenarios", SCENARIOS, "--prices", "eu", "--seeds", "0",
            "--grid", "none", "--kstore", kstore]


def timed(tree: Path, args: list[str], tmp: str) -> tuple[float, float, int]:
    """(wall s, peak RSS MB of the largest process, exit code) of barntwin ``args`` in ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.pop("NUMBA_CACHE_DIR", None)   # each tree its own cache (models/__init__.py)
    rss = Path(tmp, "rss.txt")
    t = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-o", str(rss), "-f", "%M", BARNTWIN, *args], cwd=tree, env=env,
                       capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        print(f"  {' '.join(args[:3])} in {tree}: exit {p.returncode}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return wall, int(rss.read_text().split()[-1]) / 1024, p.returncode


def sampled(tree: Path, args: list[str], tmp: str) -> tuple[float, float, int, list[float]]:
    """timed() with the workload looping on the other core meanwhile; its CPU s per run."""
    done, samples = threading.Event(), []

    def loop() -> None:
        while not done.is_set():
            samples.append(workload_s())

    th = threading.Thread(target=loop)
    th.start()
    try:
        wall, rss, rc = timed(tree, args, tmp)
    finally:
        done.set()
        th.join()
    return wall, rss, rc, samples


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--commands", default="single,evaluate")
    ap.add_argument("--single-days", type=int, default=1000)
    ap.add_argument("--eval-days", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--baseline-rev", default=None)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"current": REPO}
        if a.baseline_rev:
            trees["baseline"] = revision_tree(a.baseline_rev, tmp, "baseline")
        cmds = [c for c in a.commands.split(",") if c]
        for name, tree in trees.items():   # untimed: numba's cache of each tree
            for c in cmds:
                timed(tree, _args(c, 3, str(Path(tmp, f"warm-{name}-{c}.duckdb"))), tmp)
        print(f"{'round':>5s} {'tree':>8s} {'command':>8s} {'wall s':>8s} {'peak MB':>8s} {'workload s':>16s} "
              f"{'ratio':>7s} {'exit':>4s}")
        for r in range(a.rounds):
            for c in cmds:
                for name, tree in trees.items():
                    ks = str(Path(tmp, f"{name}-{c}-{r}.duckdb"))
                    days = a.single_days if c == "single" else a.eval_days
                    if c == "single":
                        wall, rss, rc, s = sampled(tree, _args(c, days, ks), tmp)
                        ref, how = statistics.mean(s), f"{statistics.mean(s):.2f} (n={len(s)})"
                    else:
                        w0 = workload_s()
                        wall, rss, rc = timed(tree, _args(c, days, ks), tmp)
                        w1 = workload_s()
                        ref, how = 0.5 * (w0 + w1), f"{w0:.2f} / {w1:.2f}"
                    print(f"{r + 1:5d} {name:>8s} {c:>8s} {wall:8.1f} {rss:8.0f} {how:>16s} {wall / ref:6.0f}x "
                          f"{rc:4d}", flush=True)
        print("targets: single <= 41x (1000 days), evaluate <= 18x (100 days)")


if __name__ == "__main__":
    main()
