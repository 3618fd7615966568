"""The manure reservoirs of the gas layer, advanced once a day from the growth model's herd.

Nitrogen: excreted N = intake N - retained N (the growth model's crude-protein intake and protein
deposition), urine N (excreted less the faeces' undigested protein N) reaching the floor as TAN
(urea hydrolyses within hours on fouled slats); faecal N as organic N into the pit. The floor's
TAN pool is stepped with the air (models.climate.gas_air); the pit holds TAN, organic N and
slurry water until it is emptied. Volatile solids from intake and digestibility drive the pit's
CH4; N2O from the N entering the pit (EF3). Every flow is kept, so the N balance of a run closes:
intake = retained + stored change + emitted NH3-N + N2O-N + exported (docs/gas.md).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from models.climate import gas_air as ga
from models.climate.constants import CO2_MOL_H_PER_HPU, HPU_W, S_PER_H
from models.gas import inventory as inv
from models.gas import nh3
from models.gas.constants import (
    CH4_OUTDOOR_PPM,
    M_CH4_KG_MOL,
    M_N2O_KG_MOL,
    M_N_KG_MOL,
    N2O_OUTDOOR_PPM,
    N2O_PER_N,
    N_PER_CP,
    NH3_OUTDOOR_PPM,
)

_S_PER_D = 86400.0
#: manure excreted, kg (wet) per kg live weight and day, and its total solids share: beef
#: cattle, ASAE D384.1 (1993), "Manure production and characteristics" (58 kg and 11.6 % per
#: 1000 kg live weight and day)
MANURE_KG_PER_KG_BW_D, MANURE_TS_FRAC = 0.058, 0.116


@dataclass(frozen=True)
class Excretion:
    """What the herd eats and excretes in a day (herd totals): N intake, retained and in faeces
    (kg N), manure water (kg), gross energy intake (MJ), digestibility (% of GE), animal CO2
    (mol/s, the day's mean) and heads."""

    n_intake_kg: float
    n_retained_kg: float
    n_faeces_kg: float
    water_kg: float
    ge_mj: float
    de_pct: float
    animal_co2_mol_s: float
    n_head: float

    @property
    def n_excreted_kg(self) -> float:
        """Excreted N, kg/d: intake less retention."""
        return self.n_intake_kg - self.n_retained_kg

    @property
    def n_urine_kg(self) -> float:
        """Urine N (as TAN on the floor), kg/d."""
        return max(self.n_excreted_kg - self.n_faeces_kg, 0.0)


NO_EXCRETION = Excretion(0.0, 0.0, 0.0, 0.0, 0.0, math.nan, 0.0, 0.0)
#: the herd summary fields excretion_from_herd reads
HERD_KEYS = ("n_head", "cp_intake_kg", "cp_digested_kg", "prot_retained_kg", "ge_intake_mj", "de_intake_mj",
             "bw_total_kg", "hp_total_kw")


def excretion_from_herd(herd: dict) -> Excretion:
    """The day's Excretion from a growth model's herd summary (models.growth barn mode: herd
    totals cp_intake_kg, cp_digested_kg, prot_retained_kg, ge_intake_mj, bw_total_kg,
    hp_total_kw, n_head); NO_EXCRETION for an empty pen or a growth model without these fields."""
    n = float(herd.get("n_head", 0) or 0)
    if n <= 0 or not all(k in herd for k in HERD_KEYS):
        return NO_EXCRETION
    cp, cp_dig = float(herd["cp_intake_kg"]), float(herd["cp_digested_kg"])
    ge = float(herd["ge_intake_mj"])
    de = 100.0 * float(herd["de_intake_mj"]) / ge if ge > 0 else math.nan
    water = MANURE_KG_PER_KG_BW_D * (1.0 - MANURE_TS_FRAC) * float(herd["bw_total_kg"])
    co2 = float(herd["hp_total_kw"]) * 1000.0 / HPU_W * CO2_MOL_H_PER_HPU / S_PER_H
    return Excretion(cp * N_PER_CP, float(herd["prot_retained_kg"]) * N_PER_CP, max(cp - cp_dig, 0.0) * N_PER_CP,
                     water, ge, de, co2, n)


@dataclass(frozen=True)
class Reservoirs:
    """The pit's contents (TAN and organic N, kg N; slurry water, m3; days since emptied) and
    the floor film's wetness (0 dry, 1 wet), with the run's N accounts (kg N): intake, retained,
    NH3-N and N2O-N emitted, exported with the slurry."""

    pit_tan_kg: float = 0.0
    pit_norg_kg: float = 0.0
    pit_water_m3: float = 0.0
    pit_age_d: int = 0
    floor_wet: float = 0.0
    n_intake_kg: float = 0.0
    n_retained_kg: float = 0.0
    nh3_n_kg: float = 0.0
    n2o_n_kg: float = 0.0
    exported_n_kg: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> Reservoirs:
        return cls(**{k: (int(v) if k == "pit_age_d" else float(v)) for k, v in d.items()})

    @property
    def pit_tan_kg_m3(self) -> float:
        """TAN concentration of the slurry, kg N/m3 (0 in an empty pit)."""
        return self.pit_tan_kg / self.pit_water_m3 if self.pit_water_m3 > 1e-6 else 0.0


@dataclass(frozen=True)
class GasDrivers:
    """One day's drivers of the gas layer: the kernel's vector (gas_air.GK_*), the manure CO2
    into the CO2 balance (mol/s) and the floor wetness that scales the wet-surface evaporation."""

    vector: np.ndarray
    co2_manure_mol_s: float
    wet_scale: float


def day_drivers(res: Reservoirs, exc: Excretion, gas, spec, t_manure_c: float) -> GasDrivers:
    """The gas layer's drivers of a day from the reservoirs at its start, the herd's excretion
    (the growth model's last day), the barn file's gas section and the manure temperature, degC."""
    g = np.zeros(ga.N_GK)
    area = spec.geometry.floor_area_m2
    g[ga.GK_R_TAN] = exc.n_urine_kg / _S_PER_D
    g[ga.GK_K_DRAIN] = gas.drain_per_d / _S_PER_D
    g[ga.GK_A_FLOOR] = gas.fouled_floor_frac * area
    g[ga.GK_V_FILM] = g[ga.GK_A_FLOOR] * gas.film_depth_m
    g[ga.GK_PH_FLOOR], g[ga.GK_PH_PIT] = gas.ph_floor, gas.ph_pit
    g[ga.GK_TAN_PIT] = res.pit_tan_kg_m3
    g[ga.GK_A_PIT] = gas.pit_area_frac * area if res.pit_water_m3 > 0 else 0.0
    g[ga.GK_V_PIT_FRAC] = gas.pit_air_speed_frac
    ch4 = inv.enteric_ch4_kg_d(exc.ge_mj, exc.de_pct) if exc.n_head > 0 else 0.0
    vs = inv.volatile_solids_kg_d(exc.ge_mj, exc.de_pct) if exc.n_head > 0 else 0.0
    ch4 = ch4 + inv.manure_ch4_kg_d(vs, t_manure_c)
    g[ga.GK_CH4] = float(ch4) / _S_PER_D / M_CH4_KG_MOL
    g[ga.GK_N2O] = float(inv.direct_n2o_kg_d(exc.n_excreted_kg, gas.manure_system)) / _S_PER_D / M_N2O_KG_MOL
    g[ga.GK_NH3_OUT], g[ga.GK_CH4_OUT], g[ga.GK_N2O_OUT] = NH3_OUTDOOR_PPM, CH4_OUTDOOR_PPM, N2O_OUTDOOR_PPM
    g[ga.GK_CROSS], g[ga.GK_AIR_MIN] = spec.geometry.cross_section_m2, nh3.V_MIN_MS
    g[ga.GK_K_A] = gas.mass_transfer_a
    g.setflags(write=False)
    return GasDrivers(g, gas.manure_co2_frac * exc.animal_co2_mol_s, res.floor_wet)


def end_of_day(res: Reservoirs, exc: Excretion, flows: dict, gas, floor_tan_kg: float,
               cleaning: bool) -> tuple[Reservoirs, float]:
    """(the reservoirs after a day, the floor's TAN, kg N) from ``flows``, the day's sums of the
    gas flows (gas_air.GAS_FLOW_NAMES, kg), and the floor's TAN at the day's end: a cleaning
    washes the floor into the pit and leaves it dry; the pit is emptied (its N exported) once
    it is gas.pit_empty_interval_d days old. N2O-N leaves the pit's TAN, then its organic N."""
    n2o_n = flows["n2o_kg"] / N2O_PER_N
    tan = res.pit_tan_kg + flows["tan_drained_kg_n"] - flows["nh3_pit_kg_n"] - n2o_n
    norg = res.pit_norg_kg + exc.n_faeces_kg + min(tan, 0.0)
    tan = max(tan, 0.0)
    if cleaning:
        tan, floor_tan_kg = tan + floor_tan_kg, 0.0
    out = replace(res, pit_tan_kg=tan, pit_norg_kg=norg, pit_water_m3=res.pit_water_m3 + exc.water_kg / 1000.0,
                  pit_age_d=res.pit_age_d + 1, floor_wet=0.0 if (cleaning or exc.n_head <= 0) else 1.0,
                  n_intake_kg=res.n_intake_kg + exc.n_intake_kg, n_retained_kg=res.n_retained_kg + exc.n_retained_kg,
                  nh3_n_kg=res.nh3_n_kg + flows["nh3_floor_kg_n"] + flows["nh3_pit_kg_n"],
                  n2o_n_kg=res.n2o_n_kg + n2o_n)
    if out.pit_age_d >= gas.pit_empty_interval_d:
        out = replace(out, pit_tan_kg=0.0, pit_norg_kg=0.0, pit_water_m3=0.0, pit_age_d=0,
                      exported_n_kg=out.exported_n_kg + out.pit_tan_kg + out.pit_norg_kg)
    return out, floor_tan_kg


def into_pit(res: Reservoirs, exc: Excretion) -> Reservoirs:
    """The reservoirs with a day's excretion put straight into the pit (the last day of a batch,
    washed down when the pen is empty the next day), its N booked as excreted."""
    return replace(res, pit_tan_kg=res.pit_tan_kg + exc.n_urine_kg, pit_norg_kg=res.pit_norg_kg + exc.n_faeces_kg,
                   pit_water_m3=res.pit_water_m3 + exc.water_kg / 1000.0,
                   n_intake_kg=res.n_intake_kg + exc.n_intake_kg, n_retained_kg=res.n_retained_kg + exc.n_retained_kg)


def n_balance(res: Reservoirs, floor_tan_kg: float) -> dict:
    """The run's N accounts, kg N: intake, retained, excreted, stored (pit and floor), emitted
    (NH3-N, N2O-N), exported and the closure error (excreted less where it went) as a share of
    the intake."""
    stored = res.pit_tan_kg + res.pit_norg_kg + floor_tan_kg
    excreted = res.n_intake_kg - res.n_retained_kg
    gone = stored + res.nh3_n_kg + res.n2o_n_kg + res.exported_n_kg
    return {"n_intake_kg": res.n_intake_kg, "n_retained_kg": res.n_retained_kg, "n_excreted_kg": excreted,
            "n_stored_kg": stored, "nh3_n_kg": res.nh3_n_kg, "n2o_n_kg": res.n2o_n_kg,
            "n_exported_kg": res.exported_n_kg,
            "n_balance_error_frac": (excreted - gone) / res.n_intake_kg if res.n_intake_kg > 0 else 0.0}


def floor_tan_steady_kg(drivers: np.ndarray, t_c: float, air_speed_ms: float) -> float:
    """The floor's TAN pool (kg N) in balance with its urine inflow, drainage and volatilisation
    (no NH3 in the air) at t_c degC and the air speed over the floor (m/s), from a day's kernel
    drivers (gas_air.GK_*): what a controller takes for the pool it cannot measure
    (gas_air.floor_tan_steady, compiled: one call a decision)."""
    return float(ga.floor_tan_steady(drivers, float(t_c), float(air_speed_ms)))


def steady_state(exc: Excretion, gas, spec, t_c: float = 15.0, air_speed_ms: float = 0.3) -> tuple[Reservoirs, float]:
    """(reservoirs, floor TAN kg N) of a herd that has excreted ``exc`` every day for long: the
    floor pool at its balance of inflow, drainage and emission at t_c degC and the given air
    speed (no NH3 in the air), the pit halfway through its emptying interval with the drained
    TAN (a week's run starts without a spin-up)."""
    floor = floor_tan_steady_kg(day_drivers(Reservoirs(), exc, gas, spec, t_c).vector, t_c, air_speed_ms)
    days = gas.pit_empty_interval_d // 2
    drained = gas.drain_per_d * floor
    res = Reservoirs(pit_tan_kg=drained * days, pit_norg_kg=exc.n_faeces_kg * days,
                     pit_water_m3=exc.water_kg / 1000.0 * days, pit_age_d=days, floor_wet=1.0)
    return res, float(floor)


__all__ = [
    "M_N_KG_MOL",
    "NO_EXCRETION",
    "Excretion",
    "GasDrivers",
    "Reservoirs",
    "day_drivers",
    "end_of_day",
    "excretion_from_herd",
    "n_balance",
    "steady_state",
]
