"""Candidate-set bio-aware MPC: the system's own method (the inner loop of the source paper:
Amiri (2026), "A Trans-Domain Digital Twin for Bio-Aware Control of Climate and Energy in
Cattle Fattening Barns Using Single-Episode Optimizer Learning", arXiv preprint, code archive
doi:10.5281/zenodo.21877123).

Each step: build U_t (candidates.py, ramp limits and dwell built in), roll every candidate held
over the horizon through the predictor in ONE batched call, score
J = a_c C_comfort + a_e C_energy + a_s C_safety + a_f C_conflict + a_sw C_switching - b B_bio
(cost.py), drop candidates that break a hard limit (if any candidate keeps them all), take the
argmin (ties -> the 'hold' row), then the safety filter. Guidance only moves weights, band,
thermoneutral zone and priors; the MPC issues the command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from models.climate.gas_air import N_GAS, with_sources
from models.climate.herd_load import herd_prefactor_w
from models.climate.kernel import spec_constants
from models.control import decision_kernel as dk
from models.control.base import ControllerBase
from models.control.bioeconomic import GrowthPricer, growth_and_welfare_eur, tariff_of, water_eur
from models.control.candidates import ActuatorMemory, CandidateConfig, build_candidates
from models.control.command import (
    I_COOL,
    I_DAMPER,
    I_HEAT,
    I_LIGHT,
    I_VENT,
    N_U,
    Command,
    Guidance,
    Observation,
)
from models.control.cost import (
    CostWeights,
    SafetyLimits,
    SwitchingWeights,
    Tariff,
    bio_benefit,
    comfort_cost,
    conflict_cost,
    energy_cost,
    safety_cost,
    switching_cost,
    total_cost,
)
from models.control.gas_cost import (
    carbon_eur,
    gas_rollout,
    gas_start,
    nh3_violation,
    rows_near_limit,
)
from models.control.predictor import ClimatePredictor, Prediction
from models.control.prices import Prices
from models.control.safety import SafetyFilter, SafetyParams

#: the actuators the switching term scores (vent, heat, cool; the damper follows ventilation)
_SWITCH_ACTS = np.array([I_VENT, I_HEAT, I_COOL], dtype=np.int64)
_NO_GRIDS = (np.zeros(2), np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), np.zeros(4))
_NO_LIMITS = np.zeros((0, N_U))
_NO_GAS, _NO_GAS_STATE = np.zeros(0), np.zeros(N_GAS)   # the compiled decision without a gas layer


@dataclass(frozen=True)
class LightSchedule:
    """Lights on from on_h to off_h local time (16L:8D photoperiod is common for growing bulls)."""

    on_h: float = 6.0
    off_h: float = 22.0
    level: float = 1.0

    def at(self, hour_local: float) -> float:
        h = hour_local % 24.0
        on = self.on_h <= h < self.off_h if self.on_h <= self.off_h else (h >= self.on_h or h < self.off_h)
        return self.level if on else 0.0


OBJECTIVES = ("bioeconomic", "climate", "paper")
#: the hysteresis band of the EUR objectives, EUR per decision: a candidate that moves an actuator
#: by more than the 2 % deadband must beat holding by ``change``; a reversal pays the fading
#: reversal band on top (MPCParams.reversal_eur, reversal_band); a decision threshold, not a
#: cost the margin pays (docs/actuators.md "Smooth moves")
HYSTERESIS_EUR = SwitchingWeights(change=0.05, sudden=0.0, reversal=0.0, tv=0.0, eps=0.02)
#: the reference weights: a guidance or tuner multiplier of 1 leaves an EUR term as priced
REFERENCE_WEIGHTS = CostWeights()


@dataclass(frozen=True)
class MPCParams:
    """Configuration of the candidate-set MPC.

    use_bio: include B_bio (False for B1). fixed_guidance: if set, the guidance passed to
    decide() is ignored and this one used (B1: fixed band, fixed weights). growth_feedback:
    flag the episode reads to decide whether the growth layer's guidance is fed (B2/B3).
    prior_gain: fraction of range the context priors vent_bias/heat_bias move the lattice
    centre; prior_weight: tilt of J toward the prior direction (per unit of move).
    vent_heat_gain: how strongly lambda_vent_heat rescales heating price vs conflict weight.
    objective: 'bioeconomic' (EUR: energy, water, lost growth, welfare, wear; B2/B3),
    'climate' (EUR: energy, water, wear and the fixed band at its value; B1) or 'paper' (the
    source paper's weighted sum of comfort, energy, safety, conflict, switching and B_bio).
    prices: the price scenario of the EUR objectives (Guidance.prices, when given, takes over);
    co2_margin_ppm: the hard CO2 limit of the EUR objectives lies this far below
    SafetyLimits.co2_hard_ppm (the plant-model gap); nh3_margin_ppm: the NH3 hard limit of
    every objective lies this far below SafetyLimits.nh3_hard_ppm (the sensor's noise);
    prior_eur: EUR per unit move toward the context prior (the EUR objectives' prior tilt).
    switching: the paper objective's switching weights; hysteresis: the EUR objectives' band
    (HYSTERESIS_EUR); wear_eur_cycle: the wear of one cycle of each actuator, EUR (its part's
    price over its cycle life: models/climate/actuators.py), priced in the EUR objectives;
    reversal_eur / reversal_memory_s: the band a reversal must beat, EUR, fading with the time
    since the actuator's last move (time constant, s): a quick back-and-forth is held off, the
    day's slow rise and fall is not (docs/actuators.md "Smooth moves").
    tail_hours: hours of look-ahead beyond the fine horizon, rolled only while the observation's
    power schedule (Observation.u_max: grid events) limits an actuator within them (see
    CandidateMPC); 0 or no event ahead: the fine horizon alone. 8 h: on the Qazvin hot week
    with a 12-16 h shed (bench/bench_grid.py) the hours at THI >= 79 fell with the tail up to
    8 h and little after it (it then reaches the event from 03:00, the night's coolest hours).
    """

    horizon_steps: int = 12
    dt_s: float = 300.0
    weights: CostWeights = field(default_factory=CostWeights)
    candidates: CandidateConfig = field(default_factory=CandidateConfig)
    switching: SwitchingWeights = field(default_factory=SwitchingWeights)
    hysteresis: SwitchingWeights = field(default_factory=lambda: HYSTERESIS_EUR)
    wear_eur_cycle: tuple[float, ...] = (0.0,) * N_U
    reversal_eur: float = 0.5
    reversal_memory_s: float = 10800.0
    limits: SafetyLimits = field(default_factory=SafetyLimits)
    tariff: Tariff = field(default_factory=Tariff)
    lights: LightSchedule = field(default_factory=LightSchedule)
    use_bio: bool = True
    fixed_guidance: Guidance | None = None
    growth_feedback: bool = True
    prior_gain: float = 0.1
    prior_weight: float = 0.2
    vent_heat_gain: float = 0.5
    hard_penalty: float = 1e3
    objective: str = "bioeconomic"
    prices: Prices = field(default_factory=Prices)
    co2_margin_ppm: float = 200.0
    nh3_margin_ppm: float = 2.0
    prior_eur: float = 0.5
    tail_hours: int = 8

    def __post_init__(self) -> None:
        if self.horizon_steps < 1:
            raise ValueError("MPCParams.horizon_steps must be >= 1")
        if self.tail_hours < 0:
            raise ValueError("MPCParams.tail_hours must be >= 0")
        if self.dt_s <= 0:
            raise ValueError("MPCParams.dt_s must be > 0")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"MPCParams.objective must be one of {OBJECTIVES}, got {self.objective!r}")

    @property
    def tail_steps(self) -> int:
        """Steps of the look-ahead tail (tail_hours at dt_s)."""
        return int(self.tail_hours) * max(1, round(3600.0 / self.dt_s))


def effective_weights(w: CostWeights, g: Guidance, use_bio: bool) -> CostWeights:
    """Base weights times the guidance multipliers (the only way guidance reaches J's weights)."""
    return w.scaled(a_c=g.lambda_comfort * g.comfort_weight_adj, a_e=g.lambda_energy,
                    b_bio=(g.beta_bio if use_bio else 0.0))


def money_total(terms: dict[str, np.ndarray], w: CostWeights) -> np.ndarray:
    """J in EUR (N,): each EUR term times its multiplier (the effective weight over the
    reference weight: guidance x tuner), energy and water by a_e, lost growth by b_bio,
    welfare and band by a_c, wear by a_sw."""
    r = REFERENCE_WEIGHTS
    return (w.a_e / r.a_e * terms["energy"] + w.b_bio / r.b_bio * terms["growth"]
            + w.a_c / r.a_c * (terms["welfare"] + terms["comfort"]) + w.a_sw / r.a_sw * terms["switching"])


def planned_limits(obs: Observation, p: MPCParams) -> np.ndarray | None:
    """(horizon_steps + tail_steps, 5) the power limits the plan keeps (the observation's
    schedule, its last row held), or None when the plan has no tail: tail_hours 0, no schedule,
    or full power throughout."""
    if p.tail_steps == 0 or obs.u_max is None:
        return None
    n = p.horizon_steps + p.tail_steps
    lim = np.asarray(obs.u_max, float)
    if lim.shape[0] < n:
        lim = np.vstack([lim, np.repeat(lim[-1:], n - lim.shape[0], axis=0)])
    lim = np.ascontiguousarray(lim[:n])
    return None if bool(np.all(lim >= 1.0)) else lim


def _fine(pred: Prediction, n: int) -> tuple[np.ndarray, ...]:
    """(T, CO2, RH, THI) over the first n steps (the fine horizon the hard limits hold on)."""
    return tuple(a[:, :n] if a.shape[1] > n else a for a in (pred.t_in_c, pred.co2_ppm, pred.rh_pct, pred.thi))


def _model(obs: Observation, predictor):
    """The estimator's calibrated model of the barn in the observation (models.estimation), or
    None: the predictor's nominal barn (also for a predictor that takes no calibration, the QLPV
    surrogate: it plans from the estimated state on the barn it was identified on)."""
    est = obs.extra.get("estimate")
    if est is None or not est.valid or not getattr(predictor, "calibrates", True):
        return None
    return est


def _horizon_weather(obs: Observation, H: int) -> np.ndarray:
    """The forecast rows of the observation, the last one held to fill an H-step horizon."""
    W = np.asarray(obs.W, float)
    if W.shape[0] < H:
        W = np.vstack([W, np.repeat(W[-1:], H - W.shape[0], axis=0)])
    return W


class CandidateMPC(ControllerBase):
    """decide(observation, guidance) -> Command, with a predictor that answers
    ``rollout(x0, U (N,H,5), W (H,5), load) -> Prediction`` (models/control/predictor.py).

    Grid events (pre-cooling on the barn's thermal mass): while the observation's power schedule
    limits an actuator within ``tail_hours`` of the fine horizon, every candidate is rolled over
    the fine horizon and the tail at the same 5-minute step, held as it is (the move blocking of
    the fine horizon, extended) but capped at each step by the schedule (fans, pads and lights
    at the generator's share of their power, or off, during the event). So a candidate is scored
    on what it leaves in the air and the structure when the power goes, through the event and
    after it. Holding the candidate (rather than a fixed ventilation rule) adds no rule of its
    own to tune and keeps one block structure; its bias (a morning command judged as if kept
    until the event) errs towards cooling early, the side a pre-cooling plan should err on. The
    conflict term and the hard limits stay on the fine horizon: the tail is priced (energy,
    growth, welfare), not constrained, since during a cut without a generator no command keeps
    the limits and a constraint violated by every candidate would rank them by the penalty's
    scaling rather than by their cost. When the plan predicts a hard limit crossed on a limited
    step, the safety filter raises its alarm instead (SafetyFilter.event_alarm).

    Run state: ``memory_`` (steps since each actuator changed, direction of its last change),
    ``multipliers_`` (the tuner's weight multipliers in force), ``last_`` (the chosen
    candidate's cost terms, its index and the full prediction).
    """

    name = "mpc"
    has_cost = True

    def __init__(self, predictor, params: MPCParams | None = None,
                 safety: SafetyFilter | None = None, name: str | None = None, compiled: bool = True) -> None:
        self.predictor = predictor
        self.params = params or MPCParams()
        self.compiled = compiled
        self.safety = safety if safety is not None else SafetyFilter(
            SafetyParams(), vent_need=getattr(predictor, "vent_need", None))
        if name:
            self.name = name
        self._cand_cache: tuple | None = None
        self._ew_cache: tuple | None = None
        self._pricer_cache: tuple | None = None
        self._prm_cache: tuple | None = None
        self._shift_cache: tuple | None = None
        self._grids_cache: tuple | None = None
        self.reset()

    def reset(self) -> None:
        self.safety.reset()
        self.memory_ = ActuatorMemory()
        self.multipliers_: dict[str, float] | None = None
        self._p = self.params
        self.last_: dict = {}

    def set_weight_multipliers(self, multipliers: dict[str, float] | None) -> None:
        """Cost weights = the parameters' weights scaled by ``multipliers`` (a_c, a_e, a_sw,
        b_bio; None restores the parameters' own)."""
        if multipliers == self.multipliers_ and multipliers is not None:
            return
        self.multipliers_ = None if multipliers is None else dict(multipliers)
        self._p = self.params if multipliers is None else replace(
            self.params, weights=self.params.weights.scaled(**multipliers))

    def effective_weights(self, guidance: Guidance | None) -> CostWeights:
        """The weights J uses under ``guidance``: parameters x multipliers x guidance."""
        return effective_weights(self._p.weights, self.effective_guidance(guidance), self._p.use_bio)

    def get_state(self) -> dict:
        return {"memory": self.memory_.to_dict(), "safety": self.safety.get_state()}

    def set_state(self, state: dict) -> None:
        self.safety.set_state(state.get("safety", {}))
        m = state["memory"]
        self.memory_.steps_since_change = np.asarray(m["steps_since_change"], dtype=np.int64)
        self.memory_.last_dir = np.asarray(m["last_dir"], dtype=float)

    @property
    def forecast_steps(self) -> int:
        """Forecast rows a decision reads (the fine horizon and the tail)."""
        return self.params.horizon_steps + self.params.tail_steps

    def observe_applied(self, u_prev: np.ndarray, u_applied: np.ndarray) -> None:
        """Count a command applied without a decision (a fallback) in the actuator memory."""
        self.memory_.update(u_prev, u_applied)

    def _candidates(self, u_prev: np.ndarray, cfg, shift: np.ndarray, light: float) -> np.ndarray:
        """build_candidates, memoised on everything it reads (u_prev, the dwell mask, the prior
        shift, the light level, the config object): the lattice repeats while the command holds
        (~90 % of decisions). Returns a fresh copy (decide edits it)."""
        ssc = self.memory_.steps_since_change
        key = (u_prev.tobytes(), (np.asarray(ssc) < cfg.dwell).tobytes(), shift.tobytes(), light)
        c = self._cand_cache
        if c is not None and c[0] is cfg and c[1] == key:
            return c[2].copy()
        U = build_candidates(u_prev, cfg, ssc, shift, light=light)
        self._cand_cache = (cfg, key, U.copy())
        return U

    def _shift(self, gain: float, vent_bias: float, heat_bias: float) -> np.ndarray:
        """The prior's shift of the lattice centre (5,), kept while the guidance holds (read only)."""
        sv, sh = gain * vent_bias, gain * heat_bias
        key = (sv, sh, math.copysign(1.0, sv), math.copysign(1.0, sh))   # a signed zero apart too
        c = self._shift_cache
        if c is None or c[0] != key:
            shift = np.zeros(N_U)
            shift[I_VENT], shift[I_HEAT] = sv, sh
            c = self._shift_cache = (key, shift)
        return c[1]

    def effective_guidance(self, guidance: Guidance | None) -> Guidance:
        if self.params.fixed_guidance is not None:
            return self.params.fixed_guidance
        return guidance if guidance is not None else Guidance()

    def score(self, obs: Observation, g: Guidance, U: np.ndarray) -> tuple[np.ndarray, dict]:
        """J (N,) and the term arrays for candidate commands U (N, 5) held over the horizon."""
        p = self._p
        lim = planned_limits(obs, p)
        H = p.horizon_steps if lim is None else lim.shape[0]
        W = _horizon_weather(obs, H)
        Ufull = (np.broadcast_to(U[:, None, :], (U.shape[0], H, N_U)) if lim is None
                 else np.minimum(U[:, None, :], lim[None]))
        pred = self.predictor.rollout(np.asarray(obs.x, float), Ufull, W[:H], obs.load,
                                      model=_model(obs, self.predictor))
        viol, carbon = self._gas_terms(obs, pred, W[:H], g)
        hours = (obs.hour_local + p.dt_s / 3600.0 * np.arange(H)) % 24.0
        need = self.safety.required_vent(obs)
        u_prev = obs.u_prev.as_array()
        c = self._ew_cache   # the weights and the guidance hold for a day: reuse the product
        if c is None or c[0] is not p.weights or c[1] is not g or c[2] != p.use_bio:
            c = self._ew_cache = (p.weights, g, p.use_bio, effective_weights(p.weights, g, p.use_bio))
        if p.objective == "paper":
            terms, hard = self._paper_terms(pred, U, u_prev, g, hours, need)
            J = total_cost(terms, c[3])
            tilt = p.prior_weight
        else:
            terms, hard = self._money_terms(pred, U, u_prev, g, hours, obs.load, carbon)
            J = money_total(terms, c[3])
            tilt = p.prior_eur
        hard = hard + viol
        if g.vent_bias or g.heat_bias:
            J = J - tilt * (g.vent_bias * (U[:, I_VENT] - u_prev[I_VENT])
                            + g.heat_bias * (U[:, I_HEAT] - u_prev[I_HEAT]))
        feasible = hard <= 0.0
        if feasible.any():
            J = np.where(feasible, J, np.inf)
        else:
            J = J + p.hard_penalty * hard
        terms.update(hard=hard, J=J, need=need, prediction=pred)
        return J, terms

    def _paper_terms(self, pred, U, u_prev, g, hours, need) -> tuple[dict, np.ndarray]:
        """The source paper's terms (comfort band, energy at the relative tariff, soft safety,
        conflict, switching, B_bio) and the hard-limit violations."""
        p = self._p
        e = pred.energy_kwh
        if g.lambda_vent_heat != 0.0:
            e = e.copy()
            e[..., 1] *= 1.0 + p.vent_heat_gain * g.lambda_vent_heat
        c_energy, kwh = energy_cost(e, p.tariff, hours)
        soft, hard = safety_cost(pred.t_in_c, pred.co2_ppm, pred.rh_pct, pred.thi, p.limits)
        H = p.horizon_steps
        if pred.t_in_c.shape[1] > H:   # the tail is priced, not constrained
            _, hard = safety_cost(*_fine(pred, H), p.limits)
        terms = {
            "comfort": comfort_cost(pred.t_in_c, pred.thi, pred.rh_pct, g, p.dt_s),
            "energy": c_energy,
            "safety": soft,
            # candidates are held over the horizon: H x the one-step conflict
            "conflict": H * conflict_cost(U, need, p.dt_s) * (1.0 - p.vent_heat_gain * g.lambda_vent_heat),
            "switching": switching_cost(U, u_prev, self.memory_.last_dir, p.switching),
            "bio": bio_benefit(pred.t_in_c, pred.thi, g, p.dt_s),
            "kwh": kwh,
        }
        return terms, hard

    def _gas_terms(self, obs: Observation, pred: Prediction, W: np.ndarray,
                   g: Guidance) -> tuple[np.ndarray, np.ndarray]:
        """(NH3 hard-limit violation, carbon cost EUR) per candidate of a prediction (zeros
        without a gas layer): gas_cost.py's cores, as the compiled decision calls them."""
        p, n = self._p, pred.t_in_c.shape[0]
        g0 = gas_start(obs, self.predictor.spec)
        if g0 is None or pred.flow_m3h is None:
            return np.zeros(n), np.zeros(n)
        model = _model(obs, self.predictor)
        k = with_sources(spec_constants(self.predictor.spec) if model is None else model.constants, obs.load.gas)
        pr = g.prices or p.prices
        priced = p.objective != "paper" and pr.carbon_eur_t_co2e > 0.0
        limit = p.limits.nh3_hard_ppm - p.nh3_margin_ppm
        flow, w_sup = np.asarray(pred.flow_m3h, float), np.asarray(pred.w_sup, float)
        rows = np.arange(n) if priced else rows_near_limit(pred.X, flow, W[None], k, limit, g0, obs.load.gas.vector,
                                                           min(p.horizon_steps, W.shape[0]))
        viol = np.zeros(n)
        if rows.size == 0:   # no row's NH3 can reach the limit (gas_air.nh3_bound_ppm)
            return viol, np.zeros(n)
        G, GE = gas_rollout(g0, pred.X[rows], flow[rows], w_sup[rows], W, k, obs.load.gas.vector, p.dt_s)
        viol[rows] = nh3_violation(G[:, 1:, 0], limit, p.horizon_steps)
        if not priced:
            return viol, np.zeros(n)
        return viol, carbon_eur(pred.energy_kwh, GE, pr.carbon_eur_t_co2e / 1000.0, pr.grid_kg_co2e_kwh)

    def _money_terms(self, pred, U, u_prev, g, hours, load, carbon) -> tuple[dict, np.ndarray]:
        """The EUR terms of the bio-economic and climate objectives and the hard-limit
        violations (T above the herd's LCT, CO2 below the limit less the margin)."""
        p = self._p
        pr = g.prices or p.prices   # the day's prices (guidance) over the controller's
        n_head = _heads(load)
        energy, kwh = energy_cost(pred.energy_kwh, tariff_of(pr), hours)
        _, hard = safety_cost(*_fine(pred, p.horizon_steps), p.limits,
                              t_min_c=max(p.limits.t_min_safe_c, g.tnz_low_c),
                              co2_hard_ppm=p.limits.co2_hard_ppm - p.co2_margin_ppm)
        if p.use_bio:
            growth, welfare = growth_and_welfare_eur(pred, self._pricer(g.herd_bw_kg), g, pr, n_head, p.dt_s)
        else:
            growth, welfare = np.zeros(U.shape[0]), np.zeros(U.shape[0])
        band = (n_head * pr.band_eur_head_h * comfort_cost(pred.t_in_c, pred.thi, pred.rh_pct, g, p.dt_s)
                if p.objective == "climate" else np.zeros(U.shape[0]))
        terms = {"energy": energy + water_eur(pred, pr) + carbon, "growth": growth, "welfare": welfare, "comfort": band,
                 "switching": switching_cost(U, u_prev, self.memory_.last_dir, p.hysteresis),
                 "kwh": kwh}
        return terms, hard

    def _pricer(self, bw_kg: float) -> GrowthPricer:
        """The growth response at the day's body weight (rebuilt when the weight changes; keyed
        on the weight asked for, which the pricer clips to its table)."""
        if self._pricer_cache is None or self._pricer_cache[0] != bw_kg:
            self._pricer_cache = (bw_kg, GrowthPricer(bw_kg))
        return self._pricer_cache[1]

    def _uses_kernel(self) -> bool:
        """The compiled decision serves the mechanistic predictor (the QLPV's rollout is its own)."""
        return self.compiled and isinstance(self.predictor, ClimatePredictor) and self.predictor.kind == "mechanistic"

    def score_compiled(self, obs: Observation, g: Guidance, U: np.ndarray) -> tuple[np.ndarray, dict]:
        """score() in one compiled call (decision_kernel.decide_kernel): the same J and terms."""
        p = self._p
        lim = planned_limits(obs, p)
        H = p.horizon_steps if lim is None else lim.shape[0]
        W = _horizon_weather(obs, H)
        W3 = np.ascontiguousarray(W[None, :H])
        need = self.safety.required_vent(obs)
        u_prev = obs.u_prev.as_array()
        load = obs.load
        n_head = _heads(load)
        c = self._ew_cache
        if c is None or c[0] is not p.weights or c[1] is not g or c[2] != p.use_bio:
            c = self._ew_cache = (p.weights, g, p.use_bio, effective_weights(p.weights, g, p.use_bio))
        spec = self.predictor.spec
        model = _model(obs, self.predictor)
        q = self._prm_cache
        if q is None or q[0] is not p or q[1] is not c[3] or q[2] is not g or q[3] != n_head:
            q = self._prm_cache = (p, c[3], g, n_head, dk.decision_params(p, g, c[3], REFERENCE_WEIGHTS, n_head, spec))
        prm = q[4].copy()
        prm[dk.P_HOUR], prm[dk.P_NEED] = obs.hour_local, need
        code = dk.OBJECTIVE_CODES[p.objective]
        if code and p.use_bio:
            pz = self._pricer(g.herd_bw_kg)
            gc = self._grids_cache
            if gc is None or gc[0] is not pz:
                gc = self._grids_cache = (pz, (pz.air, pz.adg, pz.dmi, np.array([pz.t0, pz.dt, pz.rh0, pz.drh])))
            grids = gc[1]
        else:
            grids = _NO_GRIDS
        g0 = gas_start(obs, self.predictor.spec)
        gk = _NO_GAS if g0 is None else load.gas.vector
        _, X, F, RH, THI, E, AIR, J, T = dk.decide_kernel(
            code, np.asarray(obs.x, float), np.ascontiguousarray(U), u_prev, W3,
            with_sources(spec_constants(spec) if model is None else model.constants, load.gas),
            float(herd_prefactor_w(load)) * (1.0 if model is None else model.herd_factor),
            load.hp_total_w_per_head is None, prm,
            np.asarray(self.memory_.last_dir, float), _SWITCH_ACTS, *grids, _NO_LIMITS if lim is None else lim,
            _NO_GAS_STATE if g0 is None else g0, gk)
        terms = {name: T[:, i] for name, i in dk.OBJECTIVE_TERMS[code]}
        gas = load.gas is not None   # the gas layer's inputs only where it runs (as the array path)
        pred = Prediction(X[:, 1:, 0], RH, THI, X[:, 1:, 3], E, X, F[:, :, 0], AIR,   # F: dk.PREDICTED_FLOWS
                          F[:, :, 1] if gas else None, F[:, :, 2] if gas else None)
        terms.update(hard=T[:, dk.T_HARD], J=J, need=need, prediction=pred)
        return J, terms

    def decide(self, observation: Observation, guidance: Guidance | None = None) -> Command:
        p = self._p
        g = self.effective_guidance(guidance)
        u_prev = observation.u_prev.as_array()
        shift = self._shift(p.prior_gain, g.vent_bias, g.heat_bias)
        U = self._followable(self._candidates(u_prev, p.candidates, shift, p.lights.at(observation.hour_local)),
                             observation, g, u_prev)
        J, terms = (self.score_compiled if self._uses_kernel() else self.score)(observation, g, U)
        if p.objective != "paper" and (any(p.wear_eur_cycle) or p.reversal_eur):
            m = self.memory_
            on_off = None if self.safety.actuators is None else self.safety.actuators.on_off
            extra = wear_eur(U, u_prev, m.last_dir, p.wear_eur_cycle, p.hysteresis.eps, on_off) + reversal_band(
                U, u_prev, m.last_dir, m.steps_since_change, p.reversal_eur,
                p.reversal_memory_s / p.dt_s, p.hysteresis.eps)
            terms["switching"] = terms["switching"] + extra
            J = J + self._ew_cache[3].a_sw / REFERENCE_WEIGHTS.a_sw * extra   # score's weights in force
        j = int(J.argmin())
        reason = f"{self.name}: J={J[j]:.4g} cand {j}/{U.shape[0]}"
        cmd = Command.from_array(U[j], reason=reason)
        cmd = self.safety.apply(cmd, observation, g)
        alarm = self._event_alarm(observation, terms["prediction"], j)
        if alarm:
            cmd = cmd.with_(interventions=cmd.interventions + (alarm,))
        self.memory_.update(u_prev, cmd.as_array())
        self.last_ = {k: (v[j] if isinstance(v, np.ndarray) and v.ndim == 1 else v) for k, v in terms.items()}
        self.last_.update(n_candidates=U.shape[0], n_feasible=int(np.count_nonzero(np.isfinite(J))), index=j, alarm=alarm)
        return cmd

    def _followable(self, U: np.ndarray, obs: Observation, g: Guidance, u_prev: np.ndarray) -> np.ndarray:
        """The candidates as the actuators follow them (the safety filter's actuator window: ramps,
        dwell, modulation range, minimum on/off times, lockouts; lifted in an emergency); without
        actuator models the pad rules of the safety filter alone."""
        bank = self.safety.actuators
        if bank is None:
            if not self.safety.pad_allowed(obs, g):
                U[:, I_COOL] = 0.0
            return U
        self.safety.window(obs, g)   # starts the tracking at u_prev on a run's first step
        return bank.project(U, obs.w, self.safety.emergency(obs, g))

    def _event_alarm(self, obs: Observation, pred: Prediction, j: int) -> str | None:
        """The safety filter's alarm on the chosen candidate's prediction over the limited steps of
        a plan with a tail (None without a tail)."""
        lim = planned_limits(obs, self._p)
        if lim is None:
            self.safety.alarm_ = None
            return None
        limited = np.any(lim < 1.0, axis=1)
        return self.safety.event_alarm(pred.thi[j], pred.co2_ppm[j], limited, self._p.dt_s)


assert I_LIGHT == 4


def wear_eur(U: np.ndarray, u_prev: np.ndarray, last_dir: np.ndarray, eur_cycle, deadband: float,
             on_off: np.ndarray | None = None) -> np.ndarray:
    """(N,) wear of each candidate's first move, EUR: a start (0 -> on) of an on/off actuator
    costs one cycle, a reversal of a modulating one half a cycle (a full up-and-down stroke is
    one). on_off (5,) bool: which actuators start and stop (ActuatorBank.on_off; default the
    heater and the pads)."""
    if on_off is None:
        on_off = np.zeros(N_U, bool)
        on_off[[I_HEAT, I_COOL]] = True
    U = np.ascontiguousarray(U, float).reshape(-1, N_U)
    return _wear_rows(U, np.asarray(u_prev, float), np.asarray(last_dir, float), np.asarray(eur_cycle, float),
                      float(deadband), np.asarray(on_off, np.bool_), _HALF)


def reversal_band(U: np.ndarray, u_prev: np.ndarray, last_dir: np.ndarray, since_move_steps: np.ndarray,
                  band_eur: float, memory_steps: float, deadband: float) -> np.ndarray:
    """(N,) the band a candidate's reversals must beat, EUR: ``band_eur`` for each actuator
    (vent, heat, cool) whose move reverses its last one, fading as exp(-t / memory) with the
    steps since that last move, so that a quick back-and-forth is held off while the day's slow
    rise and fall is not."""
    w = band_eur * np.exp(-np.asarray(since_move_steps, float) / max(memory_steps, 1e-9))
    w[I_LIGHT] = w[I_DAMPER] = 0.0
    U = np.ascontiguousarray(U, float).reshape(-1, N_U)
    return _wear_rows(U, np.asarray(u_prev, float), np.asarray(last_dir, float), w, float(deadband),
                      _NONE_ON_OFF, _ONE)


#: the weights of a reversal: half a cycle of wear, a whole band
_HALF, _ONE = np.full(N_U, 0.5), np.ones(N_U)
_NONE_ON_OFF = np.zeros(N_U, np.bool_)


@njit(cache=True)
def _reverses(du, last_dir, deadband):
    """A move beyond the deadband against the direction of the last one."""
    return abs(du) > deadband and ((du > 0.0 and last_dir < 0.0) or (du < 0.0 and last_dir > 0.0))


@njit(cache=True)
def _wear_rows(U, u_prev, last_dir, c, deadband, on_off, rev_weight):
    """Per row of U: sum over the actuators of c x (a start for an on/off one, rev_weight x a
    reversal for the others), summed as ndarray.sum(axis=1) sums five terms."""
    out = np.empty(U.shape[0])
    for r in range(U.shape[0]):
        res = 0.0
        for a in range(U.shape[1]):
            if on_off[a]:
                v = 1.0 if (u_prev[a] <= 0.0 and U[r, a] > 0.0) else 0.0
            else:
                v = rev_weight[a] if _reverses(U[r, a] - u_prev[a], last_dir[a], deadband) else 0.0
            res += v * c[a]
        out[r] = res
    return out


def _heads(load) -> float:
    """Animals of the herd load (0 for an empty barn: no growth, welfare or band cost); 1 when
    the observation carries no load."""
    n = getattr(load, "n_head", None)
    return 1.0 if n is None else float(n)
