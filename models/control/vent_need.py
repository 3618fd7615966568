"""Ventilation that air quality needs: the larger of the CO2 and the moisture balance.

V_req = max(V_CO2, V_RH, V_min) (barn-physics-and-metrics.md 5.3 item 8; 2.6), steady state:
  V_CO2 = G_CO2 / (n_air (C_target - C_out))     [m3/s], n_air = p/(R T) mol/m3 (section 3.2)
  V_RH  = m_w / (rho_da (W_target - W_out))      [m3/s], W_target = W at (t_in, rh_target)
with herd CO2 and latent moisture from CIGR 2002 (models.climate.herd_load). Returned as a
fraction of the fan design flow (spec.fans.capacity_m3h), which is what u_vent scales.
Simplification: fan flow taken linear in u_vent at the design pressure (the simulator has the
real fan curve); NH3 is not modelled, so the design minimum covers it.
"""

from __future__ import annotations

import numpy as np

from models.climate import herd_load as hl
from models.climate import psychrometrics as psy
from models.climate.constants import R_UNIVERSAL_J_MOLK, T0_K


def required_vent_frac(
    spec,
    load,
    t_in_c: float,
    t_out_c: float,
    rh_out_pct: float,
    co2_target_ppm: float = 2500.0,
    rh_target_pct: float = 80.0,
    u_min: float = 0.1,
    p_pa: float | None = None,
) -> float:
    """Fraction of fan capacity (0..1) the CO2 and moisture balances need at steady state."""
    p = spec.p_site_pa if p_pa is None or not np.isfinite(p_pa) else float(p_pa)
    if load is None:
        return float(u_min)
    q_tot_w = float(hl.herd_total_heat_w(load, t_in_c))
    g_mol_s = float(hl.herd_co2_mol_s(q_tot_w))
    n_air = p / (R_UNIVERSAL_J_MOLK * (t_in_c + T0_K))
    dc = max((co2_target_ppm - spec.air.co2_outdoor_ppm) * 1e-6, 1e-6)
    v_co2 = g_mol_s / (n_air * dc)
    latent_w = q_tot_w * (1.0 - float(hl.sensible_heat_fraction(t_in_c)))
    m_w = latent_w / float(psy.latent_heat_j_kg(t_in_c))
    w_out = float(psy.humidity_ratio(t_out_c, rh_out_pct, p))
    w_tgt = float(psy.humidity_ratio(t_in_c, rh_target_pct, p))
    rho = float(psy.dry_air_density(t_in_c, w_tgt, p))
    dw = w_tgt - w_out
    v_rh = m_w / (rho * dw) if dw > 1e-4 else np.inf
    v = max(v_co2, v_rh)
    frac = v * 3600.0 / spec.fans.capacity_m3h
    return float(np.clip(frac, u_min, 1.0)) if np.isfinite(frac) else 1.0
