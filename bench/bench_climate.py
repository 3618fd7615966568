"""Climate model timings: one 5-min step for one state, and a 64 x 12 batched rollout,
mechanistic vs QLPV surrogate; microseconds per state-step and ratios.

Run: .venv/bin/python bench/bench_climate.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from models.climate import qlpv
from models.climate.simulator import HerdLoad, initial_state, rollout, step
from models.climate.spec import default_barn


def best_of(fn, repeats: int = 7, number: int = 20) -> float:
    """Best mean CPU time (s, process_time: robust to other jobs on the machine) over `repeats` runs."""
    fn()
    best = np.inf
    for _ in range(repeats):
        t = time.process_time()
        for _ in range(number):
            fn()
        best = min(best, (time.process_time() - t) / number)
    return best


def main() -> None:
    spec = default_barn()
    load = HerdLoad(120, 450.0, 1.3)
    rng = np.random.default_rng(0)
    w = np.array([33.0, 22.0, 2.0, 700.0, 866.0])
    u = np.array([0.8, 0.0, 1.0, 0.9, 1.0])
    x = initial_state(w, spec, load, u)
    n, h = 64, 12
    U = rng.random((n, h, 5))
    W = np.tile(w, (h, 1)) + np.linspace(0, 1, h)[:, None] * np.array([1.0, -1.0, 0, 20, 0])
    X0 = np.tile(x, (n, 1))
    model = qlpv.default_model()

    t_step = best_of(lambda: step(x, u, w, load, spec), number=200)
    t_step_nocool = best_of(lambda: step(x, np.array([0.8, 0, 0, 0.9, 1.0]), w, load, spec), number=200)
    t_mech = best_of(lambda: rollout(X0, U, W, load, spec))
    t_qlpv = best_of(lambda: model.rollout(X0, U, W, load, spec))
    t_q1 = best_of(lambda: model.rollout(x, U[:1, :1], W[:1], load, spec), number=200)
    ss = n * h
    a = rng.random(64)
    t_op = best_of(lambda: np.exp(a), number=2000)
    print(f"climate bench (numpy {np.__version__}; CPU time, best of 7); one numpy op on 64 floats: {t_op * 1e6:.2f} us")
    print(f"  mechanistic step, 1 state (pad on)      : {t_step * 1e6:9.1f} us")
    print(f"  mechanistic step, 1 state (pad off)     : {t_step_nocool * 1e6:9.1f} us")
    print(f"  QLPV step, 1 state                      : {t_q1 * 1e6:9.1f} us")
    print(f"  mechanistic rollout {n} x {h}             : {t_mech * 1e6:9.1f} us  = {t_mech * 1e6 / ss:6.3f} us/state-step")
    print(f"  QLPV rollout {n} x {h}                    : {t_qlpv * 1e6:9.1f} us  = {t_qlpv * 1e6 / ss:6.3f} us/state-step")
    print(f"  ratio mechanistic / QLPV (batched)      : {t_mech / t_qlpv:9.2f}")
    print(f"  batching gain, mechanistic (1-state step x {ss} / rollout): {t_step * ss / t_mech:6.1f}")
    for n2 in (256, 1024):
        U2 = rng.random((n2, h, 5))
        X2 = np.tile(x, (n2, 1))
        tm = best_of(lambda X2=X2, U2=U2: rollout(X2, U2, W, load, spec), repeats=3, number=5)
        tq = best_of(lambda X2=X2, U2=U2: model.rollout(X2, U2, W, load, spec), repeats=3, number=5)
        print(f"  {n2:4d} x {h}: mechanistic {tm * 1e6 / (n2 * h):6.3f}, QLPV {tq * 1e6 / (n2 * h):6.3f} us/state-step")
    print("  target: < 1 us per state-step batched")


if __name__ == "__main__":
    main()
