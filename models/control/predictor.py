"""Adapter from the climate model's batched rollout to the arrays the MPC cost terms take.

One barn model, two roles (as in do-mpc): the plant and the MPC prediction both call
models.climate (mechanistic simulator or its QLPV surrogate, same rollout signature,
docs/barn-model.md). Only this module knows that API; the controllers see a Prediction.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from models.control.vent_need import required_vent_frac
from models.gas.constants import NH3_LIMIT_PPM


class Prediction(NamedTuple):
    """Predicted trajectories over steps 1..H for N candidates.

    t_in_c, rh_pct, thi, co2_ppm: (N, H); energy_kwh: (N, H, 4) final energy per step by kind
    (fan electricity, heater fuel/electricity, cooler pump, lights) - cost.ENERGY_KINDS.
    X: the raw state trajectory (N, H+1, nx); water_l: pad water per step (N, H), litres;
    air_ms: air speed at the animals (N, H), m/s; flow_m3h, w_sup: the supply air flow (m3/h)
    and humidity ratio (kg/kg) per step (N, H), the gas layer's inputs (None: not predicted).
    """

    t_in_c: np.ndarray
    rh_pct: np.ndarray
    thi: np.ndarray
    co2_ppm: np.ndarray
    energy_kwh: np.ndarray
    X: np.ndarray
    water_l: np.ndarray
    air_ms: np.ndarray
    flow_m3h: np.ndarray | None = None
    w_sup: np.ndarray | None = None


def flows_energy_kwh(flows) -> np.ndarray:
    """(…, 4) final energy per step from StepFlows: fan, heater fuel (LHV), cooler pump, lights."""
    return np.stack([flows.e_fan_kwh, flows.fuel_kwh, flows.e_cool_kwh, flows.e_light_kwh], axis=-1)


class ClimatePredictor:
    """rollout(x0, U (N,H,5), W (H,5), load) -> Prediction, through models.climate.

    kind: 'mechanistic' (models.climate.simulator.rollout) or 'qlpv'
    (models.climate.qlpv.rollout, same signature). Also answers vent_need(observation): the
    ventilation fraction air quality needs (vent_need.py), used by the safety filter and the
    conflict term. ``calibrates``: whether the rollout takes an estimator's calibrated barn (the
    mechanistic model's kernel constants); the QLPV surrogate is identified on the nominal barn
    and plans on it from the estimated state.
    """

    def __init__(self, spec, kind: str = "mechanistic", dt_s: float = 300.0,
                 co2_target_ppm: float = 2500.0, rh_target_pct: float = 80.0, u_vent_min: float = 0.1,
                 qlpv_model=None, nh3_target_ppm: float = NH3_LIMIT_PPM - 2.0) -> None:
        from models.climate import psychrometrics as psy
        from models.climate import simulator

        self._psy, self._simulator = psy, simulator
        self.spec, self.kind, self.dt_s = spec, kind, float(dt_s)
        self.co2_target_ppm, self.rh_target_pct, self.u_vent_min = co2_target_ppm, rh_target_pct, u_vent_min
        self.nh3_target_ppm = float(nh3_target_ppm)
        self._need_cache: tuple = (None, 0.0)
        self.calibrates = kind == "mechanistic"
        if kind == "mechanistic":
            # the compiled rollout also returns RH and THI after each step (one loop)
            self._rollout = lambda x0, U, W, load, model=None: simulator.rollout(
                x0, U, W, load, spec, self.dt_s, indices=True,
                **({} if model is None else {"herd_factor": model.herd_factor, "constants": model.constants}))
        elif kind == "qlpv":
            from models.climate import qlpv

            self._rollout = _qlpv_rollout(qlpv, spec, self.dt_s, qlpv_model)
        else:
            raise ValueError(f"ClimatePredictor: unknown kind {kind!r} (mechanistic | qlpv)")

    def rollout(self, x0, U, W, load, model=None) -> Prediction:
        """The Prediction of U from x0; ``model``: an estimator's calibrated barn (its kernel
        ``constants`` and ``herd_factor``; the mechanistic model only), None: the nominal spec."""
        if model is None:
            out = self._rollout(np.asarray(x0, float), U, np.asarray(W, float), load)
        else:
            if not self.calibrates:
                raise ValueError("a calibrated model needs the mechanistic predictor")
            out = self._rollout(np.asarray(x0, float), U, np.asarray(W, float), load, model)
        X, flows = out[0], out[1]
        Xs = X[:, 1:, :]
        if len(out) == 4:
            rh, thi = out[2], out[3]
        else:
            # RH and THI as models.climate.simulator.derived computes them (site pressure from W,
            # NRC 1971 THI), without the dew point the cost terms do not need
            W = np.asarray(W, float)
            p = W[..., 4] * 100.0
            p = np.where(np.isfinite(p) & (p > 0), p, self.spec.p_site_pa)
            rh = self._psy.relative_humidity(Xs[..., 0], Xs[..., 2], p)
            thi = self._psy.thi_nrc(Xs[..., 0], rh)
        air = self._simulator.air_speed_ms(np.asarray(flows.vent_m3h) / 3600.0, self.spec)
        gas = getattr(load, "gas", None) is not None   # the gas layer's inputs only where it runs
        return Prediction(Xs[..., 0], rh, thi, Xs[..., 3], flows_energy_kwh(flows), X, flows.water_l, air,
                          np.asarray(flows.vent_m3h) if gas else None, np.asarray(flows.w_supply_kgkg) if gas else None)

    def vent_need(self, obs) -> float:
        """Cached per observation object (the MPC cost and the safety filter both ask)."""
        if self._need_cache[0] is obs:
            return self._need_cache[1]
        v = self._vent_need(obs)
        self._need_cache = (obs, v)
        return v

    def _vent_need(self, obs) -> float:
        x = np.asarray(obs.x, float)
        t_in = obs.t_in_c if math.isfinite(obs.t_in_c) else float(x[0])
        w = np.asarray(obs.w, float)
        need = required_vent_frac(self.spec, obs.load, t_in, float(w[0]), float(w[1]),
                                  self.co2_target_ppm, self.rh_target_pct, self.u_vent_min,
                                  p_pa=float(w[4]) * 100.0)
        est = obs.extra.get("estimate")
        if est is not None and est.valid:   # the estimated herd's production through the estimated fans
            need = need * est.herd_factor / float(est.factors[0])
        # CO2 feedback: at (quasi) steady state G = V (C - C_out), so when the measured CO2 is
        # above target (production under-predicted: activity, heater, sensor offset) the current
        # ventilation scaled by (C - C_out)/(C_target - C_out) is what reaches the target.
        co2 = obs.co2_ppm if math.isfinite(obs.co2_ppm) else float(x[3])
        c_out = self.spec.air.co2_outdoor_ppm
        if math.isfinite(co2) and co2 > self.co2_target_ppm:
            u_v = float(np.nan_to_num(obs.u_prev.u_vent, nan=0.0))
            ratio = min(3.0, (co2 - c_out) / max(self.co2_target_ppm - c_out, 1.0))
            need = max(need, u_v * ratio)
        # the same feedback on the ammonia reading (its source rises with the air speed, so the
        # ratio is a lower bound of the ventilation that reaches the target)
        nh3 = obs.nh3_ppm
        if math.isfinite(nh3) and nh3 > self.nh3_target_ppm:
            u_v = float(np.nan_to_num(obs.u_prev.u_vent, nan=0.0))
            need = max(need, max(u_v, self.u_vent_min) * min(3.0, nh3 / self.nh3_target_ppm))
        return float(min(1.0, need))


def _qlpv_rollout(qlpv, spec, dt_s, model):
    """Bind the QLPV rollout whatever its exact signature (with or without a model object)."""
    import inspect

    fn = qlpv.rollout
    params = list(inspect.signature(fn).parameters)
    if model is None and hasattr(qlpv, "default_model"):
        model = qlpv.default_model(spec)
    if model is not None and ("model" in params or "qlpv" in params or "surrogate" in params):
        key = next(p for p in ("model", "qlpv", "surrogate") if p in params)
        return lambda x0, U, W, load: fn(x0, U, W, load, spec, dt_s, **{key: model})
    return lambda x0, U, W, load: fn(x0, U, W, load, spec, dt_s)
