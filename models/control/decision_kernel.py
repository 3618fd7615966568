"""One compiled call per MPC decision: every candidate rolled through the barn model, every cost
term of the objective, J, the hard-limit feasibility and the argmin (numba).

The same arithmetic, in the same order, as the array path of mpc_candidate.CandidateMPC.score
(predictor.ClimatePredictor.rollout, cost.py, bioeconomic.py): the compiled cost cores are
called as they are, and the two numpy reductions of that path (the pad water's sum over the
horizon, np.argmin) are reproduced exactly (numpy's pairwise summation; the first NaN or the
first minimum wins), so both paths choose the same candidate bit for bit
(tests/models/control/test_decision_kernel.py). Why: the array path spends most of a decision in
~60 numpy calls on (N, H) arrays of ~550 elements, not in arithmetic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from models.climate.gas_air import N_GAS, N_GAS_FLOWS, gas_rollout_into
from models.climate.kernel import N_FLOWS, rollout_into
from models.control.bioeconomic import _growth_welfare_core
from models.control.command import I_HEAT, I_VENT
from models.control.cost import (
    CONFLICT_DELTA,
    THI_BIO,
    _bio_core,
    _comfort_core,
    _conflict_core,
    _energy_core,
    _safety_core,
    _switching_core,
)
from models.control.gas_cost import carbon_eur, nh3_violation, rows_near_limit

OBJECTIVE_CODES = {"paper": 0, "bioeconomic": 1, "climate": 2}
#: columns of the term matrix the kernel returns (NaN where the objective has no such term)
TERM_NAMES = ("comfort", "energy", "safety", "conflict", "switching", "bio", "kwh", "hard", "growth", "welfare")
(T_COMFORT, T_ENERGY, T_SAFETY, T_CONFLICT, T_SWITCHING, T_BIO, T_KWH, T_HARD, T_GROWTH,
 T_WELFARE) = range(len(TERM_NAMES))
#: the terms each objective reports (mpc_candidate's term dictionaries), with their columns
OBJECTIVE_TERMS = {code: tuple((name, TERM_NAMES.index(name)) for name in names) for code, names in {
    0: ("comfort", "energy", "safety", "conflict", "switching", "bio", "kwh"),
    1: ("energy", "growth", "welfare", "comfort", "switching", "kwh"),
    2: ("energy", "growth", "welfare", "comfort", "switching", "kwh"),
}.items()}
# indices of the scalar parameter vector (decision_params)
(P_DT, P_HOUR, P_EL, P_FUEL, P_NIGHT_F, P_NIGHT_S, P_NIGHT_E, P_T_LOW, P_T_HIGH, P_THI_MAX, P_RH_MIN,
 P_RH_MAX, P_TNZ_LOW, P_TNZ_HIGH, P_CO2_SOFT, P_CO2_HARD, P_RH_HARD, P_THI_ALERT, P_THI_DANGER,
 P_T_COLD_SOFT, P_T_MIN, P_T_MAX, P_NEED, P_VH_SCALE, P_CONFLICT_SCALE, P_SW_CHANGE, P_SW_SUDDEN, P_SW_REV,
 P_SW_TV, P_SW_EPS, P_SW_DELTA, P_W_C, P_W_E, P_W_S, P_W_F, P_W_SW, P_W_BIO, P_TILT, P_VENT_BIAS, P_HEAT_BIAS,
 P_HARD_PENALTY, P_C_GAIN, P_C_FEED, P_C_WELFARE, P_THI_WELFARE, P_WATER_PRICE, P_BAND_SCALE, P_WEAR,
 P_AIR_MIN, P_CROSS, P_THI_BIO, P_CONFLICT_DELTA, P_USE_BIO, P_H_FINE, P_NH3_HARD, P_CARBON, P_GRID, N_P) = range(58)


@njit(cache=True)
def _pairwise_block(a, lo, n):
    """numpy's pairwise sum of a[lo:lo+n] for n <= 128 (numpy/_core/src/umath/loops_utils.h.src)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def _pairwise_sum(a, lo, n):
    """numpy's pairwise summation of a[lo:lo+n], so that a compiled sum equals ndarray.sum bit
    for bit: blocks of up to 128, longer runs halved (at a multiple of 8) and the halves added;
    the recursion unrolled on an explicit stack (numba's cache does not keep recursive code)."""
    if n <= 128:
        return _pairwise_block(a, lo, n)
    t_lo, t_n, t_stage = np.empty(128, np.int64), np.empty(128, np.int64), np.empty(128, np.int64)
    vals = np.empty(128)
    nt, nv = 1, 0
    t_lo[0], t_n[0], t_stage[0] = lo, n, 0
    while nt > 0:
        nt -= 1
        lo_i, n_i, st = t_lo[nt], t_n[nt], t_stage[nt]
        if n_i <= 128:
            vals[nv] = _pairwise_block(a, lo_i, n_i)
            nv += 1
        elif st == 1:
            nv -= 1
            vals[nv - 1] = vals[nv - 1] + vals[nv]
        else:
            n2 = n_i // 2
            n2 -= n2 % 8
            t_lo[nt], t_n[nt], t_stage[nt] = lo_i, n_i, 1
            t_lo[nt + 1], t_n[nt + 1], t_stage[nt + 1] = lo_i + n2, n_i - n2, 0
            t_lo[nt + 2], t_n[nt + 2], t_stage[nt + 2] = lo_i, n2, 0
            nt += 3
    return vals[0]


@njit(cache=True)
def row_sum(a):
    """ndarray.sum(axis=1) of a (N, H) array, bit for bit (numpy's pairwise sum of each row)."""
    out = np.empty(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = _pairwise_sum(a[i], 0, a.shape[1])
    return out


@njit(cache=True)
def first_argmin(J):
    """np.argmin: the first NaN if any, else the first minimum."""
    best = 0
    for i in range(J.shape[0]):
        if math.isnan(J[i]):
            return i
        if J[i] < J[best]:
            best = i
    return best


@njit(cache=True)
def _same(a, b):
    """Two commands equal bit for bit (a signed zero apart), so their rollouts are the same."""
    for i in range(a.shape[0]):
        if a[i] != b[i] or math.copysign(1.0, a[i]) != math.copysign(1.0, b[i]):
            return False
    return True


#: the flows of the rollout a Prediction carries (kernel.N_FLOWS order: the water drawn, the
#: ventilation and the supply air's humidity ratio), in this order
PREDICTED_FLOWS = (6, 20, 23)


@njit(cache=True)
def decide_kernel(objective, x0, U, u_prev, W, k, pref, cigr, prm, last_dir, acts, air_nodes, grid_adg, grid_dmi,
                  grid_ax, umax, g0, gk):
    """Roll the candidates U (N, 5), each held over the horizon, from x0 (4,) under W (1, H, 5) and
    score them against the previous command u_prev (5,): J (N,) (inf where a hard limit breaks
    while another candidate keeps them all) and the term matrix T (N, len(TERM_NAMES)). Returns
    (chosen index, X, F, RH, THI, E, AIR, J, T): the rollout (kernel.rollout_into) with F (N, H,
    len(PREDICTED_FLOWS)) only the flows a Prediction carries, E (N, H, 4)
    the energy by kind (predictor.flows_energy_kwh), AIR (N, H) the air speed at the animals.
    prm: decision_params(); grid_ax: (t0, dt, rh0, drh) of the growth-response grids; umax (H, 5)
    caps each held candidate per step (mpc_candidate.planned_limits), or (0, 5): no cap. g0
    (N_GAS,) and gk (gas_air.N_GK,): the gas layer's start and the day's drivers (gk of length 0:
    no gas layer); its NH3 hard limit and carbon price (gas_cost.py) join the terms.

    Candidates that the ramp limits, the dwell and the pad rules made equal are rolled and scored
    once (every term is a function of the row alone) and copied to their places."""
    n = U.shape[0]
    first, where = np.empty(n, np.int64), np.empty(n, np.int64)
    m = 0
    for c in range(n):
        where[c] = -1
        for r in range(m):
            if _same(U[c], U[first[r]]):
                where[c] = r
                break
        if where[c] < 0:
            first[m], where[c] = c, m
            m += 1
    Uu = np.empty((m, U.shape[1]))
    for r in range(m):
        Uu[r] = U[first[r]]
    Xu, Fu, RHu, THIu, Eu, AIRu, Ju, Tu = _decide_rows(objective, x0, Uu, u_prev, W, k, pref, cigr, prm, last_dir,
                                                       acts, air_nodes, grid_adg, grid_dmi, grid_ax, umax, g0, gk)
    horizon = Fu.shape[1]
    X, F = np.empty((n,) + Xu.shape[1:]), np.empty((n, horizon, len(PREDICTED_FLOWS)))
    RH, THI, E, AIR = np.empty((n,) + RHu.shape[1:]), np.empty((n,) + THIu.shape[1:]), np.empty((n,) + Eu.shape[1:]), \
        np.empty((n,) + AIRu.shape[1:])
    J, T = np.empty(n), np.empty((n, Tu.shape[1]))
    for c in range(n):
        r = where[c]
        X[c], RH[c], THI[c], E[c], AIR[c], T[c] = Xu[r], RHu[r], THIu[r], Eu[r], AIRu[r], Tu[r]
        for h in range(horizon):
            for i in range(len(PREDICTED_FLOWS)):
                F[c, h, i] = Fu[r, h, PREDICTED_FLOWS[i]]
        J[c] = Ju[r]
    return first_argmin(J), X, F, RH, THI, E, AIR, J, T


@njit(cache=True)
def _decide_rows(objective, x0, U, u_prev, W, k, pref, cigr, prm, last_dir, acts, air_nodes, grid_adg, grid_dmi,
                 grid_ax, umax, g0, gk):
    """decide_kernel's rollout and scoring of the rows U: (X, F, RH, THI, E, AIR, J, T)."""
    n, horizon = U.shape[0], W.shape[1]
    X, F = np.empty((n, horizon + 1, 4)), np.empty((n, horizon, N_FLOWS))
    RH, THI, E, AIR = np.empty((n, horizon)), np.empty((n, horizon)), np.empty((n, horizon, 4)), np.empty((n, horizon))
    UH, PREF = np.empty((n, horizon, U.shape[1])), np.empty((n, horizon))
    J, T = np.empty(n), np.empty((n, len(TERM_NAMES)))
    capped = umax.shape[0] > 0
    for c in range(n):
        for h in range(horizon):
            if capped:
                for j in range(U.shape[1]):
                    UH[c, h, j] = min(U[c, j], umax[h, j])
            else:
                UH[c, h, :] = U[c]
            PREF[c, h] = pref
    X0 = np.empty((n, 4))
    for c in range(n):
        X0[c] = x0
    rollout_into(X0, UH, W, k, PREF, cigr, prm[P_DT], X, F, RH, THI)
    for c in range(n):
        for h in range(horizon):
            E[c, h, 0] = F[c, h, 0]
            E[c, h, 1] = F[c, h, 2]
            E[c, h, 2] = F[c, h, 4]
            E[c, h, 3] = F[c, h, 5]
            AIR[c, h] = prm[P_AIR_MIN] + F[c, h, 20] / 3600.0 / prm[P_CROSS]
    t_in = X[:, 1:, 0]
    co2 = X[:, 1:, 3]
    hf = min(horizon, int(prm[P_H_FINE]))
    viol, carbon = _gas_terms(objective, X, F, E, W, k, prm, g0, gk, hf)
    hours = np.empty(horizon)
    for h in range(horizon):
        hours[h] = (prm[P_HOUR] + prm[P_DT] / 3600.0 * h) % 24.0
    dt_h = prm[P_DT] / 3600.0
    T[:] = np.nan
    if objective == 0:
        _paper(U, u_prev, t_in, co2, RH, THI, E, hours, prm, last_dir, acts, dt_h, horizon, hf, J, T)
    else:
        _money(objective, U, u_prev, t_in, co2, RH, THI, E, AIR, F[:, :, 6], hours, prm, last_dir, acts, air_nodes,
               grid_adg, grid_dmi, grid_ax, dt_h, hf, carbon, J, T)
    for c in range(n):
        T[c, T_HARD] = T[c, T_HARD] + viol[c]
    tilt = prm[P_TILT]
    vb, hb = prm[P_VENT_BIAS], prm[P_HEAT_BIAS]
    if vb != 0.0 or hb != 0.0:
        for c in range(n):
            J[c] = J[c] - tilt * (vb * (U[c, I_VENT] - u_prev[I_VENT]) + hb * (U[c, I_HEAT] - u_prev[I_HEAT]))
    any_ok = False
    for c in range(n):
        if T[c, T_HARD] <= 0.0:
            any_ok = True
            break
    for c in range(n):
        if any_ok:
            if not T[c, T_HARD] <= 0.0:
                J[c] = np.inf
        else:
            J[c] = J[c] + prm[P_HARD_PENALTY] * T[c, T_HARD]
    return X, F, RH, THI, E, AIR, J, T


@njit(cache=True)
def _gas_terms(objective, X, F, E, W, k, prm, g0, gk, hf):
    """(NH3 hard-limit violation (N,), carbon cost EUR (N,)) of the rollout; zeros without a gas
    layer (gk of length 0) and the carbon cost zero under the paper objective or a zero price."""
    n, horizon = X.shape[0], X.shape[1] - 1
    viol, carbon = np.zeros(n), np.zeros(n)
    if gk.shape[0] == 0:
        return viol, carbon
    priced = objective != 0 and prm[P_CARBON] > 0.0
    rows = rows_near_limit(X, F[:, :, 20], W, k, prm[P_NH3_HARD], g0, gk, hf) if not priced else np.arange(n)
    m = rows.shape[0]
    if m == 0:   # no row's NH3 can reach the limit (gas_air.nh3_bound_ppm): every violation is 0
        return viol, carbon
    G0 = np.empty((m, N_GAS))
    for r in range(m):
        G0[r] = g0
    G, GE = np.empty((m, horizon + 1, N_GAS)), np.empty((m, horizon, N_GAS_FLOWS))
    Xr, Fr = X[rows], F[rows]
    gas_rollout_into(G0, Xr[:, :, 0], Xr[:, :, 1], Fr[:, :, 20], Fr[:, :, 23], W, k, gk, prm[P_DT], G, GE)
    vr = nh3_violation(G[:, 1:, 0], prm[P_NH3_HARD], hf)
    for r in range(m):
        viol[rows[r]] = vr[r]
    if priced:
        carbon = carbon_eur(E, GE, prm[P_CARBON], prm[P_GRID])
    return viol, carbon


@njit(cache=True)
def _hard(t_in, co2, rh, thi, prm, hf):
    """The hard-limit violations over the first hf steps (the fine horizon), (N,)."""
    _, hard = _safety_core(t_in[:, :hf], co2[:, :hf], rh[:, :hf], thi[:, :hf], prm[P_CO2_SOFT], prm[P_CO2_HARD],
                           prm[P_RH_HARD], prm[P_THI_ALERT], prm[P_THI_DANGER], prm[P_T_COLD_SOFT], prm[P_T_MIN],
                           prm[P_T_MAX])
    return hard


@njit(cache=True)
def _paper(U, u_prev, t_in, co2, rh, thi, E, hours, prm, last_dir, acts, dt_h, horizon, hf, J, T):
    """The source paper's terms and J (mpc_candidate._paper_terms, cost.total_cost)."""
    n = U.shape[0]
    if prm[P_VH_SCALE] != 1.0:   # a scaled copy: the prediction keeps the energy as predicted
        E = E.copy()
        for c in range(n):
            for h in range(horizon):
                E[c, h, 1] *= prm[P_VH_SCALE]
    cost, kwh = _energy_core(E, hours, prm[P_EL], prm[P_FUEL], prm[P_NIGHT_F], prm[P_NIGHT_S], prm[P_NIGHT_E])
    soft, hard = _safety_core(t_in, co2, rh, thi, prm[P_CO2_SOFT], prm[P_CO2_HARD], prm[P_RH_HARD],
                              prm[P_THI_ALERT], prm[P_THI_DANGER], prm[P_T_COLD_SOFT], prm[P_T_MIN], prm[P_T_MAX])
    if hf < horizon:   # the tail is priced, not constrained
        hard = _hard(t_in, co2, rh, thi, prm, hf)
    comfort = _comfort_core(t_in, thi, rh, prm[P_T_LOW], prm[P_T_HIGH], prm[P_THI_MAX], prm[P_RH_MIN],
                            prm[P_RH_MAX], dt_h)
    req = np.full((n, 1), prm[P_NEED])
    conflict = _conflict_core(U.reshape((n, 1, U.shape[1])), req, prm[P_CONFLICT_DELTA], dt_h)
    switching = _switching_core(U, u_prev, last_dir, acts, prm[P_SW_CHANGE], prm[P_SW_SUDDEN], prm[P_SW_REV],
                                prm[P_SW_TV], prm[P_SW_EPS], prm[P_SW_DELTA])
    bio = _bio_core(t_in, thi, prm[P_TNZ_LOW], prm[P_TNZ_HIGH], prm[P_THI_BIO], dt_h)
    for c in range(n):
        conf = prm[P_H_FINE] * conflict[c] * prm[P_CONFLICT_SCALE]
        T[c, T_COMFORT], T[c, T_ENERGY], T[c, T_SAFETY] = comfort[c], cost[c], soft[c]
        T[c, T_CONFLICT], T[c, T_SWITCHING], T[c, T_BIO] = conf, switching[c], bio[c]
        T[c, T_KWH], T[c, T_HARD] = kwh[c], hard[c]
        J[c] = (prm[P_W_C] * comfort[c] + prm[P_W_E] * cost[c] + prm[P_W_S] * soft[c] + prm[P_W_F] * conf
                + prm[P_W_SW] * switching[c] - prm[P_W_BIO] * bio[c])


@njit(cache=True)
def _money(objective, U, u_prev, t_in, co2, rh, thi, E, air, water, hours, prm, last_dir, acts, air_nodes, grid_adg,
           grid_dmi, grid_ax, dt_h, hf, carbon, J, T):
    """The EUR terms and J (mpc_candidate._money_terms, money_total)."""
    n = U.shape[0]
    cost, kwh = _energy_core(E, hours, prm[P_EL], prm[P_FUEL], prm[P_NIGHT_F], prm[P_NIGHT_S], prm[P_NIGHT_E])
    if hf < t_in.shape[1]:
        hard = _hard(t_in, co2, rh, thi, prm, hf)
    else:
        _, hard = _safety_core(t_in, co2, rh, thi, prm[P_CO2_SOFT], prm[P_CO2_HARD], prm[P_RH_HARD],
                               prm[P_THI_ALERT], prm[P_THI_DANGER], prm[P_T_COLD_SOFT], prm[P_T_MIN], prm[P_T_MAX])
    if prm[P_USE_BIO] > 0.0:
        growth, welfare = _growth_welfare_core(t_in, rh, air, thi, grid_ax[0], grid_ax[1], grid_ax[2], grid_ax[3],
                                               air_nodes, grid_adg, grid_dmi, prm[P_C_GAIN], prm[P_C_FEED],
                                               prm[P_C_WELFARE], prm[P_THI_WELFARE], prm[P_DT] / 86400.0, dt_h)
    else:
        growth, welfare = np.zeros(n), np.zeros(n)
    if objective == 2:
        band = _comfort_core(t_in, thi, rh, prm[P_T_LOW], prm[P_T_HIGH], prm[P_THI_MAX], prm[P_RH_MIN],
                             prm[P_RH_MAX], dt_h)
        for c in range(n):
            band[c] = prm[P_BAND_SCALE] * band[c]
    else:
        band = np.zeros(n)
    water_l = row_sum(water)
    switching = _switching_core(U, u_prev, last_dir, acts, prm[P_SW_CHANGE], prm[P_SW_SUDDEN], prm[P_SW_REV],
                                prm[P_SW_TV], prm[P_SW_EPS], prm[P_SW_DELTA])
    for c in range(n):
        energy = cost[c] + water_l[c] * prm[P_WATER_PRICE] + carbon[c]
        wear = prm[P_WEAR] * switching[c]
        T[c, T_ENERGY], T[c, T_GROWTH], T[c, T_WELFARE], T[c, T_COMFORT] = energy, growth[c], welfare[c], band[c]
        T[c, T_SWITCHING], T[c, T_KWH], T[c, T_HARD] = wear, kwh[c], hard[c]
        J[c] = (prm[P_W_E] * energy + prm[P_W_BIO] * growth[c] + prm[P_W_C] * (welfare[c] + band[c])
                + prm[P_W_SW] * wear)


def decision_params(p, g, w, R, n_head: float, spec) -> np.ndarray:
    """The scalar vector decide_kernel reads, from MPCParams p, the guidance g in force, the
    effective weights w and the reference weights R of the EUR objectives (CostWeights), the herd
    size and the barn (the hour and the ventilation need are set per decision: P_HOUR, P_NEED)."""
    from models.climate.simulator import _AIR_SPEED_MIN_MS
    from models.control.bioeconomic import THI_WELFARE

    v = np.zeros(N_P)
    lim, sw, paper = p.limits, p.switching, p.objective == "paper"
    if paper:
        tf = p.tariff
        v[P_EL], v[P_FUEL], v[P_NIGHT_F] = tf.electricity_per_kwh, tf.fuel_per_kwh, tf.night_factor
        v[P_NIGHT_S], v[P_NIGHT_E] = tf.night_start_h, tf.night_end_h
        v[P_T_MIN], v[P_CO2_HARD] = lim.t_min_safe_c, lim.co2_hard_ppm
        v[P_W_C], v[P_W_E], v[P_W_S], v[P_W_F], v[P_W_SW], v[P_W_BIO] = w.a_c, w.a_e, w.a_s, w.a_f, w.a_sw, w.b_bio
        v[P_TILT] = p.prior_weight
    else:
        pr = g.prices or p.prices
        v[P_EL], v[P_FUEL], v[P_NIGHT_F] = pr.electricity_eur_kwh, pr.fuel_eur_kwh, pr.night_factor
        v[P_NIGHT_S], v[P_NIGHT_E] = pr.night_start_h, pr.night_end_h
        v[P_T_MIN], v[P_CO2_HARD] = max(lim.t_min_safe_c, g.tnz_low_c), lim.co2_hard_ppm - p.co2_margin_ppm
        v[P_W_E], v[P_W_BIO] = w.a_e / R.a_e, w.b_bio / R.b_bio
        v[P_W_C], v[P_W_SW] = w.a_c / R.a_c, w.a_sw / R.a_sw
        v[P_TILT] = p.prior_eur
        v[P_USE_BIO] = float(p.use_bio)
        v[P_C_GAIN] = n_head * (pr.live_weight_eur_kg * g.adg_tn_kg_d + pr.fixed_eur_head_day)
        v[P_C_FEED] = n_head * pr.feed_eur_kg_dm * g.dmi_tn_kg_d
        v[P_C_WELFARE] = n_head * pr.welfare_eur_head_h
        v[P_THI_WELFARE], v[P_WATER_PRICE] = THI_WELFARE, pr.water_eur_l
        v[P_BAND_SCALE], v[P_WEAR] = n_head * pr.band_eur_head_h, 1.0
        sw = p.hysteresis
    v[P_DT] = p.dt_s
    v[P_T_LOW], v[P_T_HIGH], v[P_THI_MAX] = g.t_low_c, g.t_high_c, g.thi_max
    v[P_RH_MIN], v[P_RH_MAX], v[P_TNZ_LOW], v[P_TNZ_HIGH] = g.rh_min_pct, g.rh_max_pct, g.tnz_low_c, g.tnz_high_c
    v[P_CO2_SOFT], v[P_RH_HARD], v[P_THI_ALERT], v[P_THI_DANGER] = (lim.co2_soft_ppm, lim.rh_hard_pct,
                                                                      lim.thi_alert, lim.thi_danger)
    v[P_T_COLD_SOFT], v[P_T_MAX] = lim.t_cold_soft_c, lim.t_max_safe_c
    v[P_VH_SCALE] = 1.0 + p.vent_heat_gain * g.lambda_vent_heat if g.lambda_vent_heat != 0.0 else 1.0
    v[P_CONFLICT_SCALE] = 1.0 - p.vent_heat_gain * g.lambda_vent_heat
    v[P_CONFLICT_DELTA], v[P_THI_BIO] = CONFLICT_DELTA, THI_BIO
    v[P_SW_CHANGE], v[P_SW_SUDDEN], v[P_SW_REV], v[P_SW_TV] = sw.change, sw.sudden, sw.reversal, sw.tv
    v[P_SW_EPS], v[P_SW_DELTA] = sw.eps, sw.sudden_delta
    v[P_VENT_BIAS], v[P_HEAT_BIAS], v[P_HARD_PENALTY] = g.vent_bias, g.heat_bias, p.hard_penalty
    v[P_AIR_MIN], v[P_CROSS] = _AIR_SPEED_MIN_MS, spec.geometry.cross_section_m2
    v[P_H_FINE] = p.horizon_steps
    v[P_NH3_HARD] = lim.nh3_hard_ppm - p.nh3_margin_ppm
    if not paper:
        v[P_CARBON], v[P_GRID] = pr.carbon_eur_t_co2e / 1000.0, pr.grid_kg_co2e_kwh
    return v
