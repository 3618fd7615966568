"""Fault detection from the estimator's residuals, against the learned barn (not the nominal one).

Each actuator fault is a hypothesis on the next step: the fan bank at half the estimated capacity,
the damper stuck where it was, the pad pump failed. A cumulative sum (CUSUM) of the log-likelihood
ratio of each reading under the hypothesis against the estimator's own prediction raises an alarm
when it passes a threshold (Page's test on the innovations: Basseville, M., Nikiforov, I. V.
(1993). Detection of Abrupt Changes: Theory and Application. Prentice Hall, ch. 2 and 7,
ISBN 0-13-126780-9). A sensor drifting is an offset the estimator's bias state follows: an alarm
when a sensor's estimated offset leaves the range its specification allows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from models.climate import kernel as kn
from models.estimation import ukf

#: the actuator hypotheses, in order
HYPOTHESES: tuple[str, ...] = ("fans", "damper", "pads")
#: the sensor offsets checked, in ukf Y order
SENSORS: tuple[str, ...] = ("t_in_c", "rh_in_pct", "co2_ppm")


@dataclass(frozen=True)
class FaultParams:
    """threshold: the CUSUM level of an alarm (log-likelihood ratio); warmup_steps: readings the
    estimator learns from before its residuals are tested; fan_factor: the fan bank's
    capacity under the fan hypothesis, of the estimate; bias_sigmas: a sensor offset beyond this
    many of its prior standard deviations is a drifting sensor; min_du: a command change that
    tests the damper (fraction of travel); q_dist_sigmas: an unmodelled heat beyond this many
    prior standard deviations is a temperature sensor drifting (or a heat source the model lacks);
    fan_jump: a day's change of the fan factor that is no slow change of the barn (20 of its
    daily random-walk standard deviations)."""

    threshold: float = 50.0
    fan_factor: float = 0.5
    bias_sigmas: float = 3.5
    min_du: float = 0.05
    warmup_steps: int = 288
    q_dist_sigmas: float = 3.5
    fan_jump: float = 0.1


@njit(cache=True)
def hypothesis_readings(z, u, u_stuck, w, k0, aux, pref, cigr, dt, lo, hi, fan_factor, p_pa):
    """(len(HYPOTHESES), N_Y) the readings each hypothesis predicts from the posterior z one step
    on, and the estimator's own (N_Y,)."""
    kbuf, env = np.empty(kn.N_K), np.empty(5)
    xi, xo, fo = np.empty(4), np.empty(4), np.empty(kn.N_FLOWS)
    out = np.empty(z.shape[0])
    ukf._propagate(z, u, w, k0, aux, pref, cigr, dt, lo, hi, kbuf, env, xi, xo, fo, out)
    y0 = ukf.measure(out, p_pa)
    Y = np.empty((3, ukf.N_Y))
    zf = z.copy()
    zf[ukf.Z_F0] = z[ukf.Z_F0] * fan_factor
    ukf._propagate(zf, u, w, k0, aux, pref, cigr, dt, 0.01, hi, kbuf, env, xi, xo, fo, out)
    Y[0] = ukf.measure(out, p_pa)
    ud = u.copy()
    ud[3] = u_stuck
    ukf._propagate(z, ud, w, k0, aux, pref, cigr, dt, lo, hi, kbuf, env, xi, xo, fo, out)
    Y[1] = ukf.measure(out, p_pa)
    up = u.copy()
    up[2] = 0.0
    ukf._propagate(z, up, w, k0, aux, pref, cigr, dt, lo, hi, kbuf, env, xi, xo, fo, out)
    Y[2] = ukf.measure(out, p_pa)
    return Y, y0


@njit(cache=True)
def log_likelihood_ratio(y, y_h, y0, S):
    """log N(y; y_h, S) - log N(y; y0, S) over the readings present (0 without any)."""
    keep = np.array([j for j in range(y.shape[0]) if math.isfinite(y[j]) and math.isfinite(S[j, j])],
                    dtype=np.int64)
    q = keep.size
    if q == 0:
        return 0.0
    Sk = np.empty((q, q))
    a, b = np.empty(q), np.empty(q)
    for i in range(q):
        a[i], b[i] = y[keep[i]] - y_h[keep[i]], y[keep[i]] - y0[keep[i]]
        for j in range(q):
            Sk[i, j] = S[keep[i], keep[j]]
    Si = np.linalg.inv(Sk)
    return 0.5 * (b @ Si @ b - a @ Si @ a)


@njit(cache=True)
def cusum_step(g, active, y, Y_h, y0, S):
    """Page's CUSUM of each hypothesis one reading on (g (len(HYPOTHESES),) in place): the
    log-likelihood ratio of an active hypothesis added, the sum floored at 0."""
    for i in range(g.shape[0]):
        v = g[i] + (log_likelihood_ratio(y, Y_h[i], y0, S) if active[i] else 0.0)
        g[i] = v if v > 0.0 else 0.0   # noqa: FURB136 - Python max(0.0, v) exactly, NaN to 0


class FaultDetector:
    """CUSUM of each actuator hypothesis and the sensor offsets' range.

    Parameters
    ----------
    params : FaultParams
    bias_sd : (3,) array
        The prior standard deviation of each sensor's offset (degC, %RH, ppm).

    Learned state: ``g_`` the CUSUM of each hypothesis, ``u_stuck_`` the damper position the
    damper hypothesis holds, ``n_`` the readings seen,
    ``fan_prev_`` the fan factor at the last daily check, ``daily_`` that check's alarm.
    """

    def __init__(self, params: FaultParams | None = None, bias_sd=(0.29, 1.73, 57.7)) -> None:
        self.params, self.bias_sd = params or FaultParams(), np.asarray(bias_sd, float)
        self.reset()

    def reset(self) -> None:
        self.g_ = np.zeros(len(HYPOTHESES))
        self.u_stuck_ = math.nan
        self.n_ = 0
        self.fan_prev_ = math.nan
        self.daily_ = ""

    def update(self, y: np.ndarray, S: np.ndarray, Y_h: np.ndarray, y0: np.ndarray, u: np.ndarray,
               bias: np.ndarray) -> str:
        """The alarm after the readings y (N_Y,) with innovation covariance S, given the readings
        each hypothesis predicted (Y_h, y0; hypothesis_readings) for the command u of the step
        (''; or the suspected actuator or sensor, with the evidence)."""
        p = self.params
        self.n_ += 1
        if self.n_ <= p.warmup_steps:
            return ""
        active = np.array([u[0] > 0.05, abs(u[3] - self.u_stuck_) > p.min_du if math.isfinite(self.u_stuck_)
                           else False, u[2] > 0.05])
        cusum_step(self.g_, active, y, Y_h, y0, S)
        if self.g_[1] == 0.0 or not math.isfinite(self.u_stuck_):
            self.u_stuck_ = float(u[3])
        alarms = [f"{HYPOTHESES[i]} (CUSUM {self.g_[i]:.0f})" for i in range(len(HYPOTHESES))
                  if self.g_[i] > p.threshold]
        off = np.abs(bias) > p.bias_sigmas * self.bias_sd
        alarms += [f"sensor {SENSORS[j]} offset {bias[j]:+.3g}" for j in range(len(SENSORS)) if off[j]]
        if self.daily_:
            alarms.append(self.daily_)
        return "; ".join(alarms)

    def daily(self, f_fan: float, q_dist_kw: float, q_dist_sd_kw: float, fan_sd: float = 0.0) -> str:
        """The once-a-day check of what the estimator has absorbed (''; or the suspect): a heat
        the barn cannot have (the indoor temperature sensor drifting, or a heat source the model
        lacks) or the fans' capacity jumping (fans losing capacity if the heat balance agrees, the
        CO2 sensor drifting up if the heat balance needs a heat sink to agree; either, when the heat
        balance cannot tell yet). fan_sd: the fan factor's standard deviation: an estimate still
        learning moves by more than the jump, by less than three of its sd."""
        p, prev = self.params, self.fan_prev_
        self.fan_prev_ = float(f_fan)
        out = []
        if abs(q_dist_kw) > p.q_dist_sigmas * q_dist_sd_kw:
            out.append(f"sensor t_in_c drifting (or unmodelled heat {q_dist_kw:+.1f} kW)")
        if math.isfinite(prev) and prev - f_fan > max(p.fan_jump, 3.0 * fan_sd):   # a learning estimate moves
            out.append("sensor co2_ppm drifting up (fans seem to lose capacity against the heat balance)"
                       if q_dist_kw < -q_dist_sd_kw else
                       f"fans losing capacity or sensor co2_ppm drifting up ({prev:.2f} -> {f_fan:.2f} in a day)")
        self.daily_ = "; ".join(out)
        return self.daily_

    def get_state(self) -> dict:
        return {"g": self.g_.tolist(), "u_stuck": self.u_stuck_, "n": self.n_, "fan_prev": self.fan_prev_,
                "daily": self.daily_}

    def set_state(self, state: dict) -> None:
        self.g_ = np.asarray(state.get("g", np.zeros(len(HYPOTHESES))), float)
        self.u_stuck_ = float(state.get("u_stuck", math.nan))
        self.fan_prev_ = float(state.get("fan_prev", math.nan))
        self.daily_ = str(state.get("daily", ""))
        self.n_ = int(state.get("n", 0))


