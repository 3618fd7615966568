"""Daily greenhouse-gas production of the herd and its manure: IPCC Tier 2 equations.

Enteric CH4 from gross energy intake and a digestibility-dependent Ym, volatile solids from
intake and digestibility, manure CH4 from VS x B0 x MCF at the manure temperature, direct N2O
from the manure system's EF3 and indirect N2O from volatilised NH3 (IPCC 2019 Refinement to the
2006 IPCC Guidelines for National Greenhouse Gas Inventories, Vol. 4, ch. 10 and 11; full
references in docs/gas.md). Pure functions of scalars or arrays, per herd and day.
"""

from __future__ import annotations

import numpy as np

from models.gas.constants import (
    ASH_FRAC,
    CH4_KG_PER_M3,
    CH4_MJ_PER_KG,
    GE_VS_MJ_PER_KG,
    N2O_PER_N,
    UE_FRAC,
)

#: Ym (% of GE intake to enteric CH4) of non-dairy cattle by the diet's digestibility DE (% of GE):
#: IPCC 2019 Refinement Vol. 4 Table 10.12 (feedlot, all other grains, DE >= 72 % -> 4.0; mixed
#: rations DE 62-71 % -> 6.3; high-forage DE <= 62 % -> 7.0); rows (lowest DE, Ym). The table's
#: 3.0 % row is for steam-flaked corn diets, which the barn's rations are not.
YM_BY_DE: tuple[tuple[float, float], ...] = ((72.0, 4.0), (62.0, 6.3), (0.0, 7.0))
#: Maximum CH4 producing capacity of manure, m3 CH4 per kg VS, by animal category (IPCC 2019
#: Table 10.16A, high-productivity systems, Western Europe: other cattle 0.18, dairy 0.24).
B0_M3_PER_KG_VS = {"other_cattle": 0.18, "dairy_cattle": 0.24}
#: Methane conversion factor (%) of liquid slurry in a pit under the animals stored over a month,
#: by the manure's mean temperature, degC (IPCC 2006 Vol. 4 Table 10.17, liquid/slurry and pit
#: storage below animal confinements > 1 month, cool and warm climates): (t_c, MCF %) nodes,
#: interpolated and held at the ends.
MCF_PIT_NODES: tuple[tuple[float, float], ...] = (
    (10.0, 17.0), (11.0, 19.0), (12.0, 20.0), (13.0, 22.0), (14.0, 25.0), (15.0, 27.0), (16.0, 29.0),
    (17.0, 32.0), (18.0, 35.0), (19.0, 39.0), (20.0, 42.0), (21.0, 46.0), (22.0, 50.0), (23.0, 55.0),
    (24.0, 60.0), (25.0, 65.0), (26.0, 71.0), (27.0, 78.0), (28.0, 80.0))
#: Direct N2O-N per kg N excreted into the system (IPCC 2019 Table 10.21, EF3): pit storage below
#: animal confinements 0.002 (the barn file's manure systems).
EF3_BY_SYSTEM = {"slatted_pit": 0.002}
#: N2O-N per kg NH3-N + NOx-N volatilised, redeposited and re-emitted (IPCC 2019 Vol. 4
#: Table 11.3, EF4: 0.010 aggregated, 0.005 in dry climates; Qazvin is semi-arid).
EF4_DRY = 0.005


def ym_pct(de_pct):
    """Ym, % of gross energy intake lost as enteric CH4, at diet digestibility de_pct (% of GE)."""
    de = np.asarray(de_pct, float)
    out = np.full(de.shape, YM_BY_DE[-1][1])
    for lo, ym in reversed(YM_BY_DE[:-1]):
        out = np.where(de >= lo, ym, out)
    return out if out.ndim else float(out)


def enteric_ch4_kg_d(ge_mj_d, de_pct):
    """Enteric CH4, kg/d, from gross energy intake ge_mj_d (MJ/d) at digestibility de_pct (IPCC
    2019 eq. 10.21 per day: GE Ym / 100 / 55.65)."""
    return np.asarray(ge_mj_d, float) * ym_pct(de_pct) / 100.0 / CH4_MJ_PER_KG


def volatile_solids_kg_d(ge_mj_d, de_pct):
    """Volatile solids excreted, kg dry matter/d (IPCC 2019 eq. 10.24:
    (GE (1 - DE/100) + UE GE) (1 - ASH) / 18.45); none without a ration (GE 0, where DE is
    undefined: a calf on milk alone)."""
    ge = np.asarray(ge_mj_d, float)
    vs = (ge * (1.0 - np.asarray(de_pct, float) / 100.0) + UE_FRAC * ge) * (1.0 - ASH_FRAC) / GE_VS_MJ_PER_KG
    out = np.where(ge > 0.0, vs, 0.0)
    return out if out.ndim else float(out)


def mcf_pit_pct(t_manure_c):
    """Methane conversion factor of the slurry pit (%), at the manure temperature t_manure_c."""
    t, m = zip(*MCF_PIT_NODES, strict=True)
    return np.interp(t_manure_c, t, m)


def manure_ch4_kg_d(vs_kg_d, t_manure_c, b0_m3_kg=B0_M3_PER_KG_VS["other_cattle"]):
    """Manure CH4, kg/d, of the VS excreted at the manure's temperature (IPCC 2019 eq. 10.23 per
    day: VS B0 0.67 MCF/100)."""
    return np.asarray(vs_kg_d, float) * b0_m3_kg * CH4_KG_PER_M3 * mcf_pit_pct(t_manure_c) / 100.0


def direct_n2o_kg_d(n_excreted_kg_d, system: str = "slatted_pit"):
    """Direct N2O from manure management, kg N2O/d (IPCC 2019 eq. 10.25: N EF3 44/28)."""
    return np.asarray(n_excreted_kg_d, float) * EF3_BY_SYSTEM[system] * N2O_PER_N


def indirect_n2o_kg(nh3_n_kg, ef4: float = EF4_DRY):
    """Indirect N2O from volatilised NH3-N after redeposition, kg N2O (IPCC 2019 eq. 10.26-10.28)."""
    return np.asarray(nh3_n_kg, float) * ef4 * N2O_PER_N
