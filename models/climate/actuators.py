"""Actuator models of the barn: what each of the five actuators can follow in one step.

Each actuator (ventilation fans, heater, evaporative pad, inlet damper, lights; the command
axis of models/climate/axes.py) has a kind and limits from the barn file's ``actuators``
section (:class:`ActuatorModel`): ramp rates, a deadband, a minimum dwell after each move, a
modulation range, minimum on and off times, weather lockouts, and a cycle life with the price
of the part that wears. :class:`ActuatorBank` holds the run state (position and timers) and
projects a command onto what the actuators follow; the plant follows every command through it,
and every controller projects its candidates through its own copy, so that a planned command is
followed as planned. A safety break (``override``) lets a command past the dwell, the ramp and
the minimum on/off times, never past a lockout or the 0..1 range.

Values: docs/actuators.md.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import BaseModel, ConfigDict, Field, model_validator

from models.climate.axes import N_U, U_NAMES
from models.climate.kernel import humidity_ratio as humidity_ratio_one
from models.climate.kernel import wet_bulb_fast as wet_bulb_fast_one

KINDS = ("vfd_fans", "staged_fans", "damper", "modulating_burner", "pad_pump", "lights")
#: a step counter's value for "long ago"
LONG_AGO = 10**6


class ActuatorModel(BaseModel):
    """Kind and limits of one actuator (fractions of its range, seconds, EUR).

    ramp_up_per_min / ramp_down_per_min: largest rise / fall of the command per minute;
    deadband: a commanded move of at most this is not made; dwell_s: after a move the actuator
    holds at least this long; min_level: the smallest running level (a burner's modulation
    range: below it, off); min_on_s / min_off_s: once started it runs, once stopped it stays off,
    at least this long (the pad's minimum run and drying time); lockout_t_out_c /
    lockout_depression_k: off while the outdoor air is colder, or its wet-bulb depression
    smaller, than these (a pad wets the air for nothing or freezes); cycle_life: cycles the
    wearing part lasts (starts of an on/off actuator, full up-and-down strokes of a modulating
    one); part_eur: the price of that part fitted, EUR. None (the default of a ramp, a lockout
    temperature and a cycle life): no such limit (every number of a barn file stays finite, as a
    package's JSON needs).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: Literal["vfd_fans", "staged_fans", "damper", "modulating_burner", "pad_pump", "lights"]
    ramp_up_per_min: float | None = Field(None, gt=0)
    ramp_down_per_min: float | None = Field(None, gt=0)
    deadband: float = Field(0.0, ge=0, lt=0.5)
    dwell_s: float = Field(0.0, ge=0)
    min_level: float = Field(0.0, ge=0, le=1)
    min_on_s: float = Field(0.0, ge=0)
    min_off_s: float = Field(0.0, ge=0)
    lockout_t_out_c: float | None = None
    lockout_depression_k: float = Field(0.0, ge=0)
    cycle_life: float | None = Field(None, gt=0)
    part_eur: float = Field(0.0, ge=0)

    @property
    def eur_per_cycle(self) -> float:
        """Wear of one cycle, EUR: the part's price over its cycle life (0 without one)."""
        return 0.0 if self.cycle_life is None else self.part_eur / self.cycle_life

    @property
    def on_off(self) -> bool:
        """True for actuators that start and stop (their cycles are starts)."""
        return self.kind in ("staged_fans", "modulating_burner", "pad_pump")


class Actuators(BaseModel):
    """The barn's five actuators in command-axis order (vent, heat, cool, damper, light)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    vent: ActuatorModel = ActuatorModel(kind="vfd_fans")
    heat: ActuatorModel = ActuatorModel(kind="modulating_burner")
    cool: ActuatorModel = ActuatorModel(kind="pad_pump")
    damper: ActuatorModel = ActuatorModel(kind="damper")
    light: ActuatorModel = ActuatorModel(kind="lights")

    @model_validator(mode="after")
    def _kinds(self):
        allowed = {"vent": ("vfd_fans", "staged_fans"), "heat": ("modulating_burner",), "cool": ("pad_pump",),
                   "damper": ("damper",), "light": ("lights",)}
        for name, kinds in allowed.items():
            if getattr(self, name).kind not in kinds:
                raise ValueError(f"actuators.{name}.kind must be one of {kinds}")
        return self

    def models(self) -> tuple[ActuatorModel, ...]:
        """The five models in command-axis order."""
        return (self.vent, self.heat, self.cool, self.damper, self.light)

    def eur_per_cycle(self) -> np.ndarray:
        """(5,) wear per cycle of each actuator, EUR."""
        return np.array([m.eur_per_cycle for m in self.models()], float)

    def dwell_steps(self, dt_s: float) -> np.ndarray:
        """(5,) the minimum dwell in whole steps of dt_s."""
        return np.array([_steps(m.dwell_s, dt_s) for m in self.models()], np.int64)


def _or(v: float | None, none: float) -> float:
    """v, or ``none`` (an infinite limit) when it is not set."""
    return none if v is None else float(v)


def _steps(seconds: float, dt_s: float) -> int:
    """Whole steps of dt_s that cover ``seconds`` (a limit of 10 min at 5-min steps: 2)."""
    return math.ceil(seconds / dt_s - 1e-9)


class ActuatorBank:
    """Run state of the five actuators and the projection of a command onto what they follow.

    Parameters
    ----------
    actuators : Actuators
        The barn file's actuator models.
    dt_s : float
        Step length, s.

    Run state (``get_state``/``set_state``): ``pos_`` the position each actuator follows (the
    last command it followed), ``on_steps_`` steps since it started (0 while off),
    ``off_steps_`` steps since it stopped (0 while on), ``since_move_`` steps it has held its
    position (1 after the step of a move: a dwell of n steps holds a new position n steps), ``breaks_`` safety breaks so far (steps on which an override let a command past a
    limit).
    """

    def __init__(self, actuators: Actuators, dt_s: float = 300.0) -> None:
        self.actuators, self.dt_s = actuators, float(dt_s)
        ms = actuators.models()
        per_step = self.dt_s / 60.0
        self.ramp_up = np.array([_or(m.ramp_up_per_min, math.inf) * per_step for m in ms])
        self.ramp_down = np.array([_or(m.ramp_down_per_min, math.inf) * per_step for m in ms])
        self.deadband = np.array([m.deadband for m in ms])
        self.min_level = np.array([m.min_level for m in ms])
        self.dwell = actuators.dwell_steps(self.dt_s)
        self.min_on = np.array([_steps(m.min_on_s, self.dt_s) for m in ms], np.int64)
        self.min_off = np.array([_steps(m.min_off_s, self.dt_s) for m in ms], np.int64)
        self.lock_t = np.array([_or(m.lockout_t_out_c, -math.inf) for m in ms])
        self.lock_dep = np.array([m.lockout_depression_k for m in ms])
        self.on_off = np.array([m.on_off for m in ms])
        bad = [U_NAMES[a] for a in range(N_U) if min(self.ramp_up[a], self.ramp_down[a]) <= self.deadband[a]]
        if bad:
            raise ValueError(f"actuators: the ramp per step must exceed the deadband ({', '.join(bad)})")
        self.reset()

    def reset(self, u0=None) -> None:
        """Start at position u0, every timer long ago; None: the position is not known yet
        (:meth:`started` is False until :meth:`reset` gives one)."""
        self.breaks_ = 0
        self._window_cache = self._must_run_cache = None
        if u0 is None:
            self.pos_ = None
            return
        self.pos_ = np.clip(np.nan_to_num(np.asarray(u0, float), nan=0.0), 0.0, 1.0)
        on = self.pos_ > 0.0
        self.on_steps_ = np.where(on, LONG_AGO, 0).astype(np.int64)
        self.off_steps_ = np.where(on, 0, LONG_AGO).astype(np.int64)
        self.since_move_ = np.full(N_U, LONG_AGO, np.int64)

    @property
    def started(self) -> bool:
        """True once the bank has a position."""
        return self.pos_ is not None

    def get_state(self) -> dict:
        if self.pos_ is None:
            return {"pos": None, "breaks": int(self.breaks_)}
        return {"pos": self.pos_.tolist(), "on_steps": self.on_steps_.tolist(),
                "off_steps": self.off_steps_.tolist(), "since_move": self.since_move_.tolist(),
                "breaks": int(self.breaks_)}

    def set_state(self, state: dict) -> None:
        self.breaks_ = int(state.get("breaks", 0))
        self._window_cache = self._must_run_cache = None
        if state.get("pos") is None:
            self.pos_ = None
            return
        self.pos_ = np.array(state["pos"], float)   # copies: the timers advance in place
        self.on_steps_ = np.array(state["on_steps"], np.int64)
        self.off_steps_ = np.array(state["off_steps"], np.int64)
        self.since_move_ = np.array(state["since_move"], np.int64)

    def locked(self, w) -> np.ndarray:
        """(5,) bool: the actuators the outdoor air w (t_out_c, rh_out_pct, ..., pressure_hpa)
        locks out (below the lockout temperature or the wet-bulb depression)."""
        out = np.empty(N_U, np.bool_)
        _locked_into(float(w[0]), float(w[1]), float(w[4]) * 100.0, self.lock_t, self.lock_dep, out)
        return out

    def window(self, w, override: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lo, hi, frozen) the range of commands each actuator follows next step (before its
        modulation range and deadband, which :meth:`project` applies), and whether its dwell or
        its minimum on/off time holds it where it is. Kept until the state or the air changes
        (the plant, the safety filter and the MPC ask within one step)."""
        key = (bool(override), float(w[0]), float(w[1]), float(w[4]))
        c = self._window_cache
        if c is not None and c[0] == key:
            return c[1]
        win = self._window(w, override)
        self._window_cache = (key, win)
        return win

    def _window(self, w, override: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`window` computed (the compiled _window_into)."""
        lo, hi, frozen = np.empty(N_U), np.empty(N_U), np.empty(N_U, np.bool_)
        _window_into(self.pos_, self.ramp_down, self.ramp_up, self.min_level, self.since_move_, self.dwell,
                     self.on_steps_, self.min_on, self.off_steps_, self.min_off, self.lock_t, self.lock_dep,
                     float(w[0]), float(w[1]), float(w[4]) * 100.0, bool(override), lo, hi, frozen)
        return lo, hi, frozen

    def must_run(self, override: bool = False) -> np.ndarray:
        """(5,) bool: the actuators that are on and inside their minimum run time (none under an
        override)."""
        if override:
            return np.zeros(N_U, bool)
        if self._must_run_cache is None:   # kept until the state changes (asked several times a step)
            self._must_run_cache = (self.pos_ > 0.0) & (self.on_steps_ < self.min_on)
            self._must_run_cache.setflags(write=False)
        return self._must_run_cache

    def project(self, U, w, override: bool = False) -> np.ndarray:
        """The commands (..., 5) the actuators would follow for commands U next step (no state
        change): clipped to 0..1 and to the window, moves within the deadband not made, levels
        below the modulation range rounded to off or its lowest level, a stop allowed from any
        level once the minimum run time is over for an actuator that starts and stops (a ramped
        one, the fans and the damper, ramps down to off). Idempotent: a projected command projects
        onto itself."""
        U = np.asarray(U, float)
        lo, hi, frozen = self.window(w, override)
        U2 = np.ascontiguousarray(U.reshape(-1, N_U))
        V = _project_rows(U2, self.pos_, lo, hi, frozen, self.must_run(override), self.deadband, self.min_level,
                          self.on_off)
        return V.reshape(U.shape)

    def follow(self, u, w, override: bool = False, cap=None) -> tuple[np.ndarray, bool]:
        """Follow command u (5,) for one step: (the command followed, whether the actuators could
        not follow u); the run state advances. An override that changed the projection counts a
        break. cap (5,): the largest level each actuator has power for this step (a grid event):
        above it an actuator stops or falls at once, whatever its ramp or minimum run, and
        starts again from there (not counted as a difference: the grid, not the actuator)."""
        v = self.project(u, w, override)
        if override and not np.array_equal(v, self.project(u, w, False)):
            self.breaks_ += 1
        u_a = np.asarray(u, float)
        differs = bool(np.any(np.abs(v - np.where(np.isfinite(u_a), u_a, v)) > 1e-9))
        if cap is not None:
            v = np.minimum(v, np.asarray(cap, float))
        self.advance(v)
        return v, differs

    def advance(self, v) -> None:
        """Advance the timers by one step in which the actuators followed v (5,)."""
        v = np.array(v, float)
        _advance_timers(v, self.pos_, self.since_move_, self.on_steps_, self.off_steps_)
        self.pos_ = v
        self._window_cache = self._must_run_cache = None


@njit(cache=True)
def _locked_into(t, rh, p_pa, lock_t, lock_dep, out):
    """ActuatorBank.locked: below the lockout temperature, or (for an actuator with a wet-bulb
    depression limit, when one is not locked already) a smaller wet-bulb depression."""
    need = False
    for a in range(out.shape[0]):
        out[a] = t < lock_t[a]
        if lock_dep[a] > 0.0 and not out[a]:
            need = True
    if need:
        dep = t - wet_bulb_fast_one(t, humidity_ratio_one(t, rh, p_pa), p_pa)
        for a in range(out.shape[0]):
            out[a] = out[a] or dep < lock_dep[a]


@njit(cache=True)
def _window_into(pos, ramp_down, ramp_up, min_level, since_move, dwell, on_steps, min_on, off_steps, min_off,
                 lock_t, lock_dep, t, rh, p_pa, override, lo, hi, frozen):
    """ActuatorBank.window element by element: the ramp window (a start to the lowest level at
    least), the dwell, the minimum run (lo at the lowest level) and rest (hi 0), the lockouts;
    an override lifts all but the lockouts."""
    lock = np.empty(pos.shape[0], np.bool_)
    _locked_into(t, rh, p_pa, lock_t, lock_dep, lock)
    for a in range(pos.shape[0]):
        on = pos[a] > 0.0
        l, h = max(0.0, pos[a] - ramp_down[a]), min(1.0, pos[a] + ramp_up[a])
        if not on:
            h = max(h, min_level[a])
        fz = since_move[a] < dwell[a]
        must_run = on and on_steps[a] < min_on[a]
        must_rest = (not on) and off_steps[a] < min_off[a]
        if override:
            l, h, fz, must_run, must_rest = 0.0, 1.0, False, False, False
        if must_run:
            l = max(l, max(min_level[a], 1e-9))
        if must_rest or lock[a]:
            h = 0.0
        if lock[a]:
            l = 0.0
        lo[a], hi[a], frozen[a] = l, h, fz


@njit(cache=True)
def _advance_timers(v, pos, since_move, on_steps, off_steps):
    """ActuatorBank.advance on the timers (in place): a move resets the dwell count, a running
    actuator counts its run, a stopped one its rest (each capped at LONG_AGO)."""
    for a in range(v.shape[0]):
        since_move[a] = 1 if abs(v[a] - pos[a]) > 1e-12 else min(since_move[a] + 1, LONG_AGO)
        if v[a] > 0.0:
            on_steps[a], off_steps[a] = min(on_steps[a] + 1, LONG_AGO), 0
        else:
            on_steps[a], off_steps[a] = 0, min(off_steps[a] + 1, LONG_AGO)


@njit(cache=True)
def _project_rows(U, pos, lo, hi, frozen, must_run, deadband, min_level, on_off):
    """ActuatorBank.project on rows U (N, 5), element by element: clip to 0..1 (a non-finite
    command: the position), the modulation range, the deadband, a stop inside the minimum run
    refused, a stop of an on/off actuator from any level, the window, a float residue to 0, the
    dwell."""
    out = np.empty_like(U)
    for r in range(U.shape[0]):
        for a in range(U.shape[1]):
            v = U[r, a]
            v = min(max(v, 0.0), 1.0) if math.isfinite(v) else pos[a]
            ml = min_level[a]
            if 0.0 < v < ml:
                v = ml if v >= 0.5 * ml else 0.0
            if abs(v - pos[a]) <= deadband[a]:
                v = pos[a]
            if v == 0.0 and must_run[a]:
                v = pos[a]
            if not (v == 0.0 and on_off[a]):
                v = min(max(v, lo[a]), hi[a])
            if v < 1e-9:
                v = 0.0
            if frozen[a] and hi[a] > 0.0:
                v = pos[a]
            out[r, a] = v
    return out


__all__ = ["KINDS", "ActuatorBank", "ActuatorModel", "Actuators"]
