"""Bayesian tuner of the MPC weight multipliers: Gaussian process + expected improvement.

The search space is log2 of a few weight multipliers (default a_c, a_e, a_sw, b_bio), each in
[-bound, +bound] (so multipliers in [2^-bound, 2^bound]). After n_init seeded random proposals,
each proposal maximises expected improvement of a scikit-learn GaussianProcessRegressor
(Matern 5/2 + white noise, normalised targets) over a seeded random sample of the box.
The source paper's Gaussian/Bayesian tuner (Amiri (2026), "A Trans-Domain Digital Twin for
Bio-Aware Control of Climate and Energy in Cattle Fattening Barns Using Single-Episode Optimizer
Learning", arXiv preprint, code archive doi:10.5281/zenodo.21877123), after Bayesian optimisation
for building control (Fiducioso, Curi, Schumacher, Gwerder & Krause 2019, "Safe contextual Bayesian
optimization for sustainable room temperature PID control tuning", arXiv:1906.12086). State is
plain data (to_dict/from_dict): the observations and the config; the GP is refit from them, so
nothing is pickled. The GP's linear algebra runs on one BLAS thread: the matrices are at most a
few hundred rows (one per tuner period), where OpenBLAS's threads only wait for each other
(2-4x slower on 2 cores beside other work, bench/bench_tuner.py), and one thread makes the
proposals independent of the machine's core count.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.stats import norm
from threadpoolctl import threadpool_limits


class BayesTuner:
    """propose() -> {name: multiplier}; update(reward) records the reward of the last proposal
    (higher is better). enabled=False always proposes 1.0 multipliers (ablation)."""

    def __init__(self, names: tuple[str, ...] = ("a_c", "a_e", "a_sw", "b_bio"),
                 bound: float = 1.0, n_init: int = 4, n_samples: int = 512,
                 xi: float = 0.01, seed: int = 0, enabled: bool = True) -> None:
        if bound <= 0 or n_init < 1:
            raise ValueError("BayesTuner: need bound > 0 and n_init >= 1")
        self.names = tuple(names)
        self.bound, self.n_init, self.n_samples, self.xi = float(bound), int(n_init), int(n_samples), float(xi)
        self.seed, self.enabled = int(seed), bool(enabled)
        self.X: list[list[float]] = []
        self.y: list[float] = []
        self._pending: list[float] | None = None

    @property
    def dim(self) -> int:
        return len(self.names)

    def _rng(self) -> np.random.Generator:
        return np.random.default_rng([self.seed, len(self.y), 7])

    def _to_mult(self, z) -> dict[str, float]:
        return {n: float(2.0 ** z[i]) for i, n in enumerate(self.names)}

    def _fit(self):
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        kern = ConstantKernel(1.0, (1e-2, 1e2)) * Matern(
            length_scale=np.full(self.dim, 0.5 * self.bound), length_scale_bounds=(1e-2, 1e2), nu=2.5
        ) + WhiteKernel(1e-2, (1e-6, 1.0))
        gp = GaussianProcessRegressor(kernel=kern, normalize_y=True, random_state=self.seed,
                                      n_restarts_optimizer=0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(np.array(self.X), np.array(self.y))
        return gp

    def propose(self) -> dict[str, float]:
        if not self.enabled:
            self._pending = None
            return {n: 1.0 for n in self.names}
        rng = self._rng()
        if len(self.y) < self.n_init:
            z = [0.0] * self.dim if len(self.y) == 0 else rng.uniform(-self.bound, self.bound, self.dim).tolist()
        else:
            with threadpool_limits(limits=1, user_api="blas"):
                z = self._maximise_ei(rng)
        self._pending = [float(v) for v in z]
        return self._to_mult(self._pending)

    def _maximise_ei(self, rng: np.random.Generator) -> list[float]:
        """The sampled point of largest expected improvement under the GP of the observations."""
        gp = self._fit()
        cand = rng.uniform(-self.bound, self.bound, (self.n_samples, self.dim))
        best_i = int(np.argmax(self.y))
        local = np.clip(np.array(self.X[best_i]) + 0.1 * self.bound * rng.standard_normal((64, self.dim)),
                        -self.bound, self.bound)
        cand = np.vstack([cand, local])
        mu, sd = gp.predict(cand, return_std=True)
        best = max(self.y)
        imp = mu - best - self.xi * (abs(best) + 1e-9)
        with np.errstate(divide="ignore", invalid="ignore"):
            zz = np.where(sd > 0, imp / sd, 0.0)
        ei = np.where(sd > 0, imp * norm.cdf(zz) + sd * norm.pdf(zz), 0.0)
        return cand[int(np.argmax(ei))].tolist()

    def update(self, reward: float) -> None:
        if self._pending is None:
            return
        if not math.isfinite(reward):
            raise ValueError(f"BayesTuner.update: reward must be finite, got {reward}")
        self.X.append(self._pending)
        self.y.append(float(reward))
        self._pending = None

    def best(self) -> dict[str, float]:
        """The multipliers of the best reward seen (1.0 each before any)."""
        if not self.y:
            return {n: 1.0 for n in self.names}
        return self._to_mult(self.X[int(np.argmax(self.y))])

    def to_dict(self) -> dict:
        return {"kind": "tuner.gp_ei", "version": 1, "names": list(self.names), "bound": self.bound,
                "n_init": self.n_init, "n_samples": self.n_samples, "xi": self.xi,
                "seed": self.seed, "enabled": self.enabled, "X": [list(x) for x in self.X],
                "y": list(self.y), "pending": self._pending}

    @classmethod
    def from_dict(cls, d: dict) -> BayesTuner:
        if d.get("kind") != "tuner.gp_ei":
            raise ValueError(f"BayesTuner.from_dict: unknown kind {d.get('kind')!r}")
        t = cls(names=tuple(d["names"]), bound=d["bound"], n_init=d["n_init"],
                n_samples=d["n_samples"], xi=d["xi"], seed=d["seed"], enabled=d["enabled"])
        t.X = [[float(v) for v in x] for x in d["X"]]
        t.y = [float(v) for v in d["y"]]
        t._pending = None if d.get("pending") is None else [float(v) for v in d["pending"]]
        return t
