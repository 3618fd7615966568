"""Digestion of the eaten diet in rumen and intestines (spec 8; Chilibroste et al. 1997 as coded).

Inputs per slot k: intake q_k (kg DM) and the feed columns of the slot's feed. Written against
``ops`` so that it runs on scalars (one animal) or arrays over animals.
"""
from __future__ import annotations

from .constants import physics as C
from .feeds import COL


def digest(q, feeds, pr, t, ops, q17_cp_bug: bool = True):
    """ME (MJ d-1), Qd, HIF, PROTUPT (g d-1), CPAVG (g kg-1), DMI, DMIcap terms of the eaten diet.

    q: 4 slot intakes; feeds: 4 dicts/rows of feed columns (see feeds.COL); pr: passage factor.
    ``q17_cp_bug``: slot 4's CP read from slot 1's HIF as in the original [Q17].
    Returns a dict with me, qd, hif, protupt, cpavg, dmi, geup, dig, sum_frac_fu (for DMIcap).
    """
    dmi = q[0] + q[1] + q[2] + q[3]
    insc_r = insc_t = ndf_r = ndf_i = cp_t = sol = hif_s = 0.0
    for k in range(4):
        f = feeds[k]
        kp = f[COL["kdPASS"]] * pr
        kdi, kdn = f[COL["kdINSC"]], f[COL["kdPNDF"]]
        insc_r = insc_r + q[k] * f[COL["INSC"]] * ops.div(kdi, kdi + kp)
        insc_t = insc_t + q[k] * f[COL["INSC"]]
        frd = ops.div(kdn, kdn + kp)
        ndf_r = ndf_r + q[k] * f[COL["PNDF"]] * frd
        ndf_i = ndf_i + (q[k] * f[COL["PNDF"]] * (1.0 - frd) * (C.NDFDIGEST * kdn)
                         / (C.NDFDIGEST * kdn + C.NDFPASS))
        cp_k = feeds[0][COL["HIF"]] if (k == 3 and q17_cp_bug) else f[COL["CP"]]
        cp_t = cp_t + q[k] * cp_k
        sol = sol + q[k] * (f[COL["SNSC"]] + f[COL["SCP"]])
        hif_s = hif_s + q[k] * f[COL["HIF"]]
    insc_i = ops.maximum(0.0, C.TTDIGINSC * insc_t - insc_r)
    protupt = C.LUCAS1 * cp_t - C.LUCAS2 * dmi
    dig = sol + insc_r + insc_i + ndf_r + ndf_i + protupt
    geup = ops.div(protupt * C.GEPROT + (dig - protupt) * C.GECARB, dig)
    none = (dmi * 1000.0 - dig) == 0
    me = ops.where(none, 0.0, dig / 1000.0 * geup * C.DETOME)
    qd = ops.where(none, 0.0, ops.div(dig, 1000.0 * dmi) * geup / C.GEFEED)
    nothing = dmi == 0
    hif = ops.where(nothing, 0.3, ops.div(hif_s, dmi))
    cpavg = ops.where(nothing, 0.0, ops.div(cp_t, dmi))
    return dict(me=me, qd=qd, hif=hif, protupt=protupt, cpavg=cpavg, dmi=dmi, geup=geup, dig=dig)


def dmi_capacity(q, fu, dmi, fucap, t, ops):
    """DMIcap = FUcap / sum(frac_k FU_k) (kg DM d-1), frac_k = q_k/DMI (0 if t <= 14 or DMI = 0)."""
    zero = (t <= 14) | (dmi == 0) if ops.name == "array" else (t <= 14 or dmi == 0)
    s = 0.0
    for k in range(4):
        s = s + ops.where(zero, 0.0, ops.div(q[k], dmi)) * fu[k]
    return ops.div(fucap, s)
