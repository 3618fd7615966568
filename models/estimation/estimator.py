"""The barn estimator: what the twin learns of the barn it controls, from sensors, commands and
weather alone (never the plant's truth).

Each step the estimator corrects its prior with the indoor readings (:meth:`BarnEstimator.correct`,
before the controller decides: the controller sees the estimated state and model) and, once the
command is applied, predicts the next prior through the climate model (:meth:`predict`). The
filter is the compiled UKF of ukf.py; the estimate of each model factor comes with its standard
deviation. An estimate outside the physical range or with a collapsed covariance is refused: the
nominal model is used, the parameter restarts from its prior, and the estimate says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from models.climate import factors as fac
from models.climate import kernel as kn
from models.climate import psychrometrics as psy
from models.climate.gas_air import with_sources
from models.climate.herd_load import HerdLoad, herd_prefactor_w
from models.estimation import ukf
from models.estimation.faults import FaultDetector, FaultParams, hypothesis_readings

_S_PER_DAY = 86400.0


@dataclass(frozen=True)
class EstimatorParams:
    """Priors and noise of the barn estimator (sensor values: typical barn climate sensor
    specifications, as models.engine.uncertainty; factor prior: the model's uncertainty of
    +-20 % as a uniform distribution).

    sensor_sd: reading noise (degC, %RH, ppm); bias_half_width: prior of each sensor's offset,
    uniform (degC, %RH, ppm); factor_sd: prior standard deviation of every model factor (and the
    cap of its uncertainty); factor_walk_sd_day: how far each factor may move in a day (FACTOR_NAMES
    order); q_dist_sd_kw: prior of the unmodelled heat, kW, and q_dist_walk_kw_day its day-to-day
    change; bias_walk_day: the sensors' drift a day (degC, %RH, ppm); state_sd: the climate
    model's error per step (degC, degC, g/kg, ppm); sd_floor: a factor's standard deviation
    below this has collapsed (refused).
    """

    sensor_sd: tuple[float, float, float] = (0.3, 2.0, 50.0)
    bias_half_width: tuple[float, float, float] = (0.5, 3.0, 100.0)
    factor_sd: float = 0.2 / math.sqrt(3.0)
    factor_walk_sd_day: tuple[float, ...] = (0.005, 0.005, 0.005, 0.01, 0.005)
    q_dist_sd_kw: float = 3.0
    q_dist_walk_kw_day: float = 3.0
    bias_walk_day: tuple[float, float, float] = (0.02, 0.2, 5.0)
    state_sd: tuple[float, float, float, float] = (0.1, 0.02, 0.05, 20.0)
    sd_floor: float = 1e-3


@dataclass(frozen=True)
class Estimate:
    """One step's estimate: the climate state (4,) STATE_NAMES, the model factors (N_F,) with
    their standard deviations, the unmodelled heat (W), the sensor biases (degC, %RH, ppm),
    whether the model is used (``valid``; else the nominal one) and why not (``refused``), the
    last innovation (N_Y,) and its covariance, the fault alarm ('' none: the suspected actuator
    or sensor) and the calibrated kernel constants."""

    x: np.ndarray
    factors: np.ndarray
    sd: np.ndarray
    q_dist_w: float
    bias: np.ndarray
    valid: bool
    refused: str
    innovation: np.ndarray
    innovation_cov: np.ndarray
    fault: str = ""
    constants: np.ndarray | None = field(repr=False, default=None)

    @property
    def herd_factor(self) -> float:
        return float(self.factors[-1]) if self.valid else 1.0

    def as_record(self) -> dict[str, float]:
        """est_f_<name> and est_sd_f_<name> of every factor, est_q_dist_w, est_bias_<sensor>."""
        out = {f"est_f_{n}": float(v) for n, v in zip(fac.FACTOR_NAMES, self.factors, strict=True)}
        out.update({f"est_sd_f_{n}": float(v) for n, v in zip(fac.FACTOR_NAMES, self.sd, strict=True)})
        out["est_q_dist_w"] = float(self.q_dist_w)
        out.update({f"est_{n}": float(v) for n, v in zip(ukf.Z_NAMES[ukf.Z_B0:], self.bias, strict=True)})
        out.update(fault_alarm=int(bool(self.fault)), fault_reason=self.fault)
        return out


class BarnEstimator:
    """Joint state, parameter, disturbance and sensor-bias estimation for one barn.

    Parameters
    ----------
    spec : BarnSpec
        The nominal barn (the barn file the controller's model uses).
    dt_s : float
        Step length, s.
    params : EstimatorParams

    Learned state (``get_state``/``set_state``): ``z_`` (N_Z,) the augmented state, ``P_`` its
    covariance, ``prior_`` whether a predicted prior waits for the next readings, ``estimate_``,
    ``alarms_`` (steps with a fault alarm, the first alarm) since :meth:`take_alarms`.
    """

    def __init__(self, spec, dt_s: float = 300.0, params: EstimatorParams | None = None,
                 faults: FaultParams | None = None) -> None:
        self.spec, self.dt_s, self.params = spec, float(dt_s), params or EstimatorParams()
        self.faults = FaultDetector(faults, np.asarray(self.params.bias_half_width) / math.sqrt(3.0))
        self._k0 = kn.spec_constants(spec)
        self._aux = fac.nominal_aux(spec)
        self._Q, self._var_max, self._P0 = _noise(self.params, self.dt_s)
        self._R = np.diag(np.square(self.params.sensor_sd))
        self._steps_per_day = max(1, round(_S_PER_DAY / self.dt_s))
        self.reset()

    def reset(self) -> None:
        """Forget the barn: nominal factors, prior covariance, no state yet."""
        self.z_: np.ndarray | None = None
        self.P_ = self._P0.copy()
        self.prior_ = False
        self.estimate_: Estimate | None = None
        self._Y: np.ndarray | None = None
        self._hyp: tuple | None = None
        self.alarms_: list = [0, ""]
        self.faults.reset()

    def correct(self, obs):
        """The observation the controller sees: its state the estimate, ``extra["estimate"]``
        the Estimate; the readings are obs.t_in_c, obs.rh_in_pct, obs.co2_ppm (NaN: missing)."""
        y = np.array([obs.t_in_c, obs.rh_in_pct, obs.co2_ppm], float)
        p_pa = float(obs.w[4]) * 100.0
        if self.z_ is None:
            if not (math.isfinite(y[0]) and math.isfinite(y[1]) and math.isfinite(y[2])):
                return obs
            self.z_ = _initial_z(y, p_pa)
        elif self.prior_:
            self.z_, self.P_, nu, S = ukf.correct(self.z_, self.P_, self._Y, y, self._R, p_pa)
            self.prior_ = False
            alarm = self._detect(y, S)
            self.estimate_ = self._estimate(nu, S, alarm)
            if self.estimate_.fault:
                self.alarms_[0] += 1
                self.alarms_[1] = self.alarms_[1] or self.estimate_.fault
        if self.estimate_ is None:
            self.estimate_ = self._estimate(np.full(3, np.nan), np.full((3, 3), np.nan))
        est = self.estimate_
        extra = {k: v for k, v in obs.extra.items() if k != "true"}   # the plant's truth stays out
        return obs.with_(x=est.x, extra=extra | {"estimate": est})

    def predict(self, u: np.ndarray, w: np.ndarray, load: HerdLoad) -> None:
        """The prior of the next step: the command u (5,) applied under the outdoor air w (5,)
        with the herd ``load``."""
        if self.z_ is None:
            return
        lo, hi = fac.FACTOR_RANGE
        u, w = np.asarray(u, float), np.asarray(w, float)
        pref, cigr = float(herd_prefactor_w(load)), load.hp_total_w_per_head is None
        stuck = self.faults.u_stuck_ if math.isfinite(self.faults.u_stuck_) else float(u[3])
        k0 = with_sources(self._k0, load.gas)   # the manure's CO2 in the CO2 balance (gas layer)
        Y_h, y0, self.z_, self.P_, self._Y = _prior(self.z_, self.P_, self._Q, self._var_max, u, stuck, w, k0,
                                                    self._aux, pref, cigr, self.dt_s, lo, hi,
                                                    self.faults.params.fan_factor, float(w[4]) * 100.0)
        self._hyp = (Y_h, y0, u)
        self.prior_ = True

    def _detect(self, y: np.ndarray, S: np.ndarray) -> str:
        """The fault alarm of this step's readings; a fan bank found weaker is planned with
        from now on (its factor the hypothesis', its uncertainty the prior's)."""
        if self._hyp is None:
            return ""
        Y_h, y0, u = self._hyp
        if self.faults.n_ % self._steps_per_day == self._steps_per_day - 1:   # the day's last reading
            i = ukf.Z_F0
            self.faults.daily(float(self.z_[i]), float(self.z_[ukf.Z_QD]), self.params.q_dist_sd_kw,
                              math.sqrt(max(self.P_[i, i], 0.0)))
        alarm = self.faults.update(y, S, Y_h, y0, u, self.z_[ukf.Z_B0:])
        if self.faults.g_[0] > self.faults.params.threshold:
            i = ukf.Z_F0
            self._restart(i, self.z_[i] * self.faults.params.fan_factor)
            self.faults.g_[0] = 0.0
        return alarm

    def _estimate(self, nu: np.ndarray, S: np.ndarray, alarm: str = "") -> Estimate:
        """The Estimate of the posterior; a refused factor restarts from its prior."""
        z = self.z_
        lo, hi = fac.FACTOR_RANGE
        f, sd, bad, x, k = _posterior(z, self.P_, self._k0, self._aux, lo, hi, self.params.sd_floor)
        why = ""
        if bad.any():
            why, k = _refusal(f, sd, self.params.sd_floor), None
            for i in ukf.Z_F0 + np.flatnonzero(bad):
                self._restart(i, 1.0)
        fault = "; ".join(a for a in (alarm, f"estimate refused: {why}" if why else "") if a)
        return Estimate(x, f, sd, float(z[ukf.Z_QD] * 1000.0), z[ukf.Z_B0:].copy(), not why, why, nu, S,
                        fault, k)

    def _restart(self, i: int, value: float) -> None:
        """Factor ``i`` (an index into z) restarted at ``value`` with its prior uncertainty and no
        correlation (a refused estimate at nominal, a faulty fan bank at the degraded capacity)."""
        self.P_[i, :] = 0.0
        self.P_[:, i] = 0.0
        self.P_[i, i] = self._P0[i, i]
        self.z_[i] = value

    def take_alarms(self) -> tuple[int, str]:
        """(steps with an alarm, the first alarm) since the last call, and start counting again."""
        n, first = self.alarms_
        self.alarms_ = [0, ""]
        return int(n), str(first)

    def get_state(self) -> dict:
        """The filter as plain data (checkpoints, the edge journal)."""
        hyp = None if self._hyp is None else [np.asarray(a).tolist() for a in self._hyp]
        return {"z": None if self.z_ is None else self.z_.tolist(), "P": self.P_.tolist(),
                "prior": bool(self.prior_), "Y": None if self._Y is None else self._Y.tolist(),
                "hyp": hyp, "faults": self.faults.get_state(), "alarms": list(self.alarms_)}

    def set_state(self, state: dict) -> None:
        """Restore what get_state returned."""
        self.z_ = None if state.get("z") is None else np.asarray(state["z"], float)
        self.P_ = np.asarray(state["P"], float)
        self.prior_ = bool(state.get("prior", False))
        self._Y = None if state.get("Y") is None else np.asarray(state["Y"], float)
        self._hyp = None if state.get("hyp") is None else tuple(np.asarray(a, float) for a in state["hyp"])
        self.faults.set_state(state.get("faults", {}))
        self.alarms_ = list(state.get("alarms", [0, ""]))
        self.estimate_ = None


@njit(cache=True)
def _prior(z, P, Q, var_max, u, u_stuck, w, k0, aux, pref, cigr, dt, lo, hi, fan_factor, p_pa):
    """The step's prior in one call: the readings each fault hypothesis predicts from the
    posterior z (faults.hypothesis_readings), then the UKF prior (z, P bounded, sigma points)."""
    Y_h, y0 = hypothesis_readings(z, u, u_stuck, w, k0, aux, pref, cigr, dt, lo, hi, fan_factor, p_pa)
    zm, Pm, Y = ukf.predict(z, P, Q, u, w, k0, aux, pref, cigr, dt, lo, hi)
    return Y_h, y0, zm, ukf.bound_covariance(Pm, var_max), Y


@njit(cache=True)
def _posterior(z, P, k0, aux, lo, hi, sd_floor):
    """(factors, their sd, which are refused (outside lo..hi or sd below the floor), the climate
    state (4,) in SI, the calibrated kernel constants (N_K,)) of the posterior z, P."""
    n = fac.N_F
    f, sd, bad = np.empty(n), np.empty(n), np.empty(n, np.bool_)
    for j in range(n):
        f[j] = z[ukf.Z_F0 + j]
        v = P[ukf.Z_F0 + j, ukf.Z_F0 + j]
        sd[j] = math.sqrt(0.0 if v < 0.0 else v)   # noqa: FURB136 - NaN stays NaN, as np.maximum
        bad[j] = f[j] < lo or f[j] > hi or sd[j] < sd_floor
    x = np.array([z[0], z[1], z[2] * 1e-3, z[3]])
    k = np.empty(kn.N_K)
    fac.scale_into(k0, aux, f, z[ukf.Z_QD] * 1000.0, k)
    return f, sd, bad, x, k


def estimator_params(**changes) -> EstimatorParams:
    """The estimator's priors for the barn's sensors: the noise and offsets of
    models.engine.uncertainty (the sensors' specification, not a drawn value)."""
    from models.engine.uncertainty import SENSOR_BIAS_MAX, SENSOR_SIGMA

    names = ("t_in_c", "rh_in_pct", "co2_ppm")
    return EstimatorParams(sensor_sd=tuple(SENSOR_SIGMA[n] for n in names),
                           bias_half_width=tuple(SENSOR_BIAS_MAX[n] for n in names), **changes)


def _refusal(f: np.ndarray, sd: np.ndarray, floor: float) -> str:
    """Why an estimate cannot be used ('' if it can)."""
    lo, hi = fac.FACTOR_RANGE
    out = [f"f_{n} {v:.2f} outside {lo}-{hi}" for n, v in zip(fac.FACTOR_NAMES, f, strict=True) if not lo <= v <= hi]
    out += [f"sd of f_{n} collapsed ({s:.1e})" for n, s in zip(fac.FACTOR_NAMES, sd, strict=True) if s < floor]
    return "; ".join(out)


def _initial_z(y: np.ndarray, p_pa: float) -> np.ndarray:
    """The augmented state at the first readings: the climate read as is (structure at the air
    temperature), nominal factors, no disturbance, no bias."""
    z = np.zeros(ukf.N_Z)
    w = float(psy.humidity_ratio(y[0], min(max(y[1], 0.0), 100.0), p_pa))
    z[:4] = (y[0], y[0], w * 1e3, y[2])
    z[ukf.Z_F0:ukf.Z_F0 + fac.N_F] = 1.0
    return z


def _noise(p: EstimatorParams, dt_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Q per step, the variance caps (NaN: none), the prior covariance P0)."""
    day = dt_s / _S_PER_DAY
    bias_sd = np.asarray(p.bias_half_width) / math.sqrt(3.0)
    q = np.concatenate([np.square(p.state_sd), np.square(p.factor_walk_sd_day) * day,
                        [p.q_dist_walk_kw_day ** 2 * day], np.square(p.bias_walk_day) * day])
    p0 = np.concatenate([[1.0, 4.0, 0.5, 200.0 ** 2], np.full(fac.N_F, p.factor_sd ** 2),
                         [p.q_dist_sd_kw ** 2], np.square(bias_sd)])
    cap = np.full(ukf.N_Z, np.nan)
    cap[ukf.Z_F0:] = p0[ukf.Z_F0:]
    return np.diag(q), cap, np.diag(p0)
