"""The barn model's uncertain parameters as factors on a barn file's nominal values.

A factor set scales the compiled kernel's constant vector directly (kernel.spec_constants), so
an estimator can roll many parameter hypotheses through the model without building a BarnSpec
for each; the scaling is that of models.engine.uncertainty.mismatched_spec (the plant's barn),
tests/models/climate/test_factors.py pins the two to round-off.

fan_capacity: the fan curve's flow at every static pressure at the same electrical power;
envelope_ua: every envelope U-value (conduction and sol-air gains); pad_efficiency: the pad's
saturation efficiency (at most 1); thermal_mass: the fast air/surface capacity (its multiplier
at least 1) and the structure capacity; herd: the herd's heat, moisture and CO2 production
(a factor on the kernel's herd prefactor, not a constant). ``q_dist_w``: an unmodelled sensible
heat into the air, W (the estimator's input disturbance).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from models.climate import kernel as kn

#: the uncertain parameters, in the estimator's order
FACTOR_NAMES: tuple[str, ...] = ("fan_capacity", "envelope_ua", "pad_efficiency", "thermal_mass", "herd")
#: the physical range of every factor: an estimate outside it is refused
FACTOR_RANGE: tuple[float, float] = (0.3, 1.5)
N_F = len(FACTOR_NAMES)
(A_FAST_MULT, A_SAT_EFF, A_DP_DESIGN, A_PDYN_DESIGN, N_A) = range(5)


def nominal_aux(spec) -> np.ndarray:
    """The nominal values the factors act on that the constant vector does not hold: the fast
    capacity multiplier, the pad's saturation efficiency, the fans' design static pressure, Pa,
    and their dynamic pressure at the design flow, Pa."""
    f = spec.fans
    q = f.capacity_m3h / 3600.0
    return np.array([spec.thermal_mass.fast_capacity_multiplier, spec.cooler.saturation_efficiency,
                     f.design_static_pa, 0.5 * spec.rho_da_ref_kg_m3 * (q / f.outlet_area_m2) ** 2])


@njit(cache=True)
def scale_into(k0, aux, f, q_dist_w, out):
    """Write into out (N_K,) the constants k0 (N_K,) of a barn with factors f (N_F,) in
    FACTOR_NAMES order (the herd factor is not a constant and is ignored here) and the
    disturbance q_dist_w, W."""
    out[:] = k0
    f_fan, f_ua, f_pad, f_mass = f[0], f[1], f[2], f[3]
    out[kn.K_Q_FREE] = k0[kn.K_Q_FREE] * f_fan
    dp, pd = aux[A_DP_DESIGN], aux[A_PDYN_DESIGN]
    out[kn.K_ETA] = k0[kn.K_ETA] * f_fan * (dp + f_fan * f_fan * pd) / (dp + pd)
    out[kn.K_UA] = k0[kn.K_UA] * f_ua
    out[kn.K_SOL_A] = k0[kn.K_SOL_A] * f_ua
    out[kn.K_SAT_EFF] = min(1.0, aux[A_SAT_EFF] * f_pad)
    fm = aux[A_FAST_MULT]
    out[kn.K_C_AIR] = k0[kn.K_C_AIR] * max(1.0, fm * f_mass) / fm
    out[kn.K_C_STRUCT] = k0[kn.K_C_STRUCT] * f_mass
    out[kn.K_Q_DIST] = q_dist_w


def scaled_constants(spec, factors: dict[str, float] | np.ndarray, q_dist_w: float = 0.0) -> np.ndarray:
    """The kernel constants (N_K,) of ``spec`` with its parameters scaled by ``factors`` (a dict
    by FACTOR_NAMES, missing ones 1, or an (N_F,) array) and an unmodelled heat q_dist_w, W."""
    if isinstance(factors, dict):
        unknown = set(factors) - set(FACTOR_NAMES)
        if unknown:
            raise ValueError(f"unknown model factor(s) {sorted(unknown)}; known: {', '.join(FACTOR_NAMES)}")
        factors = np.array([float(factors.get(n, 1.0)) for n in FACTOR_NAMES])
    f = np.asarray(factors, float)
    if f.shape != (N_F,) or not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise ValueError(f"model factors must be {N_F} positive numbers ({', '.join(FACTOR_NAMES)}), got {f}")
    out = np.empty(kn.N_K)
    scale_into(kn.spec_constants(spec), nominal_aux(spec), f, float(q_dist_w), out)
    return out
