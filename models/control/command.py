"""The common controller interface: Command, Observation and Guidance (the Controller protocol is
models/control/base.py).

Every controller (B0 thermostat, candidate-set MPC, casadi MPC, the edge runtime) answers
``decide(observation, guidance) -> Command`` (docs/controllers.md).
Actuator order matches the climate simulator's command axis (models/climate/axes.py):
("u_vent", "u_heat", "u_cool", "u_damper", "u_light"), each a fraction 0..1 of capacity.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from models.climate.axes import N_U, U_NAMES
from models.control.prices import Prices

#: actuator names in command-axis order (the simulator's axis, models/climate/axes.py)
ACTUATORS = U_NAMES
I_VENT, I_HEAT, I_COOL, I_DAMPER, I_LIGHT = range(N_U)


@dataclass(frozen=True, slots=True)
class Command:
    """One actuator command, each field a fraction 0..1 of capacity.

    ``reason`` says why it was chosen (controller name, cost); ``interventions`` lists every
    change the safety filter made (empty when none), so the step record can log them;
    ``safety_break``: the safety filter lets the command past the actuators' dwell, ramp and
    minimum on/off times (models/climate/actuators.py).
    """

    u_vent: float = 0.0
    u_heat: float = 0.0
    u_cool: float = 0.0
    u_damper: float = 0.0
    u_light: float = 0.0
    reason: str = ""
    interventions: tuple[str, ...] = ()
    safety_break: bool = False

    def as_array(self) -> np.ndarray:
        """The command as a float array in ACTUATORS order, shape (5,)."""
        return np.array(
            [self.u_vent, self.u_heat, self.u_cool, self.u_damper, self.u_light], dtype=float
        )

    @classmethod
    def from_array(cls, u: np.ndarray, reason: str = "", interventions: tuple[str, ...] = ()):
        """Build a Command from a length-5 array in ACTUATORS order (no clipping here)."""
        if type(u) is np.ndarray and u.shape == (N_U,) and u.dtype == np.float64:   # the loops' rows
            return cls(*u.tolist(), reason=reason, interventions=tuple(interventions))
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.shape[0] != N_U:
            raise ValueError(f"command array must have {N_U} entries {ACTUATORS}, got {u.shape[0]}")
        return cls(*u.tolist(), reason=reason, interventions=tuple(interventions))

    def with_(self, **changes: Any) -> Command:
        """A copy with some fields replaced."""
        return dataclasses.replace(self, **changes)

    def is_valid(self) -> bool:
        """True if every actuator value is finite and inside 0..1."""
        return all(math.isfinite(v) and 0.0 <= v <= 1.0 for v in self.as_array())


@dataclass(frozen=True)
class Guidance:
    """Soft bounds, weights and biases the slow loop (SARG, CCLL, RL, tuner) hands the MPC.

    Defaults are a fixed band, so B0/B1 can run without a growth layer. Comfort band and THI/RH
    limits: working band for 300-700 kg fattening bulls, 5-20 degC (optimum 10-15), RH 50-80 %,
    THI <= 72-74 (the soft target below the LWSI "alert" threshold 75, Hubbard et al. 1999; the
    temperature and RH band as commonly quoted from DIN 18910:2017 and CIGR (1984), "Report of
    working group on climatization of animal houses", not checked against their tables). The
    thermoneutral zone ``tnz_low_c..tnz_high_c`` is what the growth layer will supply (LCT about
    -5..5 degC for housed bulls: derived here from the lower critical temperatures of NRC (1981),
    "Effect of Environment on Nutrient Requirements of Domestic Animals", National Academy Press,
    doi:10.17226/4963, lowered for the 1.5-2x maintenance heat of bulls on high-energy diets);
    B_bio rewards candidates that keep the herd inside it.

    lambda_comfort, lambda_energy: multipliers (>= 0) on the comfort and energy weights.
    lambda_vent_heat: ventilation-vs-heating priority in [-1, 1]; +1 favours air renewal
    (cheaper ventilation above need, dearer heating), -1 favours keeping heat in.
    beta_bio: multiplier (>= 0) on the biological-benefit weight (0 switches B_bio off).
    vent_bias, heat_bias: context priors in [-1, 1], shift the candidate lattice centre and
    tilt the cost (a fraction of range the context suggests adding).
    comfort_weight_adj: extra multiplier on the comfort weight from context (CCLL / RL).
    herd_bw_kg, adg_tn_kg_d, dmi_tn_kg_d: the herd's body weight (kg) and its thermoneutral daily
    gain and dry-matter intake (kg/d per head) on the day, which the bio-economic objective
    prices through the growth response; defaults: a 450 kg Holstein bull of the growth model
    (ADG 1.17 kg/d over 250-650 kg, feed:gain about 6.95).
    prices: the price scenario the bio-economic objective prices the day with (the trainer's,
    carried to the edge in the package); None: the controller's own (MPCParams.prices).
    """

    t_low_c: float = 10.0
    t_high_c: float = 20.0
    lambda_comfort: float = 1.0
    lambda_energy: float = 1.0
    lambda_vent_heat: float = 0.0
    beta_bio: float = 1.0
    thi_max: float = 74.0
    rh_max_pct: float = 80.0
    rh_min_pct: float = 40.0
    tnz_low_c: float = 5.0
    tnz_high_c: float = 22.0
    vent_bias: float = 0.0
    heat_bias: float = 0.0
    comfort_weight_adj: float = 1.0
    herd_bw_kg: float = 450.0
    adg_tn_kg_d: float = 1.17
    dmi_tn_kg_d: float = 8.1
    context: str = ""
    phase: str = ""
    prices: Prices | None = None

    def __post_init__(self) -> None:
        for name in GUIDANCE_FIELDS:
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"Guidance.{name} must be finite, got {v}")
        if self.t_low_c >= self.t_high_c:
            raise ValueError(f"Guidance: t_low_c ({self.t_low_c}) must be < t_high_c ({self.t_high_c})")
        if self.tnz_low_c >= self.tnz_high_c:
            raise ValueError("Guidance: tnz_low_c must be < tnz_high_c")
        if not 0.0 <= self.rh_min_pct < self.rh_max_pct <= 100.0:
            raise ValueError("Guidance: need 0 <= rh_min_pct < rh_max_pct <= 100")
        for name in ("lambda_comfort", "lambda_energy", "beta_bio", "comfort_weight_adj", "herd_bw_kg", "adg_tn_kg_d",
                     "dmi_tn_kg_d"):
            if getattr(self, name) < 0:
                raise ValueError(f"Guidance.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("lambda_vent_heat", "vent_bias", "heat_bias"):
            if not -1.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"Guidance.{name} must be in [-1, 1], got {getattr(self, name)}")

    def with_(self, **changes: Any) -> Guidance:
        """A copy with some fields replaced (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """Plain JSON-able data (the prices as their fields)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["prices"] = None if self.prices is None else self.prices.model_dump()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Guidance:
        """The inverse of :meth:`to_dict` (a dict without ``prices`` has none)."""
        d = dict(d)
        pr = d.pop("prices", None)
        return cls(**d, prices=None if pr is None else Prices(**pr))


#: the numeric fields of Guidance, in declaration order
GUIDANCE_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Guidance) if f.type == "float")


@dataclass(frozen=True)
class Observation:
    """What a controller sees at one 5-minute step.

    time_s: seconds since the episode start (or epoch), used for schedules (lights).
    hour_local: local hour of day 0..24 (lights schedule, reports).
    x: the climate state (nx,) in STATES order (the simulator's full state; an edge controller
       fills it from a state estimate).
    t_in_c, rh_in_pct, co2_ppm, thi_in: measured indoor values (NaN when a sensor is missing);
       nh3_ppm: the ammonia reading (NaN without a gas layer or an NH3 sensor).
    w: outdoor now (5,) in DISTURBANCES order; W: forecast over the horizon (H, 5), row 0 = now.
    u_prev: the command applied during the last step.
    load: the herd load object the climate model takes (models.climate HerdLoad).
    u_max: (H, 5) the largest fraction of capacity each actuator may run at during each forecast
       row (ACTUATORS order; grid events are scheduled, so this is known exactly even when the
       weather forecast is not); None: full power over the whole horizon.
    """

    time_s: float
    x: np.ndarray
    w: np.ndarray
    W: np.ndarray
    u_prev: Command
    load: Any = None
    t_in_c: float = float("nan")
    rh_in_pct: float = float("nan")
    co2_ppm: float = float("nan")
    thi_in: float = float("nan")
    hour_local: float = 12.0
    extra: dict = field(default_factory=dict)
    u_max: np.ndarray | None = None
    nh3_ppm: float = float("nan")

    def with_(self, **changes: Any) -> Observation:
        """A copy with some fields replaced: dataclasses.replace without the frozen __init__ (which
        sets each field through object.__setattr__, ~15 us a step); Observation has no
        __post_init__ to skip."""
        unknown = changes.keys() - self.__dict__.keys()
        if unknown:
            raise TypeError(f"Observation has no field(s) {sorted(unknown)}")
        out = object.__new__(Observation)
        out.__dict__.update(self.__dict__)
        out.__dict__.update(changes)
        return out
