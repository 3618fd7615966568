"""Safety filter applied after every decision: interlocks, minimum and failsafe ventilation.

Rules (the hard limits of models.control.cost.SafetyLimits and the safety and conflict
definitions of docs/metrics.md #7-#8), in this order:
1. invalid inputs (NaN / out of physical range in state, measurements or outdoor) -> failsafe
   ventilation, heater and cooler off;
2. invalid command values (NaN, outside 0..1) -> replaced / clipped;
3. never heat and cool together (keep the one the indoor temperature calls for);
4. no heating above the ventilation air quality needs (cap ventilation at (1+delta) * need;
   switch the heater off instead when the barn is above its band or CO2 is in alarm);
4b. evaporative pad only when the pad's actuator model lets it run (models/climate/actuators.py:
    the outdoor lockout, the minimum run and the drying time of the barn file), and on while
    its minimum run holds;
5. CO2 (or the NH3 reading) above its hard limit -> ventilation at least the emergency level, no
   heating cap;
6. minimum ventilation always;
7. the command projected onto what the actuators follow (their ramps, dwell, modulation range
   and minimum on/off times, tracked by the filter's ActuatorBank), except in an emergency
   (THI at or above thi_alarm, CO2 above the hard limit, or the barn below the herd's lower
   critical temperature), when the filter lets the command past the dwell, ramp and on/off
   times: a safety break, flagged on the command and counted (``actuators.breaks_``).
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

from models.climate.actuators import ActuatorBank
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
from models.gas.constants import NH3_LIMIT_PPM

#: plausible ranges of inputs; outside -> sensor/input fault
STATE_RANGE = {"t_in_c": (-40.0, 60.0), "t_struct_c": (-40.0, 60.0),
               "w_in_kgkg": (0.0, 0.06), "co2_ppm": (200.0, 30000.0)}
OUTDOOR_RANGE = ((-50.0, 55.0), (0.0, 100.0), (0.0, 60.0), (0.0, 1500.0), (500.0, 1100.0))


@dataclass(frozen=True)
class SafetyParams:
    """u_vent_min: minimum ventilation (fraction of fan capacity; 60-100 m3/h/head of a 600-1000
    m3/h/head maximum is ~0.1, section 2.6). failsafe_vent: ventilation when inputs are
    invalid. co2_hard_ppm: hard CO2 limit; co2_emergency_vent: ventilation forced above it (and
    above nh3_hard_ppm, the ammonia reading's hard limit, models/gas/constants.py).
    conflict_delta: tolerance on the ventilation need (section 5.3 item 8, 0.1). thi_alarm:
    the THI of the grid-event alarm and of a safety break (79: the LWSI 'danger' threshold,
    Hubbard et al. 1999, as SafetyLimits.thi_danger)."""

    u_vent_min: float = 0.1
    failsafe_vent: float = 0.4
    failsafe_damper: float = 0.6
    co2_hard_ppm: float = 3000.0
    co2_emergency_vent: float = 0.5
    nh3_hard_ppm: float = NH3_LIMIT_PPM
    conflict_delta: float = 0.1
    thi_alarm: float = 79.0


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
    design minimum); default: params.u_vent_min. actuators: the controller's copy of the barn's
    actuator models (run state: what they follow, advanced by every applied command); None:
    commands pass unprojected (a controller with its own logic, the plant's actuators follow
    it as they can).
    """

    def __init__(self, params: SafetyParams | None = None,
                 vent_need: Callable[[Observation], float] | None = None,
                 actuators: ActuatorBank | None = None) -> None:
        self.params = params or SafetyParams()
        self.vent_need = vent_need
        self.actuators = actuators
        self.reset()

    def reset(self) -> None:
        """Run state: the actuators' positions and timers, the alarm."""
        if self.actuators is not None:
            self.actuators.reset()
        self.alarm_: str | None = None
        self._emergency_cache: tuple | None = None
        self._valid_cache: tuple | None = None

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
        return {} if self.actuators is None else {"actuators": self.actuators.get_state()}

    def set_state(self, state: dict) -> None:
        if self.actuators is not None and "actuators" in state:
            self.actuators.set_state(state["actuators"])

    def required_vent(self, obs: Observation) -> float:
        p = self.params
        if self.vent_need is None:
            return p.u_vent_min
        v = float(self.vent_need(obs))
        return min(1.0, max(p.u_vent_min, v)) if math.isfinite(v) else p.failsafe_vent

    def window(self, obs: Observation, g: Guidance) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The actuators' window for the next step (ActuatorBank.window, with a safety break in an
        emergency); None without actuator models."""
        if self.actuators is None:
            return None
        self._start(obs)
        return self.actuators.window(obs.w, self.emergency(obs, g))

    def _start(self, obs: Observation) -> None:
        """Start the actuator tracking at the observation's previous command (a new run)."""
        if not self.actuators.started:
            self.actuators.reset(obs.u_prev.as_array())

    def emergency(self, obs: Observation, g: Guidance) -> bool:
        """THI at or above thi_alarm, CO2 or the NH3 reading above its hard limit, or the barn below
        the herd's lower critical temperature (``g.tnz_low_c``), or an invalid input (the failsafe
        command): the filter may break the actuators' limits. Kept for the (frozen) observation
        and guidance objects it was asked for (the MPC and the filter ask several times a step)."""
        c = self._emergency_cache
        if c is not None and c[0] is obs and c[1] is g:
            return c[2]
        v = self._emergency(obs, g)
        self._emergency_cache = (obs, g, v)
        return v

    def _emergency(self, obs: Observation, g: Guidance) -> bool:
        """:meth:`emergency` computed."""
        p = self.params
        if not self._valid_inputs(obs):
            return True
        t_in = obs.t_in_c if math.isfinite(obs.t_in_c) else float(np.asarray(obs.x)[0])
        co2 = obs.co2_ppm if math.isfinite(obs.co2_ppm) else float(np.asarray(obs.x)[3])
        return bool(obs.thi_in >= p.thi_alarm or co2 > p.co2_hard_ppm or t_in < g.tnz_low_c
                    or obs.nh3_ppm > p.nh3_hard_ppm)

    def _valid_inputs(self, obs: Observation) -> bool:
        """The module's _inputs_valid(obs), kept for the (frozen) observation object it was asked for."""
        c = self._valid_cache
        if c is None or c[0] is not obs:
            c = self._valid_cache = (obs, _inputs_valid(obs))
        return c[1]

    def pad_allowed(self, obs: Observation, g: Guidance) -> bool:
        """The pad's actuator may run next step (not locked out, not drying)."""
        win = self.window(obs, g)
        return True if win is None else bool(win[1][I_COOL] > 0.0)

    def pad_must_run(self, obs: Observation, g: Guidance) -> bool:
        """The pad is on and has not yet run its minimum time (and the weather still allows it)."""
        win = self.window(obs, g)
        if win is None:
            return False
        return bool(self.actuators.must_run(self.emergency(obs, g))[I_COOL] and win[1][I_COOL] > 0.0)

    def apply(self, cmd: Command, obs: Observation, g: Guidance) -> Command:
        """The command after every interlock, projected onto what the actuators follow (call once
        per applied step: the actuators' timers advance, to the observation's power limit of this
        step when it has one, as the plant's do)."""
        out = self._checked(cmd, obs, g)
        if self.actuators is None:
            return out
        self._start(obs)
        brk = self.emergency(obs, g)
        u = out.as_array()
        v = self.actuators.project(u, obs.w, brk)
        if v[I_HEAT] > 0.0 and v[I_COOL] > 0.0:   # one held on by its dwell or minimum run: the other waits
            wait = I_COOL if u[I_HEAT] == 0.0 else I_HEAT
            out = out.with_(interventions=out.interventions + (
                f"heat+cool: {ACTUATORS[wait]} waits (the other actuator's dwell or minimum run)",))
            u = u.copy()
            u[wait] = 0.0
            v = self.actuators.project(u, obs.w, brk)
        if brk and not np.array_equal(v, self.actuators.project(u, obs.w, False)):
            self.actuators.breaks_ += 1
            out = out.with_(safety_break=True, interventions=out.interventions + (
                "safety break: actuator limits lifted (THI, CO2 or LCT)",))
        self.actuators.advance(v if obs.u_max is None else np.minimum(v, np.asarray(obs.u_max, float)[0]))
        if np.array_equal(v, u):
            return out
        moved = ", ".join(f"{ACTUATORS[a]} {u[a]:.2f}->{v[a]:.2f}" for a in np.flatnonzero(v != u))
        return Command(*v.tolist(), reason=out.reason, interventions=out.interventions + (f"actuator limits: {moved}",),
                       safety_break=out.safety_break)

    def _checked(self, cmd: Command, obs: Observation, g: Guidance) -> Command:
        """The interlocks of _checked_array on plain floats (a step's five numbers cost less as
        Python floats than as a numpy array); inputs with a fault or a command with an invalid
        value take _checked_array itself."""
        u = [cmd.u_vent, cmd.u_heat, cmd.u_cool, cmd.u_damper, cmd.u_light]
        if not (0.0 <= u[0] <= 1.0 and 0.0 <= u[1] <= 1.0 and 0.0 <= u[2] <= 1.0 and 0.0 <= u[3] <= 1.0
                and 0.0 <= u[4] <= 1.0) or not self._valid_inputs(obs):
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
                       f"t_in {t_in:.1f}: the pad's lockout, run or drying rule)")
            u[I_COOL] = 0.0
        elif u[I_COOL] == 0.0 and self.pad_must_run(obs, g):
            u[I_COOL] = max(float(obs.u_prev.u_cool), 0.1)
            log.append(f"pad min run: cooler 0->{u[I_COOL]:.2f} (the pad's minimum run)")
            if u[I_HEAT] > 0.0:
                log.append(f"heat+cool: heater {u[I_HEAT]:.2f}->0 (pad in its minimum run)")
                u[I_HEAT] = 0.0

        need = self.required_vent(obs)
        co2_alarm = co2 > p.co2_hard_ppm
        if co2_alarm and u[I_VENT] < max(need, p.co2_emergency_vent):
            new = max(need, p.co2_emergency_vent)
            log.append(f"co2 {co2:.0f} > {p.co2_hard_ppm:.0f}: vent {u[I_VENT]:.2f}->{new:.2f}")
            u[I_VENT] = new
        nh3_alarm = obs.nh3_ppm > p.nh3_hard_ppm   # False without a reading (NaN)
        if nh3_alarm and u[I_VENT] < max(need, p.co2_emergency_vent):
            new = max(need, p.co2_emergency_vent)
            log.append(f"nh3 {obs.nh3_ppm:.1f} > {p.nh3_hard_ppm:.0f} ppm: vent {u[I_VENT]:.2f}->{new:.2f}")
            u[I_VENT] = new
        co2_alarm = co2_alarm or nh3_alarm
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
