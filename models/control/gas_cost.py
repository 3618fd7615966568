"""The gas layer in the MPC: the NH3 hard limit and the carbon price of a plan (numba cores that
the compiled decision and the array path both call, so both choose alike).

NH3: a candidate that lets the predicted ammonia exceed the limit over the fine horizon violates
a hard limit (the same rule as CO2: removed when another candidate keeps every limit). Carbon:
the plan's CO2e at a price, EUR: the heater's gas, the grid electricity, the ammonia's indirect
N2O (IPCC EF4) and the barn's CH4 and N2O (AR6 GWP100; docs/gas.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from models.climate import gas_air as ga
from models.climate import kernel as kn
from models.climate.constants import GAS_CO2_KG_PER_KWH
from models.gas.constants import GWP100_CH4, GWP100_N2O, N2O_PER_N
from models.gas.inventory import EF4_DRY
from models.gas.reservoirs import floor_tan_steady_kg

#: the NH3 violation unit, ppm (a hard-limit violation of 1 per 5 ppm-step above the limit)
NH3_UNIT_PPM = 5.0


@njit(cache=True)
def nh3_violation(nh3, limit_ppm, hf):
    """Per candidate, the sum over the first hf steps of (NH3 - limit)+ / NH3_UNIT_PPM; nh3 (N, H)."""
    n = nh3.shape[0]
    out = np.zeros(n)
    for c in range(n):
        for h in range(min(hf, nh3.shape[1])):
            d = nh3[c, h] - limit_ppm
            if d > 0.0:
                out[c] += d / NH3_UNIT_PPM
    return out


@njit(cache=True)
def rows_near_limit(X, Q, W, k, limit_ppm, g0, gk, hf):
    """The rows of a rollout whose NH3 over the first hf steps may reach the limit, ascending (all
    others provably stay below it: gas_air.nh3_bound_ppm): X (N, H+1, 4) the climate rollout, Q
    (N, H) its supply flow, m3/h, W (NW, H, 5) its weather (the first row's extremes), k the
    kernel constants, g0 the gas start."""
    n = X.shape[0]
    if g0[0] >= limit_ppm:
        return np.arange(n)
    env = np.empty(5)
    rho_min, p_max = np.inf, 0.0
    for h in range(hf):
        kn.outdoor(W[0, h], k, env, False)
        rho_min, p_max = min(rho_min, env[2]), max(p_max, env[0])
    keep = np.empty(n, np.int64)
    m = 0
    for c in range(n):
        b = ga.nh3_bound_ppm(g0, X[c, :hf, 0], X[c, :hf, 1], Q[c, :hf], rho_min, p_max, gk, limit_ppm)
        if b >= limit_ppm * (1.0 - 1e-6):   # a margin on the bound's own round-off
            keep[m] = c
            m += 1
    return keep[:m]


@njit(cache=True)
def carbon_eur(E, GE, price_eur_kg, grid_kg_kwh):
    """Per candidate, the CO2e of the plan times the price, EUR: E (N, H, 4) final energy by kind
    (fans, heater fuel, pump, lights; kWh), GE (N, H, N_GAS_FLOWS) the gas flows (kg)."""
    n, horizon = E.shape[0], E.shape[1]
    out = np.zeros(n)
    for c in range(n):
        s = 0.0
        for h in range(horizon):
            el = E[c, h, 0] + E[c, h, 2] + E[c, h, 3]
            nh3_n = GE[c, h, 0] + GE[c, h, 1]
            s += (el * grid_kg_kwh + E[c, h, 1] * GAS_CO2_KG_PER_KWH + GE[c, h, 3] * GWP100_CH4
                  + (GE[c, h, 4] + nh3_n * EF4_DRY * N2O_PER_N) * GWP100_N2O)
        out[c] = s * price_eur_kg
    return out


def gas_start(obs, spec) -> np.ndarray | None:
    """The gas state a plan starts from (gas_air.GAS_STATE_NAMES), never the plant's own: a
    model's gas state the caller carries in ``extra["gas"]`` (the edge's), its NH3 replaced by
    the reading where there is one; otherwise the NH3 reading, CH4 and N2O at their outdoor
    level (they do not steer) and the floor's TAN pool in balance at the observed temperature and
    the air speed of the previous fan command (the barn file's fan capacity and infiltration).
    None without a gas layer in the load, or without an NH3 reading nor a carried state."""
    load = obs.load
    if load is None or getattr(load, "gas", None) is None:
        return None
    g = obs.extra.get("gas")
    nh3 = obs.nh3_ppm
    if g is not None:
        g = np.array(g, float)
        if math.isfinite(nh3):
            g[0] = nh3
        return g
    if not math.isfinite(nh3):
        return None
    d = load.gas.vector
    t_in = obs.t_in_c if math.isfinite(obs.t_in_c) else float(obs.x[0])
    u_v = float(obs.u_prev.u_vent)
    u_v = u_v if math.isfinite(u_v) else 0.0
    q = (u_v * spec.fans.capacity_m3h + spec.geometry.volume_m3 * spec.infiltration.ach_base) / 3600.0
    v = d[ga.GK_AIR_MIN] + q / d[ga.GK_CROSS]
    return np.array([nh3, d[ga.GK_CH4_OUT], d[ga.GK_N2O_OUT], floor_tan_steady_kg(d, t_in, v)])


def gas_rollout(g0: np.ndarray, X: np.ndarray, flow_m3h: np.ndarray, w_sup: np.ndarray,
                W: np.ndarray, k: np.ndarray, drivers: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(G (N, H+1, N_GAS), GE (N, H, N_GAS_FLOWS)) of a climate rollout X (N, H+1, 4) with its supply
    flow (N, H) m3/h and humidity (N, H) under W (NW, H, 5) (gas_air.gas_rollout_into)."""
    n, horizon = flow_m3h.shape
    G = np.empty((n, horizon + 1, ga.N_GAS))
    GE = np.empty((n, horizon, ga.N_GAS_FLOWS))
    W3 = W if W.ndim == 3 else W[None]
    ga.gas_rollout_into(np.ascontiguousarray(np.broadcast_to(g0, (n, ga.N_GAS))), X[:, :, 0], X[:, :, 1],
                        flow_m3h, w_sup, np.ascontiguousarray(W3), k, drivers, float(dt_s), G, GE)
    return G, GE
