"""BARN MODE: the growth model the twin uses (clearly separate from the original mode).

Differences from original mode (docs/growth-model.md, "Barn mode"), all explicit in ``HerdConfig``:
the indoor daily climate comes from the barn simulator (mean temperature, vapour pressure or RH,
air speed at the animals; no sun, no rain), housed all year (H = 0), site air pressure instead of
101325 Pa, named corrections (``CORRECTIONS``: the original's apparent bugs and the Holstein bull
biology), a Holstein herd with seeded individual variation, a barn diet program by phase, optional
restocking, and the outputs the twin needs (heat split, CO2, moisture, thermoneutral zone,
limiting factor). API: models/growth/API.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator

from models.climate.constants import CO2_MOL_H_PER_HPU, M_CO2_KG_MOL
from models.climate.psychrometrics import site_pressure_pa
from models.yamlio import read_mapping, validation_lines

from . import energy
from .constants import physics as C
from .constants.breeds import BREED_IDS, HOLSTEIN_BULL_POTENTIAL, library
from .feeds import FEED_INDEX, Diet, register_blend
from .herd import DietProgram, HerdParams, Variation, herd_day, initial_state, make_herd_params
from .simulate import FLAG_NAMES, LoopOptions
from .thermoregulation import ThermoOptions, critical_temperatures

#: named corrections of the original's quirks (spec section 14 ids) applied in barn mode
QUIRK_CORRECTIONS = {
    "Q3": "relative humidity clipped at 100 % before the exhaled-air temperature",
    "Q4": "site air pressure (altitude) instead of 101325 Pa",
    "Q5": "humidity ratio rho_v/rho (quotient) instead of rho_v*rho in air and exhaled air",
    "Q11": "potential misc-fat NE uses dMF (not dIMF) in its protein term",
    "Q12": "panting NE enters the heat sums in MJ (no second division by 1000)",
    "Q15": "slot-3 maximum subtracts the fill of the slot-2 maximum A2, not the offer Q2",
    "Q16": "initial fill class with half-open bounds (exact boundaries no longer fall to class 4)",
    "Q17": "slot-4 crude protein read from slot 4's feed (not slot 1's HIF)",
    "Q18": "REDMAINT accumulated over the loop iterations (converges instead of alternating)",
    "Q19": "mobilised non-carcass tissue also leaves the non-carcass lipid and protein pools",
    "Q20": "beef at slaughter taken from end-of-day tissues",
    "Q27": "Grashof number with kinematic viscosity nu = mu/rho (not dynamic mu)",
}
#: named corrections of the Holstein bull's biology in the barn (docs/growth-model.md gives each
#: source and its measured effect)
BIOLOGY_CORRECTIONS = {
    "bull_maintenance": "NEm x 1.15 for intact males (NRC 2000)",
    "nasem_maintenance": "NEm of growing cattle of NASEM 2016, 0.077 Mcal per kg SBW^0.75, x 1.2 "
                         "for Holsteins, instead of the LiGAPS NEm x the library's factor",
    "holstein_potential": "Holstein bull potential: adult weight 1200 kg, Gompertz D 0.85 /yr",
    "nrc_km": "heat increment 1 - km(ME density) of NRC 2000 instead of the feed table's HIF",
    "exhaled_air": "respiratory exchange at ambient RH <= 45 % and exhaled air <= core "
                   "temperature (Berman 2006)",
    "skin_boundary_layer": "skin evaporation through coat and air boundary layer (Lewis relation)",
    "holstein_heat_release": "Holstein sweating x3 and panting level 0.5 at maximum heat release",
    "holstein_sweating": "skin evaporation of Holsteins by skin temperature (da Silva & Maia 2011) "
                         "instead of the B. taurus sweating curve x3",
    "holstein_coat": "coat depth of the Holstein bull 7 mm instead of the B. taurus 12 mm",
    "tissue_size": "vasodilated core-skin conductance x (400 kg / BW)^0.33",
    "calf_lct": "NASEM 2021 calf LCT (15 degC to day 21, 5 degC to weaning) and cold "
                "thermogenesis 2.01 kcal NE per kg EBW^0.75 and K",
    "cold_intake": "cold-acclimation heat so intake follows the NRC 2000 cold factors",
    "continuous_uct": "mixed-convection Nusselt number, bracketed LCT/UCT solve, UCT at the heat "
                      "production without heat stress",
    "tissue_cap": "a tissue catches up to its potential and no further, instead of getting no "
                  "energy for a day once it reaches it",
}
CORRECTIONS = {**QUIRK_CORRECTIONS, **BIOLOGY_CORRECTIONS}
#: Holstein sweating multiplier and panting level at maximum heat release (holstein_heat_release)
HOLSTEIN_SWEAT_FACTOR = 3.0
HOLSTEIN_PANT_LEVEL = 0.5
#: coat depth of Holstein bulls (holstein_coat), m [C]
HOLSTEIN_COAT_M = 0.007
#: reference weight of the vasodilated core-skin conductance CBSMAX (tissue_size) [C]
TISSUE_REF_KG = 400.0
#: NEm multiplier of intact males (bull_maintenance): NRC 2000
BULL_MAINT_FACTOR = 1.15
#: a day is heat-limited when its heat production is within the loop's stop tolerance
#: (DIFFEN_TOL, MJ d-1, per m2) plus this margin of HRmax, W m-2
HEAT_CAP_TOL_WM2 = 0.1
LATENT_WH_PER_G = 0.68         # W h g-1 (2450 kJ kg-1): latent heat of the water vapour


class SlotCfg(BaseModel):
    """One diet slot: a feed of the table, or a named blend of them (``blend``: feed -> DM share,
    defined like the original's MIX)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    feed: str
    blend: dict[str, float] | None = None
    q_kg: float = Field(20.0, ge=0, le=50, description="available kg DM d-1 (20 = ad libitum; a bull "
                        "eats at most about 3 % of its weight, under 40 kg DM)")
    fr: float = Field(1.0, ge=0, le=1, description="target fraction of the diet")

    def model_post_init(self, _ctx) -> None:
        if self.blend:
            register_blend(self.feed, dict(self.blend))
        elif self.feed not in FEED_INDEX:
            raise ValueError(f"unknown feed {self.feed!r} (give 'blend' to define it)")


class DietPhaseCfg(BaseModel):
    """One phase of the diet program: up to 4 slots; applies from an age and/or a weight on."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    name: str
    from_age_d: int = Field(1, ge=1, le=10_000, description="day of life the phase starts")
    from_bw_kg: float | None = Field(None, ge=0, le=1200, description="kg; the phase starts at this weight")
    slots: list[SlotCfg]

    def diet(self) -> Diet:
        sl = list(self.slots) + [SlotCfg(feed="HAY", q_kg=0.0, fr=1.0)] * (4 - len(self.slots))
        if len(sl) != 4:
            raise ValueError(f"diet phase {self.name!r}: at most 4 slots")
        return Diet(self.name, tuple(s.feed for s in sl), tuple(s.q_kg for s in sl),
                    tuple(s.fr for s in sl[:2]) + (1.0, 1.0))


class PreGrowCfg(BaseModel):
    """The herd's life before its entry, grown by the model (``HerdConfig.pre_grow``): bought at
    ``entry_age_d`` and ``entry_bw_kg`` and grown under a constant indoor climate up to the herd's
    entry age, so that it enters in the state (tissues, fat and protein pools, ENGRHIGH) its own
    growth gives, not in the mid-life initialisation's. Defaults: the thermoneutral reference
    climate of the SARG reference paths (models.guidance.sarg REF_T_C, REF_RH_PCT, REF_AIR_MS)."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    entry_age_d: int = Field(..., ge=1, le=730, description="day of life at purchase (1 = birth)")
    entry_bw_kg: float | None = Field(..., ge=20, le=700, description="kg live weight at purchase "
                                      "(null: the breed's birth weight), as HerdConfig.entry_bw_kg")
    t_mean_c: float = Field(12.5, ge=-10, le=25, description="indoor mean temperature, degC; -10-25 degC "
                            "lies inside the thermoneutral zone of weaned bulls (docs/growth-model.md)")
    rh_pct: float = Field(65.0, ge=0, le=100, description="indoor relative humidity, %")
    air_speed_ms: float = Field(0.3, ge=0, le=5, description="air speed at the animals, m s-1")

    def indoor_day(self) -> dict:
        """The pre-grow climate as an indoor day (``indoor_day_arrays`` keys)."""
        return {"t_mean_c": self.t_mean_c, "rh_pct": self.rh_pct, "air_speed_ms": self.air_speed_ms}


class HerdConfig(BaseModel):
    """The barn herd: breed, entry, slaughter, diet program, variation, barn-mode switches.

    Each number is bounded to what a fattening herd can physically be (the reason is the field's
    description), so a sign slip or a unit error is refused instead of simulated."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    breed: str = "holstein"
    sex: Literal["male", "female"] = "male"
    n_head: int = Field(120, ge=1, le=5000, description="head in the barn; one fattening barn holds hundreds, "
                        "5000 is the edge controller's bound too")
    entry_age_d: int = Field(1, ge=1, le=730, description="day of life at entry (1 = birth); fattening bulls "
                             "are slaughtered by about 24 months")
    entry_bw_kg: float | None = Field(None, ge=20, le=700, description="kg (null: the breed's birth weight); "
                                      "20 kg is below the lightest calf at birth, 700 kg above any animal "
                                      "still entering fattening")
    pre_grow: PreGrowCfg | None = Field(None, description="purchase grown by the model up to entry_age_d "
                                        "(then entry_bw_kg must be null: the weight is the grown one); "
                                        "null: the mid-life initialisation at entry_age_d and entry_bw_kg")
    slaughter_kg: float | None = Field(600.0, ge=20, le=1200, description="kg, above the entry weight; 1200 kg "
                                       "is the mature weight of Holstein bulls (1000-1200 kg), never reached "
                                       "in fattening; null: no slaughter within the horizon")
    restock: bool = True
    batches: Literal["continuous", "all_in_all_out"] = Field(
        "continuous", description="continuous: each animal leaves at slaughter_kg and its slot is "
        "restocked the next day; all_in_all_out: the whole pen is sold on the first day the batch's "
        "mean weight reaches slaughter_kg, stays empty gap_d days and is restocked at entry")
    gap_d: int = Field(14, ge=0, le=365, description="empty days between the sale of a batch and the "
                       "next batch (cleaning and disinfection of an all-in/all-out pen), d")
    altitude_m: float = Field(1280.0, ge=-430, le=5000, description="m above sea level, the Dead Sea shore "
                              "to above the highest cattle farms (as models.weather.site.Site)")
    site_pressure_pa: float | None = Field(None, ge=50_000, le=110_000, description="Pa; the standard "
                                           "atmosphere gives 54 kPa at 5000 m, sea-level highs stay below 110 kPa")
    milk_end_d: int = Field(70, ge=0, le=365, description="weaning age, d (the original weans at 210 d)")
    birth_weight_cv: float = Field(0.08, ge=0, le=0.3, description="coefficient of variation; the draws are "
                                   "clipped at +-3 sd, so 1 - 3 cv must stay positive")
    potential_cv: float = Field(0.05, ge=0, le=0.3, description="coefficient of variation; the draws are "
                                "clipped at +-3 sd, so 1 - 3 cv must stay positive")
    corrections: tuple[str, ...] = tuple(CORRECTIONS)
    thermo_solver: Literal["newton", "damped"] = "newton"
    tnz: str = "per_animal"           # per_animal | herd_mean | off
    hourly_thermo: bool = False       # HRmax/HRmin as the mean of hourly limits (t_hourly_c)
    heat_split: Literal["animal", "house"] = "animal"   # CIGR 2002
    horizon_days: int = Field(1500, ge=1, le=10_000, description="days of the potential-growth tables, at "
                              "least the entry age; 10000 d (27 years) is beyond any animal's life")
    diet_program: tuple[DietPhaseCfg, ...] = ()

    @field_validator("breed")
    @classmethod
    def _known_breed(cls, v: str) -> str:
        if v.lower().replace("-", "_").replace(" ", "_") not in BREED_IDS:
            raise ValueError(f"unknown breed; choose one of {', '.join(sorted(BREED_IDS))}")
        return v

    @field_validator("pre_grow")
    @classmethod
    def _grown_to_entry(cls, v: PreGrowCfg | None, info: ValidationInfo) -> PreGrowCfg | None:
        if v is None:
            return v
        age = info.data.get("entry_age_d")
        if age is not None and v.entry_age_d >= age:
            raise ValueError(f"purchase age {v.entry_age_d} d must be before the entry age entry_age_d = {age} d")
        if info.data.get("entry_bw_kg") is not None:
            raise ValueError("entry_bw_kg must be null with pre_grow (the entry weight is the grown one)")
        return v

    @field_validator("slaughter_kg")
    @classmethod
    def _above_entry(cls, v: float | None, info: ValidationInfo) -> float | None:
        entry = info.data.get("entry_bw_kg")
        if v is not None and entry is not None and v <= entry:
            raise ValueError(f"slaughter weight must be above the entry weight entry_bw_kg = {entry} kg")
        return v

    @field_validator("batches")
    @classmethod
    def _batches_sell(cls, v: str, info: ValidationInfo) -> str:
        if v == "all_in_all_out" and info.data.get("slaughter_kg") is None:
            raise ValueError("all_in_all_out batches need a slaughter weight slaughter_kg")
        return v

    @field_validator("horizon_days")
    @classmethod
    def _covers_entry(cls, v: int, info: ValidationInfo) -> int:
        age = info.data.get("entry_age_d")
        if age is not None and v < age:
            raise ValueError(f"horizon must cover the entry age entry_age_d = {age} d")
        return v

    @field_validator("corrections")
    @classmethod
    def _known_corr(cls, v):
        bad = [c for c in v if c not in CORRECTIONS]
        if bad:
            raise ValueError(f"unknown corrections {bad}; known: {list(CORRECTIONS)}")
        return tuple(v)

    @field_validator("tnz")
    @classmethod
    def _tnz(cls, v):
        if v not in ("per_animal", "herd_mean", "off"):
            raise ValueError("tnz must be per_animal, herd_mean or off")
        return v

    def pressure_pa(self) -> float:
        if "Q4" not in self.corrections:
            return C.P_SEA_PA
        return self.site_pressure_pa or float(site_pressure_pa(self.altitude_m))

    def thermo_options(self) -> ThermoOptions:
        """The thermoregulation switches of the configured corrections."""
        c = set(self.corrections)
        heat = "holstein_heat_release" in c
        return ThermoOptions(pressure_pa=self.pressure_pa(), humidity_ratio_quotient="Q5" in c,
                             clip_rh="Q3" in c, solver=self.thermo_solver,
                             grashof_kinematic="Q27" in c, exhaled_air_bounded="exhaled_air" in c,
                             skin_boundary_layer="skin_boundary_layer" in c,
                             mixed_convection="continuous_uct" in c,
                             sweat_factor=HOLSTEIN_SWEAT_FACTOR if heat else 1.0,
                             pant_level=HOLSTEIN_PANT_LEVEL if heat else C.RESPDUR,
                             tissue_ref_kg=TISSUE_REF_KG if "tissue_size" in c else None,
                             holstein_sweat="holstein_sweating" in c)

    def loop_options(self) -> LoopOptions:
        """The integration-loop switches of the configured corrections."""
        c = set(self.corrections)
        bull = "bull_maintenance" in c and self.sex == "male"
        maint = BULL_MAINT_FACTOR if bull else 1.0
        lib = library(self.breed, self.sex)
        if "nasem_maintenance" in c:
            breed = energy.NASEM_HOLSTEIN_NEM if lib.breed == "holstein" else 1.0
            maint = energy.nasem_maint_factor(breed, energy.NASEM_BULL_NEM if bull else 1.0) / lib[18]
        return LoopOptions(neresp_double_division="Q12" not in c,
                           redmaint_accumulate="Q18" in c, q17_cp_bug="Q17" not in c,
                           q15_fix="Q15" in c, q16_fix="Q16" in c, q19_fix="Q19" in c,
                           milk_end_d=self.milk_end_d,
                           maint_factor=maint,
                           nrc_km="nrc_km" in c, cold_intake="cold_intake" in c,
                           calf_lct="calf_lct" in c, tissue_cap="tissue_cap" in c)

    def library(self):
        """The breed library, with the Holstein bull potential of ``holstein_potential``."""
        lib = library(self.breed, self.sex)
        if "holstein_potential" in self.corrections and lib.library_id == 60:
            lib = lib.with_values(**HOLSTEIN_BULL_POTENTIAL)
        if "holstein_coat" in self.corrections and lib.breed == "holstein":
            lib = lib.with_values(coat_length_m=HOLSTEIN_COAT_M)
        return lib

    def program(self) -> DietProgram:
        if not self.diet_program:
            raise ValueError("herd config has no diet_program")
        return DietProgram(tuple((p.name, p.diet(), p.from_age_d, p.from_bw_kg)
                                 for p in self.diet_program))


#: the default barn diet program (same as config/herd_default.yaml; a test keeps them equal)
DEFAULT_DIET_PROGRAM = (
    {"name": "starter", "from_age_d": 1, "slots": [
        {"feed": "CONCENTRATE", "q_kg": 20, "fr": 0.90}, {"feed": "HAY", "q_kg": 20, "fr": 0.10}]},
    {"name": "grower", "from_age_d": 91, "slots": [
        {"feed": "GROWER_CONC", "blend": {"CONCENTRATE": 0.7, "BARLEY": 0.3}, "q_kg": 20, "fr": 0.60},
        {"feed": "GROWER_FORAGE", "blend": {"MAIZESILAGE": 0.6, "HAY": 0.4}, "q_kg": 20, "fr": 0.40}]},
    {"name": "finisher", "from_age_d": 91, "from_bw_kg": 350, "slots": [
        {"feed": "FINISH_CONC", "blend": {"BARLEY": 0.55, "CONCENTRATE": 0.30, "MAIZE": 0.15},
             "q_kg": 20, "fr": 0.75},
        {"feed": "MAIZESILAGE", "q_kg": 20, "fr": 0.25}]},
)


def default_herd_config(**changes) -> HerdConfig:
    """The default Holstein bull herd (the values of config/herd_default.yaml), with changes."""
    return HerdConfig(**{"diet_program": DEFAULT_DIET_PROGRAM, **changes})


class HerdConfigError(ValueError):
    """A herd config cannot be used: one line per bad field (file, field, value, allowed range)."""


def herd_fields(path: str | Path) -> dict:
    """The herd mapping of a herd config YAML (its 'herd' key, or the whole file) as written,
    after checking it is a valid :class:`HerdConfig`; :class:`HerdConfigError` naming the file,
    the field, the value and the allowed range (models.yamlio.YamlConfigError for the file)."""
    doc = read_mapping(path, "herd config")
    prefix = ("herd",) if "herd" in doc.data else ()
    data = doc.data.get("herd", doc.data) if prefix else doc.data
    if not isinstance(data, dict):
        raise HerdConfigError(doc.error(prefix, f"must be a mapping of herd fields, got {type(data).__name__}"))
    try:
        HerdConfig(**data)
    except ValidationError as e:
        raise HerdConfigError("\n".join(validation_lines(e, doc, prefix, HerdConfig))) from None
    except ValueError as e:     # a diet slot's unknown feed (SlotCfg.model_post_init)
        raise HerdConfigError(doc.error(prefix + ("diet_program",), str(e))) from None
    return data


def validate_herd(cfg: HerdConfig, source: str = "herd") -> HerdConfig:
    """``cfg`` validated again (a ``model_copy(update=...)`` skips the checks), for changes
    made on top of a loaded config; :class:`HerdConfigError` naming ``source`` and the field."""
    try:
        return HerdConfig.model_validate(cfg.model_dump())
    except ValidationError as e:
        raise HerdConfigError("\n".join(validation_lines(e, source, (), HerdConfig))) from None


def load_herd_config(path: str | Path) -> HerdConfig:
    """Read a herd config YAML (e.g. config/herd_default.yaml); errors as :func:`herd_fields`."""
    return HerdConfig(**herd_fields(path))


#: a slaughter weight above this (kg) in a stored checkpoint means "no slaughter" (None)
_NO_SLAUGHTER_KG = 1.0e5


@dataclass(frozen=True)
class HerdState:
    """State of the herd at the start of a day: per-slot arrays (n,) plus the parameters.

    ``s``: tissues b, m, imf, mf, nc (kg), lipnc, protnc (kg), engrhigh (MJ d-1), age (d);
    ``cum_dmi_kg``, ``batch`` (restock count per slot), ``day`` (days simulated), ``hp``
    (HerdParams of the animals in the slots), ``cfg``, ``seed``. Use ``to_dict``/``from_dict``
    for JSON-able checkpoints.
    """

    s: dict
    cum_dmi_kg: np.ndarray
    batch: np.ndarray
    day: int
    hp: HerdParams
    cfg: HerdConfig
    seed: int
    warm: dict = field(default_factory=dict)   # solver start values (yesterday's HRmax/HRmin/LCT/UCT)
    in_barn: np.ndarray | None = None           # False for slots emptied with restock=False
    day_on_feed: int = 0                        # days the current batch has been fed (all_in_all_out)
    gap_left: int = 0                           # empty days left before the next batch (all_in_all_out)

    @property
    def n_head(self) -> int:
        return self.hp.n

    @property
    def bw_kg(self) -> np.ndarray:
        return (self.s["b"] + self.s["m"] + self.s["imf"] + self.s["mf"] + self.s["nc"]) / 0.9

    def to_dict(self) -> dict:
        """JSON-able checkpoint (floats as lists; parameters rebuilt from cfg, seed and batch)."""
        return {"s": {k: v.tolist() for k, v in self.s.items()},
                    "cum_dmi_kg": self.cum_dmi_kg.tolist(), "batch": self.batch.tolist(),
                    "day": self.day, "seed": self.seed, "cfg": self.cfg.model_dump(mode="json"),
                    "warm": {k: np.asarray(v).tolist() for k, v in self.warm.items()},
                    "in_barn": None if self.in_barn is None else self.in_barn.tolist(),
                    "day_on_feed": self.day_on_feed, "gap_left": self.gap_left}

    @classmethod
    def from_dict(cls, d: dict) -> HerdState:
        c = dict(d["cfg"])
        if (c.get("slaughter_kg") or 0) > _NO_SLAUGHTER_KG:   # checkpoints that wrote 'no slaughter' as 1e6 kg
            c["slaughter_kg"] = None
        cfg = HerdConfig(**c)
        batch = np.asarray(d["batch"], dtype=int)
        hp = _params_for(cfg, len(batch), d["seed"], batch)
        s = {k: np.asarray(v, dtype=int if k == "age" else float) for k, v in d["s"].items()}
        warm = {k: np.asarray(v, float) for k, v in d.get("warm", {}).items()}
        ib = d.get("in_barn")
        return cls(s, np.asarray(d["cum_dmi_kg"], float), batch, int(d["day"]), hp, cfg,
                   int(d["seed"]), warm, None if ib is None else np.asarray(ib, dtype=bool),
                   int(d.get("day_on_feed", 0)), int(d.get("gap_left", 0)))


@dataclass(frozen=True)
class DayOutputs:
    """One day of the herd: ``animals`` (dict of (n,) arrays, per slot) and ``herd`` (dict of
    floats: totals and means over the animals in the barn)."""

    animals: dict
    herd: dict


def _params_for(cfg: HerdConfig, n: int, seed: int, batch: np.ndarray, slots=None) -> HerdParams:
    """Parameters of each slot's current animal: variation seeded by (seed, slot, batch).

    ``slots``: compute only these slot indices (restocking); default all ``n`` slots.
    """
    slots = np.arange(n) if slots is None else np.asarray(slots)
    n = len(slots)
    lib = cfg.library()
    var = Variation(cfg.birth_weight_cv, cfg.potential_cv)
    kw = {"thermo": cfg.thermo_options(), "loop": cfg.loop_options(), "q11_fix": "Q11" in cfg.corrections,
              "need_milk_c": False}
    if not (var.birth_weight_cv or var.potential_cv):
        return make_herd_params(lib, n, cfg.horizon_days, seed, var, **kw)
    # one seeded draw per (slot, batch): reproducible independent of restock order
    z = np.array([np.clip(np.random.default_rng([seed, int(i), int(batch[i])]).standard_normal(2),
                          -3, 3) for i in slots])
    base = make_herd_params(lib, n, 1, seed, Variation(), **kw)
    p = dict(base.p)
    fb = 1.0 + var.birth_weight_cv * z[:, 0]
    fp = 1.0 + var.potential_cv * z[:, 1]
    e_frac = p["e"] / p["wad"]
    p["w0"] = p["w0"] * fb
    p["bw0g"] = p["bw0g"] * fb
    p["wad"] = p["wad"] * fp
    p["e"] = p["wad"] * e_frac
    p["maxw"] = p["wad"] + p["e"]
    if np.isnan(p["cm"]).any():
        raise ValueError(f"breed {cfg.breed!r} lacks lactation C (element 27); barn mode needs it "
                         "for the calf milk unless entry is after milk_end_d")
    from .herd import _POT_KEYS
    from .potential import potential_path
    pot = potential_path({k: p[k] for k in _POT_KEYS}, cfg.horizon_days, q11_fix=kw["q11_fix"])
    return HerdParams(p, pot, cfg.horizon_days, kw["thermo"], kw["loop"], kw["q11_fix"])


def indoor_day_arrays(indoor_day: dict, n: int) -> dict:
    """Validate one indoor day (dict of scalars or (n,) arrays) into the model's weather inputs.

    Keys: ``t_mean_c`` (or ``t_min_c`` and ``t_max_c``), ``vp_kpa`` or ``rh_pct``,
    ``air_speed_ms``. Radiation and rain are zero indoors (closed barn).
    """
    def get(k):
        v = np.asarray(indoor_day[k], float)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"indoor day: field {k} is not finite ({indoor_day[k]!r})")
        return v
    if "t_mean_c" in indoor_day:
        t = get("t_mean_c")
    elif "t_min_c" in indoor_day and "t_max_c" in indoor_day:
        t = (get("t_min_c") + get("t_max_c")) / 2.0
    else:
        raise ValueError("indoor day needs t_mean_c (or t_min_c and t_max_c)")
    if "vp_kpa" in indoor_day:
        vp = get("vp_kpa")
    elif "rh_pct" in indoor_day:
        rh = get("rh_pct")
        if np.any((rh < 0) | (rh > 100)):
            raise ValueError(f"indoor day: field rh_pct outside 0..100 ({indoor_day['rh_pct']!r})")
        vp = rh / 100.0 * 0.61078 * 10 ** (7.5 * t / (t + 237.3))
    else:
        raise ValueError("indoor day needs vp_kpa or rh_pct")
    if "air_speed_ms" not in indoor_day:
        raise ValueError("indoor day needs air_speed_ms (air speed at the animals)")
    v = get("air_speed_ms")
    if np.any(v < 0):
        raise ValueError("indoor day: air_speed_ms must be >= 0")
    return {"tair": t, "vpr": vp, "wind": np.minimum(v, C.WINDMAX), "rad": 0.0, "rain": 0.0, "okta": 0.0,
                "aha": 0.0}


def _sensible_fraction(t_c, split):
    """CIGR 2002 sensible-heat fraction for cattle at the actual indoor temperature.

    animal level: 0.8 - 1.85e-7 (t + 10)^4; house level: 0.8 - 0.38e-3 t^2 (t >= 0); in [0, 0.8].
    """
    t = np.asarray(t_c, float)
    if split == "house":
        f = 0.8 - 0.38e-3 * np.maximum(t, 0.0) ** 2
    else:
        f = 0.8 - 1.85e-7 * np.maximum(t + 10.0, 0.0) ** 4
    return np.clip(f, 0.0, 0.8)


#: priority rule for one label per day (a project decision, not the original's; docs)
LABEL_PRIORITY = ("heat_stress", "cold_thermogenesis", "digestion_capacity",
                  "protein_deficiency", "energy_deficiency", "genotype")


class BarnGrowthModel:
    """Barn-mode herd growth model: ``init`` -> ``step_day`` per day, or ``run`` for a horizon."""

    @staticmethod
    def init(herd_cfg: HerdConfig, n_head: int | None = None, seed: int = 0) -> HerdState:
        """A herd of ``n_head`` animals (default cfg.n_head) entering at cfg.entry_age_d: at
        cfg.entry_bw_kg by the mid-life initialisation, or with cfg.pre_grow grown from its
        purchase (:func:`_pre_grown`)."""
        n = herd_cfg.n_head if n_head is None else int(n_head)
        if n < 1:
            raise ValueError("n_head must be >= 1")
        herd_cfg.program()
        if herd_cfg.pre_grow is not None:
            return _pre_grown(herd_cfg, n, seed)
        batch = np.zeros(n, dtype=int)
        hp = _params_for(herd_cfg, n, seed, batch)
        bw = herd_cfg.entry_bw_kg
        s = initial_state(hp, herd_cfg.entry_age_d, bw)
        return HerdState(s, np.zeros(n), batch, 0, hp, herd_cfg, seed)

    @staticmethod
    def step_day(state: HerdState, indoor_day: dict) -> tuple[HerdState, DayOutputs]:
        """Advance every animal one day under the day's indoor climate (dict, see
        ``indoor_day_arrays``). ``continuous``: animals reaching cfg.slaughter_kg leave at the end
        of the day and, with cfg.restock, their slot gets a new calf the next day;
        ``all_in_all_out``: :func:`_pen_day`."""
        if state.cfg.batches == "all_in_all_out":
            return _pen_day(state, indoor_day)
        return BarnGrowthModel._animals_day(state, indoor_day)

    @staticmethod
    def _animals_day(state: HerdState, indoor_day: dict) -> tuple[HerdState, DayOutputs]:
        """One day of every animal in its slot: growth, per-animal slaughter (``continuous``),
        death, restock of the slots that left (``continuous`` with cfg.restock)."""
        cfg = state.cfg
        hp = state.hp
        n = hp.n
        wx = indoor_day_arrays(indoor_day, n)
        w = state.warm
        t_in = wx["tair"]
        lib = {k: hp.p[k] for k in ("reflc", "lc", "af", "cbsmax", "rbcsf", "sa", "sb", "sc")}
        bw0 = state.bw_kg
        hp_state = hp                      # the day's pressure must not persist in the state
        if "Q4" in cfg.corrections and "pressure_kpa" in indoor_day:
            p_day = float(indoor_day["pressure_kpa"]) * 1000.0
            if not 50e3 < p_day < 110e3:
                raise ValueError(f"indoor day: field pressure_kpa implausible ({p_day / 1000})")
            hp = replace(hp, thermo=replace(hp.thermo, pressure_pa=p_day))
        limits = None
        if cfg.hourly_thermo and "t_hourly_c" in indoor_day:
            limits = _hourly_limits(indoor_day, bw0, lib, hp.thermo, w)
        guess = (w["hrmax"], w["hrmin"]) if "hrmax" in w else None
        new, o = herd_day(hp, state.s, wx, 0, cfg.program(), guess, limits)
        hp_w = o["hp_total_mj_d"] * 1e6 / 86400.0
        fs = _sensible_fraction(t_in, cfg.heat_split)
        sens = hp_w * fs
        lat = hp_w - sens
        kA = o["area_m2"] * 0.0864
        heat = _thermal_heat(o, cfg, t_in, bw0)
        lct, uct, w_tnz = _thermoneutral_zone(cfg, o, heat, kA, bw0, wx, lib, hp.thermo, w)
        cold_th = (o["coldx_mj_d"] > 0) | (heat["calf_cold_mj_d"] > 0)
        fl = {FLAG_NAMES[k]: o[k].astype(bool) for k in FLAG_NAMES}
        fl["cold_thermogenesis"] = cold_th
        label = np.full(n, "none", dtype=object)
        for name in reversed(LABEL_PRIORITY):
            label = np.where(fl[name], name, label)
        died = new["mf"] < 0           # the original's death rule (misc fat used up; spec 10.4)
        per_animal = cfg.slaughter_kg is not None and cfg.batches == "continuous"
        slaughter = ((o["bw_end_kg"] > cfg.slaughter_kg) if per_animal else np.zeros(n, bool)) & ~died
        beef_now = o["beef_end_kg"] if "Q20" in cfg.corrections else o["beef_start_kg"]
        beef = np.where(slaughter, beef_now, 0.0)
        restock = cfg.restock and cfg.batches == "continuous"
        leave = slaughter | died
        dmi = o["dmi_kg"]
        animals = dict(
            age_d=o["age_d"], bw_start_kg=o["bw_start_kg"], bw_kg=o["bw_end_kg"], adg_kg=o["adg_kg"],
            dmi_kg=dmi, fe_kg_kg=np.where(dmi > 0, o["adg_kg"] / np.where(dmi > 0, dmi, 1), np.nan),
            hp_total_mj_d=o["hp_total_mj_d"], hp_total_w=hp_w, hp_sensible_w=sens,
            hp_latent_w=lat, moisture_g_h=lat / LATENT_WH_PER_G,
            co2_mol_h=hp_w / 1000.0 * CO2_MOL_H_PER_HPU,
            co2_kg_d=hp_w / 1000.0 * CO2_MOL_H_PER_HPU * M_CO2_KG_MOL * 24.0,
            me_intake_mj_d=o["me_intake_mj_d"], milk_ne_mj_d=o["milk_ne_mj_d"],
            hr_max_wm2=o["hr_max_wm2"], hr_min_wm2=o["hr_min_wm2"], area_m2=o["area_m2"],
            hp_total_wm2=o["hp_total_mj_d"] / kA, lct_c=lct, uct_c=uct,
            redhp_mj_d=o["redhp_mj_d"], coldx_mj_d=o["coldx_mj_d"], fillgit=o["fillgit"],
            thermo_heat_w=heat["thermo_heat_mj_d"] * 1e6 / 86400.0,
            prot_bal_g=o["prot_bal_g"], reps=o["reps"], limiting=label, slaughtered=slaughter,
            **{k: o[k] for k in GAS_INPUTS},
            died=died,
            beef_kg=beef, beef_if_sold_kg=beef_now, batch=state.batch.copy(), **{f"lim_{k}": v for k, v in fl.items()})
        cum = state.cum_dmi_kg + dmi
        batch = state.batch
        hp = hp_state
        s_next = new
        if leave.any():
            cum = np.where(leave, 0.0, cum)
            if restock:
                batch = batch + leave.astype(int)
                s_next, hp = _restock_slots(cfg, state.seed, new, hp, batch, np.flatnonzero(leave))
        start_in = np.ones(n, dtype=bool) if state.in_barn is None else state.in_barn
        leave = leave & start_in
        animals["slaughtered"] = animals["slaughtered"] & start_in
        animals["died"] = animals["died"] & start_in
        animals["beef_kg"] = np.where(start_in, animals["beef_kg"], 0.0)
        in_barn = start_in.copy()
        if leave.any() and not restock:
            in_barn &= ~leave
        if not in_barn.all():        # emptied slots: state frozen, outputs blanked
            out_ = ~in_barn
            s_next = {k: np.where(out_, state.s[k], v) for k, v in s_next.items()}
            gone = ~start_in
            for k, v in animals.items():
                if k in ("batch", "slaughtered", "died"):
                    continue
                if v.dtype == object:
                    animals[k] = np.where(gone, "empty", v)
                elif v.dtype.kind == "f":
                    animals[k] = np.where(gone, np.nan, v)
        animals["in_barn"] = start_in.copy()
        herd = _herd_summary({k: v[start_in] for k, v in animals.items()}, t_in)
        if leave.any() and "hp_tn_wm2" in w_tnz:     # a new calf has no thermoneutral memory
            w_tnz["hp_tn_wm2"] = np.where(leave, np.nan, w_tnz["hp_tn_wm2"])
        warm = dict(hrmax=o["hr_max_wm2"], hrmin=o["hr_min_wm2"], lct=lct, uct=uct, **w_tnz)
        if limits is not None:
            warm["hourly_max"], warm["hourly_min"] = limits[2], limits[3]
        return HerdState(s_next, cum, batch, state.day + 1, hp, cfg, state.seed, warm,
                         None if in_barn.all() else in_barn, state.day_on_feed,
                         state.gap_left), DayOutputs(animals, herd)

    @staticmethod
    def run(herd_cfg: HerdConfig, indoor: pd.DataFrame, n_head: int | None = None, seed: int = 0,
            keep_animals: bool = False):
        """Run the whole horizon of ``indoor`` (one row per day, columns as ``indoor_day_arrays``).

        Returns (herd_daily DataFrame, per-animal dict of (days, n) arrays or None).
        """
        state = BarnGrowthModel.init(herd_cfg, n_head, seed)
        cols = [c for c in ("t_mean_c", "t_min_c", "t_max_c", "vp_kpa", "rh_pct", "air_speed_ms")
                if c in indoor.columns]
        recs = indoor[cols].to_dict("list")
        rows, keep = [], {}
        for i in range(len(indoor)):
            try:
                state, out = BarnGrowthModel.step_day(state, {k: recs[k][i] for k in cols})
            except ValueError as e:
                raise ValueError(f"indoor climate row {i + 1}: {e}") from e
            rows.append(dict(day=i + 1, **out.herd))
            if keep_animals:
                for k, v in out.animals.items():
                    keep.setdefault(k, []).append(v)
        animals = {k: np.stack(v) for k, v in keep.items()} if keep_animals else None
        return pd.DataFrame(rows), animals


def _pre_grown(cfg: HerdConfig, n: int, seed: int) -> HerdState:
    """The herd of ``cfg`` at the start of day of life cfg.entry_age_d, grown day by day by
    :meth:`BarnGrowthModel.step_day` from its purchase (cfg.pre_grow: age, weight) under the
    pre-grow climate, with the herd's own variation and seed, no sale and no TNZ (which does not
    change growth). It keeps the grown tissues, pools, ENGRHIGH, parameters and solver start
    values; its feed counters start at entry (cumulative DMI 0, day 0, day on feed 0), as for a
    herd bought that day, so the entry counts as the purchase."""
    pg = cfg.pre_grow
    young = cfg.model_copy(update={"entry_age_d": pg.entry_age_d, "entry_bw_kg": pg.entry_bw_kg,
                                   "pre_grow": None, "slaughter_kg": None, "batches": "continuous",
                                   "tnz": "off", "hourly_thermo": False})
    state = BarnGrowthModel.init(young, n, seed)
    day = pg.indoor_day()
    for _ in range(cfg.entry_age_d - pg.entry_age_d):
        state, _ = BarnGrowthModel.step_day(state, day)
    return HerdState(state.s, np.zeros(n), state.batch, 0, state.hp, cfg, seed, state.warm, state.in_barn)


def pen_batch_no(state: HerdState) -> int:
    """The pen's batch number (1 for the herd at entry, +1 at each restock of the whole pen)."""
    return int(state.batch.max()) + 1


def heads_present(state: HerdState) -> int:
    """Animals in the barn at the start of the next day (0 for an empty pen)."""
    return state.n_head if state.in_barn is None else int(state.in_barn.sum())


def arrivals(state: HerdState) -> tuple[int, float]:
    """(heads, kg live weight) of the animals bought for the next day: in the barn at the entry
    age, i.e. before their first day in it (the herd at entry, a restocked pen or, ``continuous``,
    the slots restocked after a slaughter or death). A calf entering at birth drinks milk for days
    before it eats any dry matter: not eating yet does not make it bought again."""
    new = np.asarray(state.s["age"]) == state.cfg.entry_age_d
    if state.in_barn is not None:
        new = new & state.in_barn
    return int(new.sum()), float(state.bw_kg[new].sum())


def _restock_slots(cfg: HerdConfig, seed: int, s: dict, hp: HerdParams, batch: np.ndarray,
                   idx: np.ndarray) -> tuple[dict, HerdParams]:
    """(state, parameters) with the slots ``idx`` holding new animals at cfg.entry_age_d and
    cfg.entry_bw_kg, each with the variation seeded by (seed, slot, batch)."""
    hp_new = _params_for(cfg, len(batch), seed, batch, idx)
    fresh = initial_state(hp_new, cfg.entry_age_d, cfg.entry_bw_kg)
    s_next = {k: v.copy() for k, v in s.items()}
    for k, v in s_next.items():
        v[idx] = fresh[k]
    pmix = {k: v.copy() for k, v in hp.p.items()}
    potmix = {k: v.copy() for k, v in hp.pot.items()}
    for k, v in pmix.items():
        v[idx] = hp_new.p[k]
    for k, v in potmix.items():
        v[idx] = hp_new.pot[k]
    return s_next, replace(hp, p=pmix, pot=potmix)


def restock_pen(state: HerdState) -> HerdState:
    """Every slot restocked (the slot restock of ``continuous``, all slots at once): the next
    batch, its own seeded variation, no solver memory, day on feed 0."""
    n = state.n_head
    batch = state.batch + 1
    s, hp = _restock_slots(state.cfg, state.seed, state.s, state.hp, batch, np.arange(n))
    return replace(state, s=s, cum_dmi_kg=np.zeros(n), batch=batch, hp=hp, warm={}, in_barn=None,
                   day_on_feed=0, gap_left=0)


def _pen_day(state: HerdState, indoor_day: dict) -> tuple[HerdState, DayOutputs]:
    """One day of an all-in/all-out pen. Occupied: the animals grow (no per-animal slaughter; a
    dead animal's slot stays empty); on the first day the batch's mean end-of-day weight reaches
    cfg.slaughter_kg every animal present is sold, the pen is empty the next cfg.gap_d days
    (cleaning: no animals, no heat, CO2 or moisture) and restocked after the last of them.
    The herd record gains ``batch``, ``day_on_feed`` (0 on empty days), ``event`` ("sale",
    "cleaning" or "") and ``kg_sold`` (live weight at the end of the sale day)."""
    cfg = state.cfg
    batch_no = pen_batch_no(state)
    nxt, out = BarnGrowthModel._animals_day(state, indoor_day)
    animals, herd = out.animals, out.herd
    if state.gap_left > 0:
        nxt = replace(nxt, gap_left=state.gap_left - 1)
        if nxt.gap_left == 0:
            nxt = restock_pen(nxt)
        return nxt, DayOutputs(animals, {**herd, "batch": batch_no, "day_on_feed": 0, "event": "cleaning"})
    dof = state.day_on_feed + 1
    nxt = replace(nxt, day_on_feed=dof)
    event = ""
    if herd["n_head"] > 0 and herd["bw_mean_kg"] >= cfg.slaughter_kg:
        event = "sale"
        present = animals["in_barn"] & ~animals["died"]
        animals = {**animals, "slaughtered": present,
                   "beef_kg": np.where(present, animals["beef_if_sold_kg"], 0.0)}
        inside = animals["in_barn"]
        herd = _herd_summary({k: v[inside] for k, v in animals.items()}, herd["t_in_c"])
        nxt = replace(nxt, in_barn=np.zeros(state.n_head, bool), gap_left=cfg.gap_d)
        if cfg.gap_d == 0:
            nxt = restock_pen(nxt)
    return nxt, DayOutputs(animals, {**herd, "batch": batch_no, "day_on_feed": dof, "event": event})


def _thermoneutral_zone(cfg: HerdConfig, o: dict, heat: dict, kA, bw0, wx: dict, lib: dict,
                        thermo: ThermoOptions, w: dict):
    """(LCT, UCT, warm-start entries) of the day, degC per animal.

    LCT: HRmin(T) = the heat production without extra cold thermogenesis (NASEM 2021 calf LCT as
    a floor with ``calf_lct``). UCT: HRmax(T) = the heat production without heat-stress cuts;
    with ``continuous_uct``, on heat-limited days (heat production at HRmax, or growth or
    maintenance cut for heat: REDHP or REDMAINT < 0) the thermoneutral heat production of the
    last day that was not (``hp_tn_wm2``, W m-2) is used,
    since a capped day's own heat production only returns the day's temperature.
    """
    n = bw0.size
    if cfg.tnz == "off":
        return np.full(n, np.nan), np.full(n, np.nan), {}
    hp_lct = heat["hp_lct_mj_d"] / kA
    hp_uct = heat["hp_uct_mj_d"] / kA
    extra = {}
    if "continuous_uct" in cfg.corrections:
        capped = (((o["hp_total_mj_d"] + C.DIFFEN_TOL) / kA >= o["hr_max_wm2"] - HEAT_CAP_TOL_WM2)
                  | (o["redmaint_mj_d"] < 0) | (o["redhp_mj_d"] < 0))
        mem = w.get("hp_tn_wm2", np.full(n, np.nan))
        mem = mem if np.shape(mem) == (n,) else np.full(n, np.nan)
        hp_uct = np.where(capped & np.isfinite(mem), np.maximum(hp_uct, mem), hp_uct)
        extra["hp_tn_wm2"] = np.where(capped, mem, hp_uct)
    hp0 = np.stack([hp_lct, hp_uct])
    tm = float(np.mean(wx["tair"]))
    if cfg.tnz == "per_animal":
        lct, uct, slope = critical_temperatures(
            hp0, bw0, wx["vpr"], wx["wind"], lib, thermo,
            t_start_c=(w.get("lct", tm), w.get("uct", tm)), slope0=w.get("tnz_slope", 6.0))
    else:
        lib = {k: np.array([np.mean(v)]) for k, v in lib.items()}
        start = (float(np.mean(w["lct"])), float(np.mean(w["uct"]))) if "lct" in w else (tm, tm)
        sl = w["tnz_slope"][:, :1] if "tnz_slope" in w and np.ndim(w["tnz_slope"]) == 2 else 6.0
        lct, uct, slope = critical_temperatures(np.nanmean(hp0, axis=1, keepdims=True),
                                                np.array([bw0.mean()]), np.mean(wx["vpr"]),
                                                np.mean(wx["wind"]), lib, thermo,
                                                t_start_c=start, slope0=sl)
        lct, uct = np.full(n, lct[0]), np.full(n, uct[0])
    if "calf_lct" in cfg.corrections:
        lct = np.where(o["age_d"] <= cfg.milk_end_d,
                       np.maximum(lct, energy.calf_lct_c(o["age_d"])), lct)
    return lct, uct, {"tnz_slope": np.clip(slope, 0.5, 50.0), **extra}


def _thermal_heat(o: dict, cfg: HerdConfig, t_in, bw0) -> dict:
    """The day's thermoregulatory heat terms, MJ d-1 per animal.

    ``thermo_heat_mj_d``: heat spent on thermoregulation (cold thermogenesis COLDX, the barn-mode
    cold terms with their heat increment, panting NE with its heat increment); ``hp_lct_mj_d``:
    heat production without the cold terms; ``hp_uct_mj_d``: without the cold terms and, with
    ``continuous_uct``, with the growth heat and maintenance that heat stress cut added back;
    ``calf_cold_mj_d``: the NASEM calf cold thermogenesis (NE).
    """
    hf = o["hif"] / (1.0 - o["hif"])
    x_heat = o["thermo_ne_mj_d"] * (1.0 + hf)
    pant = o["panting_ne_mj_d"] * ((1.0 + hf) if "Q12" in cfg.corrections else hf / 1000.0)
    hp_lct = o["hp_total_mj_d"] - o["coldx_mj_d"] / C.DISSEFF - x_heat
    hp_uct = hp_lct
    if "continuous_uct" in cfg.corrections:
        eg = o["ne_growth_actual_mj_d"]
        growth_heat = np.where(eg > 0, o["heat_growth_mj_d"] / np.where(eg > 0, eg, 1.0), 0.3) + hf
        hp_uct = hp_lct - o["redmaint_mj_d"] - np.minimum(o["redhp_mj_d"], 0.0) * growth_heat
    calf = (energy.calf_cold_kj(t_in, o["age_d"], bw0, cfg.milk_end_d) / 1000.0
            if "calf_lct" in cfg.corrections else np.zeros_like(hp_lct))
    return {"thermo_heat_mj_d": x_heat + o["coldx_mj_d"] / C.DISSEFF + pant,
            "hp_lct_mj_d": hp_lct, "hp_uct_mj_d": hp_uct, "calf_cold_mj_d": calf}


def _hourly_limits(indoor_day: dict, bw, lib, thermo, w):
    """Daily HRmax/HRmin as the mean of the hourly (or per-step) limits (optional extension of
    spec 2.4: afternoon heat peaks count). Keys: t_hourly_c (k values), vp_hourly_kpa or
    rh_hourly_pct (else the daily vapour pressure), air_speed_hourly_ms (else the daily one)."""
    t = np.asarray(indoor_day["t_hourly_c"], float)
    if t.ndim != 1 or t.size == 0 or not np.isfinite(t).all():
        raise ValueError("indoor day: field t_hourly_c must be a finite 1-d sequence")
    if "vp_hourly_kpa" in indoor_day:
        vp = np.asarray(indoor_day["vp_hourly_kpa"], float)
    elif "rh_hourly_pct" in indoor_day:
        vp = (np.clip(np.asarray(indoor_day["rh_hourly_pct"], float), 0, 100) / 100.0
              * 0.61078 * 10 ** (7.5 * t / (t + 237.3)))
    else:
        vp = np.full(t.shape, float(indoor_day_arrays(indoor_day, 1)["vpr"]))
    v = np.asarray(indoor_day.get("air_speed_hourly_ms", indoor_day["air_speed_ms"]), float)
    v = np.minimum(np.broadcast_to(v, t.shape), C.WINDMAX)
    guess = (w["hourly_max"], w["hourly_min"]) if "hourly_max" in w and \
        np.shape(w["hourly_max"]) == (t.size, np.size(bw)) else None
    from ._ops import ARRAY
    from .thermoregulation import _joint, _newton_joint, _prepare
    with np.errstate(all="ignore"):
        dd, _ = _prepare(bw, t[:, None], vp[:, None], v[:, None], 0.0, 0.0, 0.0, 0.0, 0, lib,
                         thermo, ARRAY)
        j = _joint(dd, np.array([True, False])[:, None, None])
        hp0 = np.empty((2, t.size, np.size(bw)))
        if guess is None:
            hp0[0], hp0[1] = C.HRMAX_START, C.HRMIN_START
        else:
            hp0[0], hp0[1] = guess
        sol = _newton_joint(j, hp0, thermo.newton_tol)
    return sol[0].mean(axis=0), sol[1].mean(axis=0), sol[0], sol[1]


#: per-animal daily outputs the gas layer sums over the herd (models.gas.reservoirs)
GAS_INPUTS = ("cp_intake_kg", "cp_digested_kg", "prot_retained_kg", "ge_intake_mj", "de_intake_mj")


def _herd_summary(a: dict, t_in) -> dict:
    n = len(a["bw_kg"])
    if n == 0:     # every slot emptied (restock=False)
        return {"t_in_c": float(np.mean(t_in)), "n_head": 0, "limiting": "empty",
                "n_slaughtered": 0, "n_died": 0, "kg_sold": 0.0, "beef_kg": 0.0, "hp_total_kw": 0.0,
                "hp_sensible_kw": 0.0, "hp_latent_kw": 0.0, "moisture_kg_h": 0.0,
                "co2_mol_h": 0.0, "co2_kg_d": 0.0, "dmi_total_kg": 0.0, "bw_total_kg": 0.0,
                **dict.fromkeys(GAS_INPUTS, 0.0),
                **{k: float("nan") for k in ("bw_mean_kg", "adg_mean_kg", "dmi_mean_kg",
                                            "fe_herd_kg_kg", "hp_mean_w_head", "lct_mean_c",
                                            "lct_max_c", "uct_mean_c", "uct_min_c")}}
    lab = a["limiting"]
    out = {
        "t_in_c": float(np.mean(t_in)), "n_head": n, "bw_mean_kg": float(a["bw_kg"].mean()),
        "bw_total_kg": float(a["bw_kg"].sum()), "adg_mean_kg": float(a["adg_kg"].mean()),
        "dmi_mean_kg": float(a["dmi_kg"].mean()), "dmi_total_kg": float(a["dmi_kg"].sum()),
        "fe_herd_kg_kg": float(a["adg_kg"].sum() / a["dmi_kg"].sum()) if a["dmi_kg"].sum() > 0
        else float("nan"),
        "hp_total_kw": float(a["hp_total_w"].sum() / 1000), "hp_sensible_kw": float(a["hp_sensible_w"].sum() / 1000),
        "hp_latent_kw": float(a["hp_latent_w"].sum() / 1000), "hp_mean_w_head": float(a["hp_total_w"].mean()),
        "moisture_kg_h": float(a["moisture_g_h"].sum() / 1000), "co2_mol_h": float(a["co2_mol_h"].sum()),
        "co2_kg_d": float(a["co2_kg_d"].sum()), "lct_mean_c": float(np.mean(a["lct_c"])),
        "lct_max_c": float(np.max(a["lct_c"])), "uct_mean_c": float(np.mean(a["uct_c"])),
        "uct_min_c": float(np.min(a["uct_c"])), "n_slaughtered": int(a["slaughtered"].sum()),
        "n_died": int(a["died"].sum()), "kg_sold": float(a["bw_kg"][a["slaughtered"]].sum()),
        "beef_kg": float(a["beef_kg"].sum()),
        **{k: float(np.nansum(a[k])) for k in GAS_INPUTS},
        "limiting": max(set(lab), key=lambda x: (np.sum(lab == x), -LABEL_PRIORITY.index(x)
                                             if x in LABEL_PRIORITY else 0)),
    }
    for k in ("heat_stress", "cold_stress", "cold_thermogenesis", "digestion_capacity",
              "energy_deficiency", "protein_deficiency", "genotype"):
        out[f"frac_{k}"] = float(np.mean(a[f"lim_{k}"]))
    return out
