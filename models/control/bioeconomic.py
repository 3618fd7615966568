"""The bio-economic objective: every candidate's predicted horizon priced in EUR for the herd.

    J = m_e (energy + water) + m_b growth + m_c welfare + m_sw wear [+ m_c band]

energy: final energy by kind at the scenario's tariff (electricity for fans, pad pumps and
lights, the heater's fuel); water: pad water; growth: the margin lost against thermoneutral
growth, from the growth response (models/growth/response.py) at the day's body weight,
    n_head dt/1 d [(p_lw ADG_tn + p_fixed) (1 - f_ADG) - p_feed DMI_tn (1 - f_DMI)],
so intake and gain come from the same response (an intake drop under heat stress is never a
saving by itself: it comes with the larger loss of gain), and a day at a fraction f of
thermoneutral gain wastes (1 - f) of that day's fixed cost; welfare: a shadow price per
head-hour at THI >= 72 and per head and THI unit-hour above it, p_w sum over THI >= 72 of
(1 + THI - 72) dt (the hour at the threshold, and the heat load accumulated above it as in
the accumulated heat load units of Gaughan, J. B., Mader, T. L., Holt, S. M., Lisle, A. (2008).
A new heat load index for feedlot cattle. J. Anim. Sci. 86(1), 226-234.
doi:10.2527/jas.2007-0305; on top of the growth response); wear: actuator switching points at the
wear price; band (the climate MPC without biology only): head-hours outside the fixed band at
its value. The multipliers m are the guidance's and the tuner's (1 = the prices as they are).
Hard limits (THI 79, CO2 3000 ppm less a margin for the plant-model gap, RH 85 %, T above the
herd's LCT) are constraints: models/control/cost.safety_cost.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from models.control.cost import Tariff, energy_cost
from models.control.prices import Prices
from models.growth.response import ResponseTable, default_table

#: THI at which the welfare term starts (the upper end of the LWSI "normal" band is 74; 72 is
#: the soft comfort target for fattening cattle)
THI_WELFARE = 72.0
S_PER_DAY = 86400.0


class GrowthPricer:
    """The growth response at one body weight, as (T, RH, air speed) grids of the fractions of
    thermoneutral ADG and DMI (interpolated along the table's weight axis once).

    Parameters
    ----------
    bw_kg : float
        Body weight, kg.
    table : ResponseTable, optional
        Default: the shipped table (data/growth/response_table.npz).
    """

    def __init__(self, bw_kg: float, table: ResponseTable | None = None) -> None:
        tab = table or default_table()
        bw_axis, t_axis, rh_axis, air_axis = tab.axes
        bw = float(np.clip(bw_kg, bw_axis[0], bw_axis[-1]))
        i = int(min(np.searchsorted(bw_axis, bw, side="right") - 1, bw_axis.size - 2))
        f = (bw - bw_axis[i]) / (bw_axis[i + 1] - bw_axis[i])
        grids = []
        for name in ("adg_frac", "dmi_frac"):
            v = tab.grid(name)
            grids.append(np.ascontiguousarray((1.0 - f) * v[i] + f * v[i + 1], dtype=float))
        self.bw_kg = bw
        self.adg, self.dmi = grids
        if not (np.allclose(np.diff(t_axis), t_axis[1] - t_axis[0])
                and np.allclose(np.diff(rh_axis), rh_axis[1] - rh_axis[0])):
            raise ValueError("GrowthPricer: the table's temperature and RH axes must be uniform")
        self.t0, self.dt = float(t_axis[0]), float(t_axis[1] - t_axis[0])
        self.rh0, self.drh = float(rh_axis[0]), float(rh_axis[1] - rh_axis[0])
        self.air = np.ascontiguousarray(air_axis, dtype=float)

    def fractions(self, t_c, rh_pct, air_ms) -> tuple[np.ndarray, np.ndarray]:
        """(f_ADG, f_DMI) at (N, H) climates (for tests and diagnostics)."""
        t, rh, a = (np.ascontiguousarray(np.asarray(x, float)) for x in np.broadcast_arrays(t_c, rh_pct, air_ms))
        fa, fd = np.empty(t.shape), np.empty(t.shape)
        _fractions_core(t.reshape(-1), rh.reshape(-1), a.reshape(-1), self.t0, self.dt, self.rh0, self.drh,
                        self.air, self.adg, self.dmi, fa.reshape(-1), fd.reshape(-1))
        return fa, fd


@njit(cache=True, inline="always")
def _cell(x, x0, dx, n):
    """Index and fraction of x on a uniform axis of n nodes (clamped to the ends)."""
    u = (x - x0) / dx
    if u <= 0.0:
        return 0, 0.0
    if u >= n - 1:
        return n - 2, 1.0
    i = int(u)
    return i, u - i


@njit(cache=True, inline="always")
def _air_cell(a, nodes):
    n = nodes.size
    if a <= nodes[0]:
        return 0, 0.0
    if a >= nodes[n - 1]:
        return n - 2, 1.0
    i = 0
    while nodes[i + 1] < a:
        i += 1
    return i, (a - nodes[i]) / (nodes[i + 1] - nodes[i])


@njit(cache=True, inline="always")
def _trilinear(g, i, fi, j, fj, k, fk):
    c00 = g[i, j, k] * (1 - fk) + g[i, j, k + 1] * fk
    c01 = g[i, j + 1, k] * (1 - fk) + g[i, j + 1, k + 1] * fk
    c10 = g[i + 1, j, k] * (1 - fk) + g[i + 1, j, k + 1] * fk
    c11 = g[i + 1, j + 1, k] * (1 - fk) + g[i + 1, j + 1, k + 1] * fk
    return (c00 * (1 - fj) + c01 * fj) * (1 - fi) + (c10 * (1 - fj) + c11 * fj) * fi


@njit(cache=True)
def _fractions_core(t, rh, air, t0, dt, rh0, drh, air_nodes, A, D, fa, fd):
    nt, nr = A.shape[0], A.shape[1]
    for m in range(t.size):
        i, fi = _cell(t[m], t0, dt, nt)
        j, fj = _cell(rh[m], rh0, drh, nr)
        k, fk = _air_cell(air[m], air_nodes)
        fa[m] = _trilinear(A, i, fi, j, fj, k, fk)
        fd[m] = _trilinear(D, i, fi, j, fj, k, fk)


@njit(cache=True)
def _growth_welfare_core(t, rh, air, thi, t0, dt, rh0, drh, air_nodes, A, D, c_gain, c_feed, c_welfare,
                         thi_welfare, dt_day, dt_h):
    """(growth EUR, welfare EUR) per candidate over the horizon (see the module docstring)."""
    n, h = t.shape
    nt, nr = A.shape[0], A.shape[1]
    growth = np.zeros(n)
    welfare = np.zeros(n)
    for p in range(n):
        g_acc = 0.0
        w_acc = 0.0
        for q in range(h):
            i, fi = _cell(t[p, q], t0, dt, nt)
            j, fj = _cell(rh[p, q], rh0, drh, nr)
            k, fk = _air_cell(air[p, q], air_nodes)
            fa = _trilinear(A, i, fi, j, fj, k, fk)
            fd = _trilinear(D, i, fi, j, fj, k, fk)
            g_acc += c_gain * (1.0 - fa) - c_feed * (1.0 - fd)
            if thi[p, q] >= thi_welfare:
                w_acc += 1.0 + (thi[p, q] - thi_welfare)
        growth[p] = dt_day * g_acc
        welfare[p] = dt_h * c_welfare * w_acc
    return growth, welfare


def growth_and_welfare_eur(pred, pricer: GrowthPricer, g, prices: Prices, n_head: float,
                           dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(growth EUR, welfare EUR) per candidate, (N,) each.

    pred: a Prediction (t_in_c, rh_pct, thi, air_ms over (N, H)); g: the guidance (adg_tn_kg_d,
    dmi_tn_kg_d: the herd's thermoneutral gain and intake, kg/d per head); n_head: animals.
    """
    c_gain = n_head * (prices.live_weight_eur_kg * g.adg_tn_kg_d + prices.fixed_eur_head_day)
    c_feed = n_head * prices.feed_eur_kg_dm * g.dmi_tn_kg_d
    c_welfare = n_head * prices.welfare_eur_head_h
    arrays = [np.ascontiguousarray(np.asarray(a, float)) for a in (pred.t_in_c, pred.rh_pct, pred.air_ms, pred.thi)]
    return _growth_welfare_core(*arrays, pricer.t0, pricer.dt, pricer.rh0, pricer.drh, pricer.air, pricer.adg,
                                pricer.dmi, c_gain, c_feed, c_welfare, THI_WELFARE, dt_s / S_PER_DAY,
                                dt_s / 3600.0)


def welfare_units_h(thi, dt_s: float) -> float:
    """The welfare term's head-hours of a record: sum over THI >= 72 of (1 + THI - 72) dt, h."""
    t = np.asarray(thi, float)
    hot = t >= THI_WELFARE
    return float(np.sum(1.0 + t[hot] - THI_WELFARE)) * dt_s / 3600.0


def water_eur(pred, prices: Prices) -> np.ndarray:
    """Pad water cost per candidate over the horizon, EUR (N,)."""
    return np.asarray(pred.water_l, float).sum(axis=1) * prices.water_eur_l


def tariff_of(prices: Prices) -> Tariff:
    """The energy tariff of a price scenario, EUR/kWh (electricity with its night factor, fuel)."""
    return Tariff(prices.electricity_eur_kwh, prices.fuel_eur_kwh, prices.night_factor, prices.night_start_h,
                  prices.night_end_h)


def realised_cost_eur_head(energy_kwh, hour_local, water_l, thi, herd: dict, prices: Prices, n_head: float,
                           dt_s: float) -> float:
    """The bio-economic cost of a day as it happened, EUR per head: the terms of J counted from
    the day's records instead of a prediction (no wear term).

    energy at the tariff + pad water + (p_lw ADG_tn + p_fixed)(1 - ADG/ADG_tn)
    - p_feed (DMI_tn - DMI) + p_welfare x welfare_units_h, the growth term at the day's
    thermoneutral gain and intake (zero without a positive ADG_tn).

    energy_kwh: (steps, 4) final energy by ENERGY_KINDS, kWh for the herd; hour_local: (steps,)
    local hour; water_l: (steps,) pad water, l; thi: (steps,) indoor THI; herd: adg_kg, dmi_kg,
    adg_tn_kg_d, dmi_tn_kg_d (kg/d per head); dt_s: step length, s.
    """
    e = np.asarray(energy_kwh, float)[None, ...]
    energy = float(energy_cost(e, tariff_of(prices), hour_local)[0][0])
    water = float(np.nansum(water_l)) * prices.water_eur_l
    adg, dmi = float(herd["adg_kg"]), float(herd["dmi_kg"])
    adg_tn, dmi_tn = float(herd["adg_tn_kg_d"]), float(herd["dmi_tn_kg_d"])
    growth = 0.0
    if np.isfinite(adg_tn) and adg_tn > 0 and np.isfinite(adg) and np.isfinite(dmi):
        growth = ((prices.live_weight_eur_kg * adg_tn + prices.fixed_eur_head_day) * (1.0 - adg / adg_tn)
                  - prices.feed_eur_kg_dm * (dmi_tn - dmi))
    welfare_h = welfare_units_h(thi, dt_s)
    return (energy + water) / n_head + growth + prices.welfare_eur_head_h * welfare_h
