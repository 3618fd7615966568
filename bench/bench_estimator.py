"""Benchmark: the barn estimator's cost per step, compiled against filterpy's UKF on the same
model and sigma points (the reference the compiled filter is pinned to), and against the MPC
decision it serves; measured here, in the same run, as ratios.

    .venv/bin/python bench/bench_estimator.py [--steps 2000]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from models.climate import factors as fac
from models.climate import kernel as kn
from models.climate.herd_load import HerdLoad, herd_prefactor_w
from models.climate.spec import default_barn
from models.control.command import Command, Guidance
from models.control.factory import make_controller
from models.engine.observe import observe
from models.estimation import ukf
from models.estimation.estimator import BarnEstimator, _initial_z, _noise, estimator_params
from models.estimation.faults import FaultParams


def _per_step_us(fn, n: int, warm: int = 20) -> float:
    for _ in range(warm):
        fn()
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    n = ap.parse_args().steps
    spec = default_barn()
    load = HerdLoad(120, 450.0, 1.2)
    w = np.array([31.0, 25.0, 2.0, 650.0, 880.0])
    u = np.array([0.7, 0.0, 0.5, 0.8, 0.0])
    obs = observe(0.0, np.array([28.0, 28.0, 0.009, 1500.0]), w, np.repeat(w[None], 12, 0), Command.from_array(u),
                  load, 14.0)
    est = BarnEstimator(spec, 300.0, estimator_params())

    def compiled():
        est.correct(obs)
        est.predict(u, w, load)

    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

    k0, aux, pref = kn.spec_constants(spec), fac.nominal_aux(spec), float(herd_prefactor_w(load))
    bufs = (np.empty(kn.N_K), np.empty(5), np.empty(4), np.empty(4), np.empty(kn.N_FLOWS))

    def fx(z, dt):
        out = np.empty(ukf.N_Z)
        ukf._propagate(np.asarray(z, float), u, w, k0, aux, pref, False, dt, *fac.FACTOR_RANGE, *bufs, out)
        return out

    Q, _, P0 = _noise(estimator_params(), 300.0)
    ref = UnscentedKalmanFilter(ukf.N_Z, 3, 300.0, lambda z: ukf.measure(np.asarray(z, float), 88000.0), fx,
                                MerweScaledSigmaPoints(ukf.N_Z, 1.0, 2.0, 0.0))
    ref.x, ref.P, ref.Q, ref.R = _initial_z(np.array([28.0, 45.0, 1500.0]), 88000.0), P0, Q, np.diag([0.09, 4, 2500])
    y = np.array([28.0, 45.0, 1500.0])

    def filterpy_step():
        ref.predict()
        ref.update(y)

    mpc = make_controller("mpc", spec)
    g = Guidance()
    t_c = _per_step_us(compiled, n, FaultParams().warmup_steps + 20)   # past the CUSUM's warm-up
    t_f = _per_step_us(filterpy_step, max(200, n // 10))
    t_m = _per_step_us(lambda: mpc.decide(obs, g), max(200, n // 10))
    print(f"barn estimator (compiled UKF, fault CUSUM included): {t_c:8.1f} us/step")
    print(f"filterpy UKF, same model and sigma points:           {t_f:8.1f} us/step  ({t_f / t_c:.1f}x the compiled)")
    print(f"B3 MPC decision it serves:                            {t_m:8.1f} us/step  (estimator = {t_c / t_m:.2f}x)")


if __name__ == "__main__":
    main()
