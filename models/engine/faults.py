"""Faults injected into the plant or its sensors from a given time (what fault detection must find).

Text form (``barntwin simulate --fault``): ``KIND=VALUE@TIME``, TIME an ISO time (UTC):

    fan=0.5@2018-07-11T12:00           the fan bank delivers 0.5 of its capacity
    damper=stuck@2018-07-11T12:00      the inlet damper stays where it is
    pad=off@2018-07-11T12:00           the pad pump fails (no evaporative cooling)
    t_in_c=0.5@2018-07-11T12:00        the indoor temperature sensor drifts by 0.5 K a day
    co2_ppm=50@2018-07-11T12:00        the CO2 sensor drifts by 50 ppm a day (rh_in_pct alike)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from models.climate.axes import U_NAMES

KINDS: tuple[str, ...] = ("fan", "damper", "pad", "t_in_c", "rh_in_pct", "co2_ppm")
SENSOR_KINDS = KINDS[3:]
_I_COOL, _I_DAMPER = U_NAMES.index("u_cool"), U_NAMES.index("u_damper")


@dataclass(frozen=True)
class Fault:
    """One fault: its kind (KINDS), its value (fan: capacity fraction; sensors: drift per day in
    the sensor's unit; damper, pad: NaN) and the first step it acts on."""

    kind: str
    value: float
    step: int

    def active(self, k: int) -> bool:
        return k >= self.step


def parse_fault(text: str, times_utc: pd.DatetimeIndex) -> Fault:
    """The Fault of ``KIND=VALUE@TIME`` on the run's step times (ValueError naming the part)."""
    try:
        head, when = text.split("@")
        kind, value = head.split("=")
    except ValueError:
        raise ValueError(f"fault {text!r}: give KIND=VALUE@TIME, e.g. fan=0.5@2018-07-11T12:00") from None
    kind = kind.strip()
    if kind not in KINDS:
        raise ValueError(f"fault {text!r}: kind {kind!r} is not one of {', '.join(KINDS)}")
    expected = {"damper": "stuck", "pad": "off"}.get(kind)
    if expected is not None:
        if value.strip() != expected:
            raise ValueError(f"fault {text!r}: {kind} takes {expected!r}")
        v = float("nan")
    else:
        try:
            v = float(value)
        except ValueError:
            raise ValueError(f"fault {text!r}: value {value!r} is not a number") from None
        if kind == "fan" and not 0.0 < v <= 1.0:
            raise ValueError(f"fault {text!r}: a fan bank delivers a fraction in (0, 1] of its capacity")
    try:
        t = pd.Timestamp(when.strip())
    except ValueError:
        raise ValueError(f"fault {text!r}: time {when!r} is not an ISO time") from None
    t = t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")
    k = int(np.searchsorted(times_utc, t))
    if k >= len(times_utc):
        raise ValueError(f"fault {text!r}: {t} is after the run's last step {times_utc[-1]}")
    return Fault(kind, v, k)


def faulty_command(fault: Fault | None, k: int, u: np.ndarray, u_before: np.ndarray) -> np.ndarray:
    """The command the barn receives at step k under an actuator fault: the damper where it was
    (u_before), the pad pump off."""
    if fault is None or not fault.active(k) or fault.kind not in ("damper", "pad"):
        return u
    u = np.array(u, float)
    if fault.kind == "damper":
        u[_I_DAMPER] = u_before[_I_DAMPER]
    else:
        u[_I_COOL] = 0.0
    return u


def sensor_drift(fault: Fault | None, k: int, dt_s: float) -> dict[str, float]:
    """The offset a drifting sensor adds at step k, by field (empty without one)."""
    if fault is None or fault.kind not in SENSOR_KINDS or not fault.active(k):
        return {}
    return {fault.kind: fault.value * (k - fault.step) * dt_s / 86400.0}
