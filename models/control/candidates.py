"""Limited candidate set U_t around the previous command and the context prior.

Source: the inner loop's candidate set "U_t = {u_t^(1) ... u_t^(m)}" of the source paper
(Amiri (2026), "A Trans-Domain Digital Twin for Bio-Aware Control of Climate and Energy in
Cattle Fattening Barns Using Single-Episode Optimizer Learning", arXiv preprint, code archive
doi:10.5281/zenodo.21877123).
The smoothness fix the paper asks for (ramp-rate limits, minimum dwell) is built into the set
itself, so no candidate can break them. Each candidate is one command held over the horizon (a
"move-blocked" MPC with one block), batched along axis 0.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from models.control.command import I_COOL, I_DAMPER, I_HEAT, I_LIGHT, I_VENT, N_U
from models.control.npy_scalar import clip as _clip
from models.control.npy_scalar import maximum as _max
from models.control.npy_scalar import minimum as _min

#: |du| above this counts as a change, fraction of range (docs/metrics.md #6: eps = 0.01)
CHANGE_EPS = 0.01


@dataclass(frozen=True)
class CandidateConfig:
    """Lattice offsets per searched actuator, ramp limits and minimum dwell.

    deltas_*: offsets (fraction of range) added to the lattice centre; the product of the
    three tuples is the candidate count (+1 for the explicit 'hold' row).
    ramp_up / ramp_down: largest rise / fall per 5-min step, per actuator (ACTUATORS order).
    min_dwell_steps: after an actuator changes it holds for this many steps.
    damper_min: the damper follows ventilation, u_damper = damper_min + (1 - damper_min) u_vent.
    """

    deltas_vent: tuple[float, ...] = (-0.2, -0.05, 0.0, 0.05, 0.2)
    deltas_heat: tuple[float, ...] = (-0.25, 0.0, 0.25)
    deltas_cool: tuple[float, ...] = (-0.25, 0.0, 0.25)
    ramp_up: tuple[float, ...] = (0.2, 0.25, 0.25, 0.2, 1.0)
    ramp_down: tuple[float, ...] = (0.2, 0.5, 0.5, 0.2, 1.0)
    min_dwell_steps: tuple[int, ...] = (2, 3, 3, 0, 0)
    damper_min: float = 0.1
    quantum: float = 0.01
    lattice: np.ndarray = field(init=False, repr=False, compare=False)
    ramp_up_a: np.ndarray = field(init=False, repr=False, compare=False)
    ramp_down_a: np.ndarray = field(init=False, repr=False, compare=False)
    dwell: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("ramp_up", "ramp_down", "min_dwell_steps"):
            if len(getattr(self, name)) != N_U:
                raise ValueError(f"CandidateConfig.{name} needs {N_U} entries")
        if any(r < 0 or r > 1 for r in self.ramp_up + self.ramp_down):
            raise ValueError("CandidateConfig: ramp limits must be within 0..1")
        if any(d < 0 for d in self.min_dwell_steps):
            raise ValueError("CandidateConfig: min_dwell_steps must be >= 0")
        for name in ("deltas_vent", "deltas_heat", "deltas_cool"):
            if len(getattr(self, name)) == 0:
                raise ValueError(f"CandidateConfig.{name} must not be empty")
        lat = np.array(
            list(itertools.product(self.deltas_vent, self.deltas_heat, self.deltas_cool)), float
        )
        object.__setattr__(self, "lattice", lat)
        object.__setattr__(self, "ramp_up_a", np.asarray(self.ramp_up, float))
        object.__setattr__(self, "ramp_down_a", np.asarray(self.ramp_down, float))
        object.__setattr__(self, "dwell", np.asarray(self.min_dwell_steps))

    @property
    def n_candidates(self) -> int:
        return self.lattice.shape[0] + 1

    @classmethod
    def with_levels(cls, n_vent: int, n_heat: int, n_cool: int, **kw) -> CandidateConfig:
        """A lattice with n levels per actuator spread symmetrically over +-ramp (for benches)."""
        ru = kw.get("ramp_up", cls.ramp_up)

        def lv(n: int, r: float) -> tuple[float, ...]:
            return (0.0,) if n == 1 else tuple(float(v) for v in np.linspace(-r, r, n))

        return cls(
            deltas_vent=lv(n_vent, ru[I_VENT]), deltas_heat=lv(n_heat, ru[I_HEAT]),
            deltas_cool=lv(n_cool, ru[I_COOL]), **kw,
        )


class ActuatorMemory:
    """Steps since each actuator last changed and the sign of its last change (for reversals)."""

    def __init__(self) -> None:
        self.steps_since_change = np.full(N_U, 10**6, dtype=np.int64)
        self.last_dir = np.zeros(N_U)

    def reset(self) -> None:
        self.__init__()

    def update(self, u_old: np.ndarray, u_new: np.ndarray, eps: float = CHANGE_EPS) -> None:
        """Record that u_new replaced u_old (call once per applied step)."""
        u_new, u_old = np.asarray(u_new, float), np.asarray(u_old, float)
        ssc, last = np.asarray(self.steps_since_change), np.asarray(self.last_dir, float)
        if u_new.shape == u_old.shape == ssc.shape == last.shape == (N_U,) and ssc.dtype == np.int64:
            self.steps_since_change, self.last_dir = _memory_update(u_old, u_new, ssc, last, float(eps))
            return
        du = u_new - u_old
        moved = np.abs(du) > eps
        self.steps_since_change = np.where(moved, 0, self.steps_since_change + 1)
        self.last_dir = np.where(moved, np.sign(du), self.last_dir)

    def to_dict(self) -> dict:
        return {"steps_since_change": self.steps_since_change.tolist(),
                "last_dir": self.last_dir.tolist()}


def build_candidates(
    u_prev: np.ndarray,
    cfg: CandidateConfig,
    steps_since_change: np.ndarray | None = None,
    prior_shift: np.ndarray | None = None,
    light: float | None = None,
) -> np.ndarray:
    """Candidate commands (M, 5): row 0 holds u_prev, the rest is the lattice around
    u_prev + prior_shift, clipped to the ramp window [u_prev - ramp_down, u_prev + ramp_up] and
    to 0..1, with actuators still inside their minimum dwell frozen at u_prev.

    The light level is a schedule, not a searched actuator: every row (hold included) gets
    ``light`` when given.
    u_prev: previous command (5,); prior_shift: context prior (5,) (fraction of range; only vent,
    heat and cool are used); light: the scheduled light level (else u_prev's).
    Compiled (_lattice): the arithmetic of :func:`build_candidates_array`, element by element.
    """
    u = np.asarray(u_prev, float)
    shift = np.zeros(N_U) if prior_shift is None else np.asarray(prior_shift, float)
    if u.shape != (N_U,) or shift.shape != (N_U,):
        return build_candidates_array(u_prev, cfg, steps_since_change, prior_shift, light)
    frozen = (np.zeros(N_U, np.bool_) if steps_since_change is None
              else np.asarray(np.asarray(steps_since_change) < cfg.dwell, np.bool_))
    return _lattice(u, cfg.ramp_down_a, cfg.ramp_up_a, shift, frozen, cfg.lattice, float(cfg.quantum),
                    float(cfg.damper_min), light is not None, 0.0 if light is None else float(light))


@njit(cache=True)
def _lattice(u_raw, ramp_down, ramp_up, shift, frozen, lattice, quantum, damper_min, has_light, light):
    """build_candidates_array's lattice, element by element in the same operations and order."""
    u = np.empty(N_U)
    lo, hi = np.empty(N_U), np.empty(N_U)
    for a in range(N_U):
        v = u_raw[a]
        if math.isnan(v):   # np.nan_to_num, then the clip to 0..1
            v = 0.0
        elif math.isinf(v):
            v = 1.7976931348623157e308 if v > 0 else -1.7976931348623157e308
        u[a] = _clip(v, 0.0, 1.0)
        lo[a] = _max(0.0, u[a] - ramp_down[a])
        hi[a] = _min(1.0, u[a] + ramp_up[a])
    n = lattice.shape[0]
    U = np.empty((n + 1, N_U))
    U[0] = u
    acts = (I_VENT, I_HEAT, I_COOL)
    for j in range(3):
        a = acts[j]
        base = u[a] + shift[a]
        for r in range(n):
            if frozen[a]:
                U[r + 1, a] = u[a]
                continue
            v = _clip(base + lattice[r, j], lo[a], hi[a])
            if quantum > 0:
                v = _clip(np.rint(v / quantum) * quantum, lo[a], hi[a])
            U[r + 1, a] = v
    g = 1.0 - damper_min
    for r in range(n):
        d = u[I_DAMPER] if frozen[I_DAMPER] else damper_min + g * U[r + 1, I_VENT]
        U[r + 1, I_DAMPER] = _clip(d, lo[I_DAMPER], hi[I_DAMPER])
    for r in range(n + 1):
        U[r, I_LIGHT] = light if has_light else u[I_LIGHT]
    return U


@njit(cache=True)
def _memory_update(u_old, u_new, ssc, last_dir, eps):
    """ActuatorMemory.update on (5,) arrays: (steps since change, last direction), new arrays."""
    s, d = np.empty_like(ssc), np.empty_like(last_dir)
    for a in range(u_old.shape[0]):
        du = u_new[a] - u_old[a]
        if abs(du) > eps:
            s[a], d[a] = 0, (1.0 if du > 0 else -1.0 if du < 0 else 0.0)   # np.sign
        else:
            s[a], d[a] = ssc[a] + 1, last_dir[a]
    return s, d


def build_candidates_array(
    u_prev: np.ndarray,
    cfg: CandidateConfig,
    steps_since_change: np.ndarray | None = None,
    prior_shift: np.ndarray | None = None,
    light: float | None = None,
) -> np.ndarray:
    """build_candidates in numpy, the reference of the compiled lattice: the same arguments and
    the same (M, 5) rows."""
    u_prev = np.clip(np.nan_to_num(np.asarray(u_prev, float), nan=0.0), 0.0, 1.0)
    lo = np.maximum(0.0, u_prev - np.asarray(cfg.ramp_down))
    hi = np.minimum(1.0, u_prev + np.asarray(cfg.ramp_up))
    shift = np.zeros(N_U) if prior_shift is None else np.asarray(prior_shift, float)
    frozen = (
        np.zeros(N_U, bool)
        if steps_since_change is None
        else np.asarray(steps_since_change) < np.asarray(cfg.min_dwell_steps)
    )
    idx = (I_VENT, I_HEAT, I_COOL)
    vals = np.empty((cfg.lattice.shape[0], 3))
    for j, a in enumerate(idx):
        v = u_prev[a] + shift[a] + cfg.lattice[:, j]
        v = np.clip(v, lo[a], hi[a])
        if cfg.quantum > 0:
            v = np.clip(np.round(v / cfg.quantum) * cfg.quantum, lo[a], hi[a])
        vals[:, j] = u_prev[a] if frozen[a] else v
    M = vals.shape[0] + 1
    U = np.empty((M, N_U))
    U[0] = u_prev
    U[1:, I_VENT] = vals[:, 0]
    U[1:, I_HEAT] = vals[:, 1]
    U[1:, I_COOL] = vals[:, 2]
    # damper follows ventilation, inside its own ramp window and dwell
    damper = cfg.damper_min + (1.0 - cfg.damper_min) * U[1:, I_VENT]
    if frozen[I_DAMPER]:
        damper = np.full_like(damper, u_prev[I_DAMPER])
    U[1:, I_DAMPER] = np.clip(damper, lo[I_DAMPER], hi[I_DAMPER])
    U[:, I_LIGHT] = u_prev[I_LIGHT] if light is None else float(light)
    return U
