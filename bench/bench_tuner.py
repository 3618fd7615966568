"""Benchmark: one proposal of the Bayesian weight tuner (models/control/tuner.py) against the number
of observations it holds, the current tree beside a baseline revision in the same run.

A B3 episode's tuner proposes once per tuner period (7 days): 143 proposals in 1000 days, the
last one fitting its Gaussian process to 142 observations. Each fit's L-BFGS runs ~40-60
marginal-likelihood evaluations on n x n matrices, so a proposal's cost grows with n and the
tuner's share of a day grows over the episode. The histories here are seeded and synthetic
(uniform points of the box, a smooth reward plus noise, on the scale of the daily rewards): the
fit's cost depends on n, not on the values. Both trees get the same histories; the proposals
must be equal (the script says so), and CPU (process) time is the figure to read on a shared
machine (it counts the BLAS threads' time too).

    .venv/bin/python bench/bench_tuner.py [--baseline-rev main] [--n 10,40,70,100,140] [--repeats 2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_speed import REPO, _git, _tree

CASE = r"""
import json, sys, time
sys.path.insert(0, {tree!r})
import numpy as np
from models.control.tuner import BayesTuner
warm = BayesTuner(seed=0)   # imports and first calls, untimed
warm.X, warm.y = [[0.1 * i] * warm.dim for i in range(5)], [-40.0 - i for i in range(5)]
warm.propose()
out = {{}}
for n in {ns!r}:
    t = BayesTuner(seed=0)
    r = np.random.default_rng([n, 11])
    z = r.uniform(-t.bound, t.bound, (n, t.dim))
    t.X = z.tolist()
    t.y = (-40.0 - 3.0 * (z ** 2).sum(axis=1) + 0.5 * z[:, 0] + r.standard_normal(n)).tolist()
    w, c = time.perf_counter(), time.process_time()
    p = t.propose()
    out[n] = {{"wall_s": time.perf_counter() - w, "cpu_s": time.process_time() - c, "proposal": p}}
print(json.dumps(out))
"""


def _run(tree: Path, ns: list[int]) -> dict:
    p = subprocess.run([sys.executable, "-c", CASE.format(tree=str(tree), ns=ns)], capture_output=True, text=True,
                       cwd=tree, check=False, env={**os.environ, "PYTHONPATH": str(tree)})
    if p.returncode != 0:
        raise SystemExit(f"{tree}: {(p.stderr.strip().splitlines() or ['?'])[-1]}")
    return {int(k): v for k, v in json.loads(p.stdout.strip().splitlines()[-1]).items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--baseline-rev", default=None, help="default: where this branch left main (git merge-base)")
    ap.add_argument("--n", default="10,40,70,100,140", help="observations in the tuner's history")
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args()
    ns = [int(v) for v in a.n.split(",")]
    base_rev = a.baseline_rev or _git("merge-base", "HEAD", "main")
    print(f"baseline {_git('rev-parse', '--short', base_rev)} vs current working tree; "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": _tree(base_rev, tmp, "baseline"), "current": REPO}
        res: dict = {k: [] for k in trees}
        for _ in range(a.repeats):
            for k, tree in trees.items():
                res[k].append(_run(tree, ns))
    print(f"\none tuner proposal (median of {a.repeats} interleaved runs): CPU s (wall s)")
    print(f"{'n obs':>6s} {'baseline':>17s} {'current':>17s} {'CPU ratio':>9s}  proposals equal")
    for n in ns:
        cell = {k: (statistics.median(r[n]["cpu_s"] for r in rs), statistics.median(r[n]["wall_s"] for r in rs))
                for k, rs in res.items()}
        same = all(r[n]["proposal"] == res["baseline"][0][n]["proposal"] for rs in res.values() for r in rs)
        print(f"{n:6d} {cell['baseline'][0]:8.3f} ({cell['baseline'][1]:6.3f}) {cell['current'][0]:8.3f} "
              f"({cell['current'][1]:6.3f}) {cell['baseline'][0] / cell['current'][0]:8.2f}x  {same}")


if __name__ == "__main__":
    main()
