"""Two simple controllers for `barntwin simulate`: fixed commands and a thermostat.

They answer ``decide_array(x, w, hour_local) -> u`` (5,) in U_NAMES order. The MPCs and the
B0 baseline with the common ``decide(observation, guidance)`` interface live in models/control/.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models.climate.simulator import U_NAMES

_KEYS = {"vent": 0, "heat": 1, "cool": 2, "damper": 3, "light": 4}


@dataclass(frozen=True)
class ConstantController:
    """Always the same command (a do-nothing reference)."""

    u: tuple[float, float, float, float, float] = (1.0, 0.0, 0.0, 1.0, 0.0)
    name: str = "constant"

    def decide_array(self, x: np.ndarray, w: np.ndarray, hour_local: float) -> np.ndarray:
        return np.asarray(self.u, dtype=float)


@dataclass(frozen=True)
class ThermostatParams:
    """Set points of the simple thermostat (degC, ppm, fractions)."""

    t_heat_c: float = 8.0  # heater full on below, off 1 K above
    t_vent_low_c: float = 12.0  # ventilation at minimum below, rising linearly ...
    t_vent_high_c: float = 20.0  # ... to full at this indoor temperature
    t_cool_c: float = 26.0  # pad on above, off 1.5 K below
    vent_min: float = 0.08  # minimum ventilation (~7,000 m3/h, CO2/moisture; physics sheet 2.6)
    co2_max_ppm: float = 2500.0  # ventilation boosted above this
    rh_max_pct: float = 85.0  # and above this indoor RH
    lights_on_h: float = 6.0
    lights_off_h: float = 22.0


class ThermostatController:
    """Rule-based thermostat with hysteresis on heater and pad (not a tuned baseline; see B0)."""

    name = "thermostat"

    def __init__(self, params: ThermostatParams | None = None, p_site_pa: float = 86_860.0):
        self.p = params or ThermostatParams()
        self.p_site_pa = p_site_pa
        self._heat = False
        self._cool = False

    def reset(self) -> None:
        self._heat = False
        self._cool = False

    def decide_array(self, x: np.ndarray, w: np.ndarray, hour_local: float) -> np.ndarray:
        from models.climate.psychrometrics import relative_humidity

        p = self.p
        t_in, co2 = float(x[0]), float(x[3])
        rh_in = float(relative_humidity(t_in, x[2], self.p_site_pa))
        if t_in < p.t_heat_c:
            self._heat = True
        elif t_in > p.t_heat_c + 1.0:
            self._heat = False
        if t_in > p.t_cool_c:
            self._cool = True
        elif t_in < p.t_cool_c - 1.5:
            self._cool = False
        frac = np.clip((t_in - p.t_vent_low_c) / (p.t_vent_high_c - p.t_vent_low_c), 0.0, 1.0)
        vent = p.vent_min + (1.0 - p.vent_min) * frac
        if co2 > p.co2_max_ppm or rh_in > p.rh_max_pct:
            vent = max(vent, min(1.0, 2.5 * p.vent_min))
        if self._cool:
            vent = 1.0
        damper = float(np.clip(0.15 + vent, 0.0, 1.0))
        light = 1.0 if p.lights_on_h <= hour_local < p.lights_off_h else 0.0
        return np.array([vent, 1.0 if self._heat else 0.0, 1.0 if self._cool else 0.0, damper, light])


def parse_constant(text: str) -> ConstantController:
    """'constant:vent=1,heat=0,cool=0,damper=1,light=0' (missing keys: vent 1, damper 1, rest 0)."""
    vals = {"vent": 1.0, "heat": 0.0, "cool": 0.0, "damper": 1.0, "light": 0.0}
    _, _, body = text.partition(":")
    for item in filter(None, (s.strip() for s in body.split(","))):
        key, sep, val = item.partition("=")
        key = key.strip().removeprefix("u_")
        if not sep or key not in vals:
            raise ValueError(f"controller {text!r}: bad item {item!r}; use keys {sorted(vals)} as key=value")
        try:
            v = float(val)
        except ValueError:
            raise ValueError(f"controller {text!r}: {key} value {val!r} is not a number") from None
        if not 0.0 <= v <= 1.0:
            raise ValueError(f"controller {text!r}: {key}={v} outside 0..1")
        vals[key] = v
    return ConstantController(tuple(vals[k] for k in _KEYS), name=text)


def make_simple_controller(name: str, p_site_pa: float = 86_860.0):
    """'constant[:k=v,...]' or 'thermostat' -> a controller; ValueError for anything else."""
    if name == "constant" or name.startswith("constant:"):
        return parse_constant(name)
    if name == "thermostat":
        return ThermostatController(p_site_pa=p_site_pa)
    raise ValueError(f"unknown simple controller {name!r}: use 'constant:vent=..,heat=..' or 'thermostat'")


__all__ = [
    "U_NAMES",
    "ConstantController",
    "ThermostatController",
    "ThermostatParams",
    "make_simple_controller",
    "parse_constant",
]
