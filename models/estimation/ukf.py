"""The compiled unscented Kalman filter of the barn: joint state, parameter, disturbance and
sensor-bias estimation on the climate kernel (models/climate/kernel.py).

Augmented state (Z_NAMES): the climate state (indoor T, structure T, humidity ratio in g/kg,
CO2), the model factors (models/climate/factors.py FACTOR_NAMES), an unmodelled sensible heat
into the air in kW (the input disturbance that makes the MPC offset-free) and the biases of the
indoor temperature, RH and CO2 sensors. Measurements: the three indoor readings.

The scaled unscented transform of Wan and van der Merwe with alpha = 1, beta = 2, kappa = 0
(every weight non-negative, so the covariance stays positive semi-definite), in the form of
filterpy.kalman.UnscentedKalmanFilter (tests/models/estimation/test_ukf.py pins the two).
Written on the kernel rather than on filterpy because each step rolls 2n + 1 = 27 sigma points
through the barn model: filterpy calls the model from Python per point (about 580 us a step);
compiled here the step is a few tens of microseconds, which a 1000-day episode needs.

References
----------
Wan, E. A., van der Merwe, R. (2000). The unscented Kalman filter for nonlinear estimation.
Proc. IEEE Adaptive Systems for Signal Processing, Communications and Control Symposium,
153-158. doi:10.1109/ASSPCC.2000.882463
Julier, S. J., Uhlmann, J. K. (2004). Unscented filtering and nonlinear estimation. Proc. IEEE
92(3), 401-422. doi:10.1109/JPROC.2003.823141
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from models.climate import factors as fac
from models.climate import kernel as kn

#: the augmented state, in order (degC, degC, g/kg, ppm, factors, kW, K, %RH, ppm)
Z_NAMES: tuple[str, ...] = ("t_in_c", "t_struct_c", "w_in_gkg", "co2_ppm",
                            *(f"f_{n}" for n in fac.FACTOR_NAMES), "q_dist_kw",
                            "bias_t_in_c", "bias_rh_in_pct", "bias_co2_ppm")
N_Z = len(Z_NAMES)
Z_F0 = 4                      # first factor
Z_QD = Z_F0 + fac.N_F         # the disturbance
Z_B0 = Z_QD + 1               # first sensor bias
#: the measured fields, in order
Y_NAMES: tuple[str, ...] = ("t_in_c", "rh_in_pct", "co2_ppm")
N_Y = 3


@njit(cache=True)
def _weights(n):
    """Mean and covariance weights of the 2n + 1 sigma points, and the spread sqrt(n + lambda)
    (alpha = 1, beta = 2, kappa = 0: lambda = 0)."""
    wm = np.full(2 * n + 1, 0.5 / n)
    wc = wm.copy()
    wm[0] = 0.0
    wc[0] = 2.0
    return wm, wc, math.sqrt(n)


@njit(cache=True)
def _sqrt_psd(P):
    """A lower-triangular square root of the symmetric P (a tiny jitter if round-off made it
    indefinite)."""
    n = P.shape[0]
    S = 0.5 * (P + P.T)
    jitter = 0.0
    for _ in range(8):
        try:
            return np.linalg.cholesky(S + jitter * np.eye(n))
        except Exception:  # noqa: BLE001 - numba raises a generic error on a failed factorisation
            jitter = max(1e-12, 10.0 * jitter)
    d = np.zeros((n, n))
    for i in range(n):
        d[i, i] = math.sqrt(max(S[i, i], 1e-12))
    return d


@njit(cache=True)
def _propagate(z, u, w, k0, aux, pref, cigr, dt, lo, hi, kbuf, env, xi, xo, fo, out):
    """One sigma point one step on: the factors (bounded to the physical range while they act)
    scale the constants, the kernel steps the climate state, the rest is a random walk."""
    f = np.empty(fac.N_F)
    for j in range(fac.N_F):
        f[j] = min(max(z[Z_F0 + j], lo), hi)
    fac.scale_into(k0, aux, f, z[Z_QD] * 1000.0, kbuf)
    xi[0], xi[1], xi[2], xi[3] = z[0], z[1], z[2] * 1e-3, z[3]
    kn.outdoor(w, kbuf, env, False)
    kn.step_element(xi, u, w, kbuf, pref * f[fac.N_F - 1], cigr, dt, env, xo, fo)
    out[:] = z
    out[0], out[1], out[2], out[3] = xo[0], xo[1], xo[2] * 1e3, xo[3]


@njit(cache=True)
def measure(z, p_pa):
    """The readings the state z implies: T + bias, RH at the station pressure + bias, CO2 + bias."""
    rh, _ = kn.rh_thi(z[0], z[2] * 1e-3, p_pa)
    return np.array([z[0] + z[Z_B0], rh + z[Z_B0 + 1], z[3] + z[Z_B0 + 2]])


@njit(cache=True)
def predict(z, P, Q, u, w, k0, aux, pref, cigr, dt, lo, hi):
    """The prior (z (N_Z,), P, and its sigma points (2n+1, N_Z), drawn again from the prior so
    that the process noise reaches the measurement update, as filterpy does) one step on."""
    n = z.shape[0]
    wm, wc, c = _weights(n)
    m = 2 * n + 1
    chi = _sigma_points(z, P, c)
    kbuf, env = np.empty(kn.N_K), np.empty(5)
    xi, xo, fo = np.empty(4), np.empty(4), np.empty(kn.N_FLOWS)
    Y = np.empty((m, n))
    for i in range(m):
        _propagate(chi[i], u, w, k0, aux, pref, cigr, dt, lo, hi, kbuf, env, xi, xo, fo, Y[i])
    zm = _weighted_mean(wm, Y)
    Pm = Q.copy()
    d = np.empty(n)
    for i in range(m):
        for a in range(n):
            d[a] = Y[i, a] - zm[a]
        _add_outer(Pm, wc[i], d, d)
    return zm, _symmetric(Pm), _sigma_points(zm, Pm, c)


@njit(cache=True)
def _weighted_mean(w, Y):
    """sum_i w[i] Y[i] over the rows of Y, added row by row as numpy's += would."""
    out = np.zeros(Y.shape[1])
    for i in range(Y.shape[0]):
        for a in range(Y.shape[1]):
            out[a] += w[i] * Y[i, a]
    return out


@njit(cache=True)
def _add_outer(A, w, a, b):
    """A += w * outer(a, b) in place, element by element as numpy forms it."""
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            A[i, j] += w * (a[i] * b[j])


@njit(cache=True)
def _symmetric(A):
    """0.5 * (A + A.T) in place (the symmetric part; each pair summed once, as numpy sums it; the
    diagonal is its own: 0.5 * (a + a) == a exactly)."""
    n = A.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            v = 0.5 * (A[i, j] + A[j, i])
            A[i, j], A[j, i] = v, v
    return A


@njit(cache=True)
def _sigma_points(z, P, c):
    """The 2n + 1 sigma points of (z, P) at spread c (rows)."""
    n = z.shape[0]
    S = _sqrt_psd(P)
    chi = np.empty((2 * n + 1, n))
    chi[0] = z
    for i in range(n):
        chi[1 + i] = z + c * S[:, i]
        chi[1 + n + i] = z - c * S[:, i]
    return chi


@njit(cache=True)
def correct(z, P, Y, y, R, p_pa):
    """The posterior (z, P), the innovation nu (N_Y,) and its covariance S (N_Y, N_Y) given
    the readings y (N_Y,) (NaN where a sensor gave nothing: that row is left out, nu NaN)."""
    n, m = z.shape[0], Y.shape[0]
    wm, wc, _ = _weights(n)
    keep = np.array([j for j in range(N_Y) if math.isfinite(y[j])], dtype=np.int64)
    nu = np.full(N_Y, np.nan)
    S_full = np.full((N_Y, N_Y), np.nan)
    if keep.size == 0:
        return z, P, nu, S_full
    q = keep.size
    H = np.empty((m, q))
    for i in range(m):
        hy = measure(Y[i], p_pa)
        for a in range(q):
            H[i, a] = hy[keep[a]]
    ym = _weighted_mean(wm, H)
    S = np.zeros((q, q))
    C = np.zeros((n, q))
    dy, dz = np.empty(q), np.empty(n)
    for i in range(m):
        for a in range(q):
            dy[a] = H[i, a] - ym[a]
        for a in range(n):
            dz[a] = Y[i, a] - z[a]
        _add_outer(S, wc[i], dy, dy)
        _add_outer(C, wc[i], dz, dy)
    for a in range(q):
        for b in range(q):
            S[a, b] += R[keep[a], keep[b]]
    K = C @ np.linalg.inv(S)
    v = np.empty(q)
    for a in range(q):
        v[a] = y[keep[a]] - ym[a]
        nu[keep[a]] = v[a]
        for b in range(q):
            S_full[keep[a], keep[b]] = S[a, b]
    z1 = z + K @ v
    P1 = P - K @ S @ K.T
    return z1, _symmetric(P1), nu, S_full


@njit(cache=True)
def bound_covariance(P, var_max):
    """Cap each variance at var_max (NaN: no cap), scaling its row and column so that the
    correlations are kept: a parameter the data do not excite grows uncertain, never without
    bound."""
    n = P.shape[0]
    for i in range(n):
        if math.isfinite(var_max[i]) and P[i, i] > var_max[i]:
            s = math.sqrt(var_max[i] / P[i, i])
            for j in range(n):
                P[i, j] *= s
                P[j, i] *= s
    return P
