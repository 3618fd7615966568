"""Safety filter applied after every decision: interlocks, minimum and failsafe ventilation.

Rules (the hard limits of models.control.cost.SafetyLimits and the safety and conflict
definitions of docs/metrics.md #7-#8), in this order:
1. invalid inputs (NaN / out of physical range in state, measurements or outdoor) -> failsafe
   ventilation, heater and cooler off;
2. invalid command values (NaN, outside 0..1) -> replaced / clipped;
3. never heat and cool together (keep the one the indoor temperature calls for);
4. no heating above the ventilation air quality needs (cap ventilation at (1+delta) * need;
   switch the heater off instead when the barn is above its band or CO2 is in alarm);
4b. evaporative pad locked out below pad_min_outdoor_c outdoor (frost on wet pads; a barn's
    lockout near 18 degC with PAD_RULES) or when the outdoor wet-bulb depression is below
    pad_min_depression_k (the pad would only wet the air); once on it runs at least
    pad_min_run_steps, once off it dries for pad_drying_steps before it may start again;
5. CO2 above the hard limit -> ventilation at least the emergency level, no heating cap;
6. minimum ventilation always.
Every change is logged as a short text in Command.interventions.

Grid events: a power cut with no generator leaves no command that keeps the limits (no fans,
no pads), so the filter cannot enforce them; it raises the alarm instead, as early as the
controller's plan sees the event (``event_alarm``: the plan's THI or CO2 on a step with reduced
power crosses thi_alarm or co2_hard_ppm), so that the farmer can act before it (open doors,
bring a generator, sprinkle the animals).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from models.climate.psychrometrics import humidity_ratio, wet_bulb_fast
from models.control.command import (
    ACTUATORS,
    I_COOL,
    I_DAMPER,
    I_HEAT,
    I_VENT,
    N_U,
    Command,
    Guidance,
    Observation,
)

#: plausible ranges of inputs; outside -> sensor/input fault
STATE_RANGE = {"t_in_c": (-40.0, 60.0), "t_struct_c": (-40.0, 60.0),
               "w_in_kgkg": (0.0, 0.06), "co2_ppm": (200.0, 30000.0)}
OUTDOOR_RANGE = ((-50.0, 55.0), (0.0, 100.0), (0.0, 60.0), (0.0, 1500.0), (500.0, 1100.0))


@dataclass(frozen=True)
class SafetyParams:
    """u_vent_min: minimum ventilation (fraction of fan capacity; 60-100 m3/h/head of a 600-1000
    m3/h/head maximum is ~0.1, section 2.6). failsafe_vent: ventilation when inputs are
    invalid. co2_hard_ppm: hard CO2 limit; co2_emergency_vent: ventilation forced above it.
    conflict_delta: tolerance on the ventilation need (section 5.3 item 8, 0.1).
    pad_min_outdoor_c: evaporative pad locked out below this outdoor temperature (frost on the
    wet pad). pad_band_k: optionally also lock the pad out while the barn is cooler than
    t_high - pad_band_k (off by default: with 10 degC / 2 K the winter week on real weather lost
    comfort and smoothness - forced switch-offs - so only the frost rule is on). thi_alarm: the
    THI of the grid-event alarm (79: the LWSI 'danger' threshold, Hubbard et al. 1999, as
    SafetyLimits.thi_danger)."""

    u_vent_min: float = 0.1
    failsafe_vent: float = 0.4
    failsafe_damper: float = 0.6
    co2_hard_ppm: float = 3000.0
    co2_emergency_vent: float = 0.5
    conflict_delta: float = 0.1
    pad_min_outdoor_c: float = 3.0
    pad_band_k: float = float("inf")
    pad_min_depression_k: float = 0.0
    pad_min_run_steps: int = 0
    pad_drying_steps: int = 0
    thi_alarm: float = 79.0


#: the pad rules a barn's climate computer applies (every controller of the EUR objectives): on
#: only above 18 degC outdoor with a wet-bulb depression of at least 4 K, at least 10 min once
#: on, 30 min to dry once off (5-minute steps)
PAD_RULES = SafetyParams(pad_min_outdoor_c=18.0, pad_min_depression_k=4.0, pad_min_run_steps=2,
                         pad_drying_steps=6)


def _finite_in(v: float, lo: float, hi: float) -> bool:
    return math.isfinite(v) and lo <= v <= hi


_XW_LO = np.array([r[0] for r in STATE_RANGE.values()] + [r[0] for r in OUTDOOR_RANGE])
_XW_HI = np.array([r[1] for r in STATE_RANGE.values()] + [r[1] for r in OUTDOOR_RANGE])


def input_faults(obs: Observation) -> list[str]:
    """Names of invalid inputs in an observation (empty if all valid)."""
    x = np.asarray(obs.x, float).reshape(-1)
    w = np.asarray(obs.w, float).reshape(-1)
    if x.shape[0] == 4 and w.shape[0] == 5:   # every step: one vector test, then the names
        v = np.concatenate([x, w])
        if bool(np.all((v >= _XW_LO) & (v <= _XW_HI))) and not _measured_faults(obs):
            return []
    faults: list[str] = []
    for i, (name, (lo, hi)) in enumerate(STATE_RANGE.items()):
        if i < x.shape[0] and not _finite_in(float(x[i]), lo, hi):
            faults.append(f"state {name}={x[i]!r}")
    names = ("t_out_c", "rh_out_pct", "wind_ms", "ghi_wm2", "pressure_hpa")
    for i, (lo, hi) in enumerate(OUTDOOR_RANGE):
        if i < w.shape[0] and not _finite_in(float(w[i]), lo, hi):
            faults.append(f"outdoor {names[i]}={w[i]!r}")
    return faults + _measured_faults(obs)


_X_RANGES = tuple(STATE_RANGE.values())
#: (field, low, high) of the measured indoor values a reading may hold
_MEASURED_RANGE = (("t_in_c", -40.0, 60.0), ("rh_in_pct", 0.0, 100.0), ("co2_ppm", 200.0, 30000.0))


def _inputs_valid(obs: Observation) -> bool:
    """``not input_faults(obs)``, on plain floats for the usual (4,) state and (5,) outdoor arrays."""
    x, w = obs.x, obs.w
    if not (type(x) is np.ndarray and type(w) is np.ndarray and x.shape == (4,) and w.shape == (5,)):
        return not input_faults(obs)
    for v, (lo, hi) in zip(x.tolist(), _X_RANGES):
        if not lo <= v <= hi:   # NaN fails too
            return False
    for v, (lo, hi) in zip(w.tolist(), OUTDOOR_RANGE):
        if not lo <= v <= hi:
            return False
    for name, lo, hi in _MEASURED_RANGE:
        if _measured_fault(getattr(obs, name), lo, hi):
            return False
    return True


def _measured_fault(v, lo: float, hi: float) -> bool:
    """A measured value outside lo..hi (None or NaN: not measured, no fault)."""
    if type(v) is float:
        return not math.isnan(v) and not lo <= v <= hi
    return v is not None and not (isinstance(v, float) and math.isnan(v)) and not _finite_in(float(v), lo, hi)


def _measured_faults(obs: Observation) -> list[str]:
    """Measured indoor values outside their range (None or NaN = not measured, no fault)."""
    out = []
    for name, lo, hi in _MEASURED_RANGE:
        v = getattr(obs, name)
        if _measured_fault(v, lo, hi):
            out.append(f"measured {name}={v!r}")
    return out


class SafetyFilter:
    """Enforces interlocks on a decided command and logs every intervention.

    vent_need: callable(observation) -> ventilation fraction that air quality needs (CO2, RH,
    design minimum); default: params.u_vent_min.
    """

    def __init__(self, params: SafetyParams | None = None,
                 vent_need: Callable[[Observation], float] | None = None) -> None:
        self.params = params or SafetyParams()
        self.vent_need = vent_need
        self.reset()

    def reset(self) -> None:
        """Run state: steps the pad has run (``pad_on_steps_``) and steps since it stopped
        (``pad_off_steps_``)."""
        self.pad_on_steps_, self.pad_off_steps_ = 0, 10**6
        self._lockout_cache: tuple | None = None
        self.alarm_: str | None = None

    def event_alarm(self, thi: np.ndarray, co2_ppm: np.ndarray, limited: np.ndarray, dt_s: float) -> str | None:
        """The alarm text when a predicted trajectory (THI and CO2 after each step, (H,)) crosses
        thi_alarm or co2_hard_ppm on a step whose power is limited (``limited`` (H,) bool: a grid
        event), naming the lead time to the first crossing, min, and the worst values; None
        otherwise. Kept in ``alarm_``."""
        p = self.params
        thi, co2 = np.asarray(thi, float), np.asarray(co2_ppm, float)
        bad = np.asarray(limited, bool) & ((thi >= p.thi_alarm) | (co2 >= p.co2_hard_ppm))
        if not bad.any():
            self.alarm_ = None
            return None
        k = int(np.argmax(bad))
        lead_min = (k + 1) * dt_s / 60.0
        self.alarm_ = (f"alarm: grid event ahead, THI {float(thi[bad].max()):.0f} (limit {p.thi_alarm:g}) / CO2 "
                       f"{float(co2[bad].max()):.0f} ppm (limit {p.co2_hard_ppm:g}) predicted, first crossing in "
                       f"{lead_min:.0f} min")
        return self.alarm_

    def get_state(self) -> dict:
        return {"pad_on_steps": self.pad_on_steps_, "pad_off_steps": self.pad_off_steps_}

    def set_state(self, state: dict) -> None:
        self.pad_on_steps_ = int(state.get("pad_on_steps", 0))
        self.pad_off_steps_ = int(state.get("pad_off_steps", 10**6))

    def required_vent(self, obs: Observation) -> float:
        p = self.params
        if self.vent_need is None:
            return p.u_vent_min
        v = float(self.vent_need(obs))
        return min(1.0, max(p.u_vent_min, v)) if math.isfinite(v) else p.failsafe_vent

    def pad_lockout(self, obs: Observation, g: Guidance) -> bool:
        """True when the weather or the barn locks the pad out: outdoor below
        pad_min_outdoor_c (frost), a wet-bulb depression below pad_min_depression_k, or (with a
        finite pad_band_k) the barn cooler than t_high - pad_band_k. Kept for the observation
        and guidance last asked about (a decision asks up to three times)."""
        c = self._lockout_cache
        if c is not None and c[0] is obs and c[1] is g:
            return c[2]
        v = self._pad_lockout(obs, g)
        self._lockout_cache = (obs, g, v)
        return v

    def _pad_lockout(self, obs: Observation, g: Guidance) -> bool:
        p = self.params
        w = np.asarray(obs.w, float)
        t_in = obs.t_in_c if math.isfinite(obs.t_in_c) else float(np.asarray(obs.x)[0])
        if not (w[0] >= p.pad_min_outdoor_c and t_in >= g.t_high_c - p.pad_band_k):
            return True
        if p.pad_min_depression_k > 0.0:
            pa = w[4] * 100.0
            t_wb = float(wet_bulb_fast(w[0], humidity_ratio(w[0], w[1], pa), pa))
            return w[0] - t_wb < p.pad_min_depression_k
        return False

    def pad_allowed(self, obs: Observation, g: Guidance) -> bool:
        """The pad may run now: not locked out, and running already or dried long enough."""
        if self.pad_lockout(obs, g):
            return False
        return self.pad_on_steps_ > 0 or self.pad_off_steps_ >= self.params.pad_drying_steps

    def pad_must_run(self, obs: Observation, g: Guidance) -> bool:
        """The pad is on and has not yet run its minimum time (and the weather still allows it)."""
        return 0 < self.pad_on_steps_ < self.params.pad_min_run_steps and not self.pad_lockout(obs, g)

    def apply(self, cmd: Command, obs: Observation, g: Guidance) -> Command:
        """The command after every interlock (call once per applied step: it counts the pad's
        run and drying time)."""
        out = self._checked(cmd, obs, g)
        if out.u_cool > 0.0:
            self.pad_on_steps_, self.pad_off_steps_ = self.pad_on_steps_ + 1, 0
        else:
            self.pad_on_steps_, self.pad_off_steps_ = 0, self.pad_off_steps_ + 1
        return out

    def _checked(self, cmd: Command, obs: Observation, g: Guidance) -> Command:
        """The interlocks of _checked_array on plain floats (a step's five numbers cost less as
        Python floats than as a numpy array); inputs with a fault or a command with an invalid
        value take _checked_array itself."""
        u = [cmd.u_vent, cmd.u_heat, cmd.u_cool, cmd.u_damper, cmd.u_light]
        if not (0.0 <= u[0] <= 1.0 and 0.0 <= u[1] <= 1.0 and 0.0 <= u[2] <= 1.0 and 0.0 <= u[3] <= 1.0
                and 0.0 <= u[4] <= 1.0) or not _inputs_valid(obs):
            return self._checked_array(cmd, obs, g)
        return self._interlocks(cmd, u, list(cmd.interventions), obs, g)

    def _checked_array(self, cmd: Command, obs: Observation, g: Guidance) -> Command:
        """The interlocks on a (5,) array: every case, faults and invalid commands included (the
        reference of :meth:`_checked`)."""
        p = self.params
        log: list[str] = list(cmd.interventions)
        u = cmd.as_array()
        faults = input_faults(obs)
        if faults:
            u_fs = u.copy()
            u_fs[I_VENT] = max(p.failsafe_vent, u[I_VENT] if math.isfinite(u[I_VENT]) else 0.0)
            u_fs[I_VENT] = min(u_fs[I_VENT], 1.0)
            u_fs[I_HEAT] = 0.0
            u_fs[I_COOL] = 0.0
            u_fs[I_DAMPER] = max(p.failsafe_damper, min(1.0, u[I_DAMPER]) if math.isfinite(u[I_DAMPER]) else 0.0)
            u_fs = np.where(np.isfinite(u_fs), np.clip(u_fs, 0.0, 1.0), 0.0)
            log.append("failsafe: invalid input " + ", ".join(faults))
            return Command.from_array(u_fs, reason=cmd.reason + " | failsafe", interventions=tuple(log))

        bad = ~np.isfinite(u) | (u < 0.0) | (u > 1.0)
        if bad.any():
            for i in np.flatnonzero(bad):
                log.append(f"invalid {ACTUATORS[i]}={u[i]!r} -> clipped")
            u = np.where(np.isfinite(u), np.clip(u, 0.0, 1.0), 0.0)
            if not math.isfinite(cmd.u_vent):
                u[I_VENT] = p.failsafe_vent

        return self._interlocks(cmd, u, log, obs, g)

    def _interlocks(self, cmd: Command, u, log: list[str], obs: Observation, g: Guidance) -> Command:
        """Rules 3-6 on u (five valid values, a list or an array: changed in place) with the log
        so far; ``cmd`` itself when nothing changed."""
        p = self.params
        t_in = obs.t_in_c if math.isfinite(obs.t_in_c) else float(np.asarray(obs.x)[0])
        co2 = obs.co2_ppm if math.isfinite(obs.co2_ppm) else float(np.asarray(obs.x)[3])
        t_mid = 0.5 * (g.t_low_c + g.t_high_c)

        if u[I_HEAT] > 0.0 and u[I_COOL] > 0.0:
            if t_in >= t_mid:
                log.append(f"heat+cool: heater {u[I_HEAT]:.2f}->0 (t_in {t_in:.1f} >= {t_mid:.1f})")
                u[I_HEAT] = 0.0
            else:
                log.append(f"heat+cool: cooler {u[I_COOL]:.2f}->0 (t_in {t_in:.1f} < {t_mid:.1f})")
                u[I_COOL] = 0.0

        if u[I_COOL] > 0.0 and not self.pad_allowed(obs, g):
            log.append(f"pad lockout: cooler {u[I_COOL]:.2f}->0 (t_out {float(np.asarray(obs.w)[0]):.1f}, "
                       f"t_in {t_in:.1f}: pad lockout rule)")
            u[I_COOL] = 0.0
        elif u[I_COOL] == 0.0 and self.pad_must_run(obs, g):
            u[I_COOL] = max(float(obs.u_prev.u_cool), 0.1)
            log.append(f"pad min run: cooler 0->{u[I_COOL]:.2f} ({self.pad_on_steps_} of "
                       f"{p.pad_min_run_steps} steps)")
            if u[I_HEAT] > 0.0:
                log.append(f"heat+cool: heater {u[I_HEAT]:.2f}->0 (pad in its minimum run)")
                u[I_HEAT] = 0.0

        need = self.required_vent(obs)
        co2_alarm = co2 > p.co2_hard_ppm
        if co2_alarm and u[I_VENT] < max(need, p.co2_emergency_vent):
            new = max(need, p.co2_emergency_vent)
            log.append(f"co2 {co2:.0f} > {p.co2_hard_ppm:.0f}: vent {u[I_VENT]:.2f}->{new:.2f}")
            u[I_VENT] = new
        cap = min(1.0, (1.0 + p.conflict_delta) * need)
        if u[I_HEAT] > 0.0 and u[I_VENT] > cap + 1e-9:
            if t_in <= g.t_high_c and not co2_alarm:
                log.append(f"heat-vent conflict: vent {u[I_VENT]:.2f}->{cap:.2f} (need {need:.2f})")
                u[I_VENT] = cap
            else:
                log.append(f"heat-vent conflict: heater {u[I_HEAT]:.2f}->0 (vent {u[I_VENT]:.2f} > need {need:.2f})")
                u[I_HEAT] = 0.0

        if u[I_VENT] < p.u_vent_min:
            log.append(f"min vent: {u[I_VENT]:.2f}->{p.u_vent_min:.2f}")
            u[I_VENT] = p.u_vent_min

        if len(log) == len(cmd.interventions) and list(u) == [cmd.u_vent, cmd.u_heat, cmd.u_cool, cmd.u_damper,
                                                              cmd.u_light]:
            return cmd
        return Command(*(float(v) for v in u), reason=cmd.reason, interventions=tuple(log))


assert N_U == 5
