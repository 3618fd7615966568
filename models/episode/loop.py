"""The coupled single episode: 5-minute climate control inside, daily growth and guidance outside.

    for each day d:   (guidance Gamma_{d-1} and herd load h_{d-1} in force)
        start_day: the learners shape Gamma_{d-1} (RL bias arm, tuner multipliers)
        run_day:   the closed loop (models.engine) over the day's 288 steps, recorded by name
        end_day:   daily aggregate x_bar_d -> growth step_day -> y_d (BW, ADG, DMI, FE, HP,
                   LCT/UCT, limit) -> SARG (CleanBio, SyncBioClimate, FeatureBio, ContextSARG)
                   -> Gamma_d for day d + 1; daily reward -> RL bias update, tuner update at the
                   end of each tuner period; on_day(d, steps_df, day_row, checkpoint_fn)

The multi-rate coupling is the source paper's (Amiri, "A Trans-Domain Digital Twin for Bio-Aware
Control of Climate and Energy in Cattle Fattening Barns Using Single-Episode Optimizer Learning",
arXiv preprint, 2026; code archive doi:10.5281/zenodo.21877123: "Multi-Rate Coupling Between
Loops", "Single-Episode Training Workflow"); docs/episode.md describes each step, the reward and
the resume contract.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from models.climate import simulator as sim
from models.climate.axes import STATE_NAMES, U_NAMES, W_NAMES
from models.climate.factors import FACTOR_NAMES
from models.climate.herd_load import HerdLoad, activity_factor, cigr_total_heat_w, diurnal_loads
from models.climate.spec import default_barn
from models.control.bioeconomic import realised_cost_eur_head
from models.control.command import Command, Guidance
from models.control.forecast import make_forecast
from models.control.prices import price_scenario
from models.control.rl_bias import RLBias
from models.control.tuner import BayesTuner
from models.engine import ClosedLoop, Plant, Recorder
from models.engine.day import WEIGHT_NAMES, DayCycle, step_indicators
from models.engine.grid import grid_plant, parse_grid
from models.engine.sensor import SensorStage
from models.engine.uncertainty import SENSOR_SIGMA, mismatched_spec, uncertainty_record
from models.episode.config import EpisodeConfig
from models.episode.daily import day_aggregate, make_guidance, phase_of, thermoneutral_rates
from models.episode.gas_day import NO_GAS_DAY, START_GAS, EpisodeGas
from models.episode.inputs import ccll_map, ref_map, weather_array
from models.episode.records import IDX, new_buffer, steps_frame
from models.episode.state import EpisodeState
from models.episode.steer import EpisodeLearners
from models.estimation.estimator import BarnEstimator, estimator_params
from models.gas.constants import NH3_SENSOR_SD_PPM
from models.guidance.bio_features import clean_bio_row, context_sarg_row, feature_bio_row
from models.guidance.forecast_memory import ForecastMemory
from models.guidance.growth_port import herd_outputs, indoor_day
from models.guidance.sarg import FEED_GAIN_DEFAULT, feasible_t_high_c, sarg_reference
from models.vocabulary import (
    RECORDED_GUIDANCE,
    START_COMMAND,
    daily_reward,
)

#: entry-day gain used for the herd load of day 1 (before any growth output exists), kg/d;
#: the low end of the 1.1-1.4 kg/d fattening gains of Holstein bulls
ENTRY_ADG_KG = 1.0
#: the gain the herd-load heat equation accepts, kg/d (CIGR 2002 beef form is defined below 3.33)
LOAD_ADG_MAX_KG = 3.0


@dataclass
class EpisodeResult:
    days: pd.DataFrame
    steps: pd.DataFrame | None
    days_done: int
    wall_s: float
    steps_per_s: float
    final_state: dict
    meta: dict = field(default_factory=dict)


@dataclass
class DayPlan:
    """What is in force during one day: its index, date, context, phase, guidance, the cost
    weights it gives (NaN for controllers without a cost) and the herd loads of its steps."""

    day: int
    date: str
    k0: int
    context: dict
    phase: str
    guidance: Guidance
    weights: tuple
    loads: list
    load_hp_w_head: float
    load_bw_kg: float
    pen: dict = field(default_factory=dict)


def build_controller(cfg: EpisodeConfig, spec):
    """The scenario's controller; the edge runtime rebuilds the training controller with this
    same function, so a package replays its decisions exactly."""
    from models.climate.actuators import ActuatorBank
    from models.control.baselines import b1_params
    from models.control.candidates import CandidateConfig
    from models.control.factory import make_controller
    from models.control.mpc_candidate import CandidateMPC, MPCParams
    from models.control.safety import SafetyFilter, SafetyParams

    cand = CandidateConfig()
    if any(v is not None for v in (cfg.n_vent_levels, cfg.n_heat_levels, cfg.n_cool_levels)):
        cand = CandidateConfig.with_levels(cfg.n_vent_levels or len(cand.deltas_vent),
                                           cfg.n_heat_levels or len(cand.deltas_heat),
                                           cfg.n_cool_levels or len(cand.deltas_cool))
    params = MPCParams(horizon_steps=cfg.horizon_steps, dt_s=cfg.dt_s, candidates=cand,
                       growth_feedback=cfg.guidance_from_growth, objective=cfg.objective,
                       prices=price_scenario(cfg.prices))
    if cfg.no_switching_penalty:
        params = replace(params, weights=replace(params.weights, a_sw=0.0))
    b0 = cfg.b0_controller or ("thermostat" if cfg.objective == "paper" else "climate_computer")
    name = {"B0": "b0" if b0 == "climate_computer" else "b0-thermostat", "B1": "b1"}.get(cfg.scenario, "mpc")
    if not cfg.qlpv_predictor or name.startswith("b0"):
        return make_controller(name, spec, mpc_params=params, dt_s=cfg.dt_s)
    from models.climate import qlpv
    from models.control.predictor import ClimatePredictor

    pred = ClimatePredictor(spec, kind="qlpv", dt_s=cfg.dt_s, qlpv_model=qlpv.default_model())
    safety = SafetyFilter(SafetyParams(), vent_need=pred.vent_need, actuators=ActuatorBank(spec.actuators, cfg.dt_s))
    return CandidateMPC(pred, b1_params(params) if name == "b1" else params, safety=safety, name=name)


def growth_args(cfg: EpisodeConfig) -> tuple[dict, int, int]:
    """(HerdConfig fields, heads, seed) of the episode's growth model: ``cfg.growth`` fattened in
    ``cfg.batches`` (or, without, one batch over the horizon: ``cfg.single_batch``), entering at
    ``cfg.entry_bw_kg`` where set, herd-mean TNZ, ``cfg.n_head`` and seed. Everything the model
    depends on, so also the key of a shared SARG reference."""
    if not cfg.growth:
        raise ValueError("EpisodeConfig.growth is empty: pass the herd config (the 'herd' mapping of "
                         "config/herd_default.yaml) or a growth model to run_episode(growth=...)")
    g = dict(cfg.growth)
    if cfg.batches is not None:
        g.update(cfg.batches.herd_fields())
    elif cfg.single_batch:
        g["slaughter_kg"] = None           # no slaughter within the horizon
    if cfg.entry_bw_kg is not None:
        g["entry_bw_kg"] = cfg.entry_bw_kg
    g["tnz"] = cfg.growth_tnz
    g["n_head"] = cfg.n_head
    need = int(g.get("entry_age_d", 1) or 1) + cfg.n_days + 10
    g["horizon_days"] = max(int(g.get("horizon_days", 1500) or 1500), need)
    return g, cfg.n_head, cfg.seed


def default_growth(cfg: EpisodeConfig):
    """The episode's growth model: models.growth barn mode with growth_args(cfg)."""
    from models.guidance.growth_port import BarnGrowthAdapter

    g, n_head, seed = growth_args(cfg)
    return BarnGrowthAdapter(g, n_head=n_head, seed=seed)


def reference_growth(cfg: EpisodeConfig):
    """The growth model of the episode's SARG reference: the episode's herd as one batch without
    sale (a batch's thermoneutral path, indexed by day on feed)."""
    return one_batch(default_growth(cfg))


def one_batch(growth):
    """``growth`` as one batch without sale (its ``one_batch``), or itself when it has no batches."""
    f = getattr(growth, "one_batch", None)
    return growth if f is None else f()


def episode_uncertainty(cfg: EpisodeConfig) -> dict:
    """The uncertainty draws of an episode (models.engine.uncertainty.uncertainty_record)."""
    return uncertainty_record(cfg.seed, cfg.forecast, cfg.plant_mismatch, cfg.sensor_noise)


def local_step_times(cfg: EpisodeConfig) -> pd.DatetimeIndex:
    """The local (tz-naive) start time of each step of the episode, from local midnight of
    ``start_date``."""
    return pd.date_range(cfg.start_date, periods=cfg.n_days * cfg.steps_per_day, freq=pd.Timedelta(seconds=cfg.dt_s))


def uncertain_loop_parts(cfg: EpisodeConfig, spec, uncertainty: dict):
    """(plant, sensor stage or None, forecast) of the episode's closed loop: the plant's barn is
    ``spec`` scaled by the drawn factors under the grid events' power limits (cfg.grid), the
    sensors add the drawn bias and noise."""
    plant_spec = mismatched_spec(spec, uncertainty["plant_factors"]) if cfg.plant_mismatch > 0 else spec
    events = parse_grid(cfg.grid)
    plant = (Plant(plant_spec, cfg.dt_s) if events is None
             else grid_plant(plant_spec, cfg.dt_s, events, local_step_times(cfg))[0])
    if cfg.plant_mismatch > 0:
        plant = replace(plant, herd_factor=uncertainty["plant_factors"]["herd"])
    sensor = (SensorStage(noise=SENSOR_SIGMA, bias=uncertainty["sensor_bias"], seed=cfg.seed,
                          state_from_reading=True, dt_s=cfg.dt_s, block=cfg.steps_per_day,
                          nh3_sd_ppm=NH3_SENSOR_SD_PPM)
              if cfg.sensor_noise else None)
    forecast = make_forecast(cfg.forecast, cfg.seed, steps_per_day=cfg.steps_per_day)
    return plant, sensor, forecast


class Episode:
    """One coupled episode: its inputs, plant, controller and learners, and the three day steps.

    ``spec`` is the barn the controller's model knows; the plant is that barn with the drawn
    mismatch (``plant_spec``); ``uncertainty`` holds the draws. controller: overrides the
    scenario's controller (tests, benches: e.g. a fixed command).
    """

    def __init__(self, weather_5min: pd.DataFrame, ccll_daily: pd.DataFrame | None,
                 sarg_ref: pd.DataFrame | None, config: EpisodeConfig, growth=None, spec=None,
                 controller=None) -> None:
        cfg = self.cfg = config
        self.spec = spec or default_barn()
        self.growth = growth or default_growth(cfg)
        self.W, self.times, self.obs_backed = weather_array(weather_5min, cfg, self.spec)
        self.P_pa = self.W[:, 4] * 100.0
        self.ccll = ccll_map(ccll_daily)   # context labels are recorded in every scenario
        if cfg.use_sarg and sarg_ref is None:
            sarg_ref = sarg_reference(one_batch(self.growth), cfg.n_days)
        self.ref = ref_map(sarg_ref) if cfg.use_sarg else {}
        self.ctrl = controller if controller is not None else build_controller(cfg, self.spec)
        self.cycle = DayCycle(self.ctrl)
        self.uncertainty = episode_uncertainty(cfg)
        plant, sensor, forecast = uncertain_loop_parts(cfg, self.spec, self.uncertainty)
        self.plant_spec = plant.spec
        self.memory = None
        if cfg.use_forecast_memory:
            lead = max(cfg.horizon_steps, int(self.ctrl.forecast_steps))
            forecast = self.memory = ForecastMemory(forecast, lead)
        self.estimator = (BarnEstimator(self.spec, cfg.dt_s, estimator_params())
                          if cfg.use_estimator and self.ctrl.has_cost else None)
        self.gas = EpisodeGas(self.spec) if cfg.gas and self.spec.gas.enabled else None
        self._drivers = None
        self.plant_factors = {f"plant_f_{n}": float(self.uncertainty["plant_factors"].get(n, 1.0))
                              for n in FACTOR_NAMES}
        self.loop = ClosedLoop(plant, self.ctrl, forecast, cfg.horizon_steps, cfg.decide_every_steps,
                               sensor=sensor, estimator=self.estimator)
        self.dates = pd.date_range(cfg.start_date, periods=cfg.n_days, freq="D").strftime("%Y-%m-%d").tolist()
        self.hours = (np.arange(cfg.steps_per_day) * cfg.dt_s / 3600.0) % 24.0
        self.act = np.asarray(activity_factor(self.hours), float)

    def t_floor(self, d: int) -> float:
        """Barn-feasible floor of T_high for day d (day-ahead weather, as the MPC forecast)."""
        if d > self.cfg.n_days:
            return math.nan
        a, spd = (d - 1) * self.cfg.steps_per_day, self.cfg.steps_per_day
        return feasible_t_high_c(self.W[a:a + spd, 0], self.W[a:a + spd, 1], self.P_pa[a:a + spd],
                                 float(self.spec.cooler.saturation_efficiency))

    def initial_state(self) -> EpisodeState:
        """Day 0: the herd at entry, the barn in steady state under the start command."""
        cfg, growth = self.cfg, self.growth
        g_state = growth.init()
        rec = entry_rec(growth, g_state)
        u0 = np.array(START_COMMAND)
        x = self.loop.plant.initial_state(self.W[0], HerdLoad(cfg.n_head, rec["bw_kg"], ENTRY_ADG_KG,
                                                                          rec["hp_w_head"]), u0)
        prior = self.ccll.get(self.dates[0]) if cfg.use_ccll else None
        guidance = make_guidance(cfg, rec, None, phase_of(self.ref, 1), {"t_high_floor_c": self.t_floor(1)}, prior)
        rl, tuner = RLBias(seed=cfg.seed, enabled=cfg.use_rl), BayesTuner(seed=cfg.seed, enabled=cfg.use_tuner)
        self.ctrl.reset()
        if self.memory is not None:
            self.memory.reset()
        if self.estimator is not None:
            self.estimator.reset()
        if self.gas is not None:
            self.gas = EpisodeGas(self.spec)
            self.loop.plant.set_gas(np.array(START_GAS))
        return EpisodeState(day=0, x=x, u_prev=u0, growth_state=g_state, rec_prev=rec, guidance=guidance,
                            controller=self.ctrl.get_state(), rl=rl, tuner=tuner,
                            tuner_m=dict.fromkeys(tuner.names, 1.0), rng=np.random.default_rng(cfg.seed),
                            actuators=self.loop.plant.actuators.get_state())

    def resume_state(self, checkpoint: dict) -> EpisodeState:
        """The state of a checkpoint (EpisodeState.to_json), the controller restored to it."""
        st = EpisodeState.from_json(checkpoint, self.growth, self.cfg.config_hash(), self.cfg.n_days)
        self.ctrl.reset()
        self.ctrl.set_state(st.controller)
        self.loop.plant.actuators.set_state(st.actuators)
        if self.estimator is not None:
            self.estimator.set_state(st.estimator)
        if self.memory is not None:
            self.memory.set_state(st.forecast_memory)
        if self.gas is not None:
            self.gas.set_state(st.gas["episode"])
            self.loop.plant.set_gas(np.asarray(st.gas["air"], float))
        return st

    def start_day(self, st: EpisodeState, day: int) -> DayPlan:
        """The learners shape the guidance in force; the herd loads of the day's steps."""
        cfg = self.cfg
        date = self.dates[day - 1]
        ctx = self.ccll.get(date, {})
        pen = self.pen(st, day)
        phase = phase_of(self.ref, pen["day_on_feed"])
        if self.memory is not None:
            self.memory.context = str(ctx.get("context_id", ""))
        day_start = self.cycle.start(EpisodeLearners(cfg, st), st.guidance, str(ctx.get("context_id", "")), phase, day)
        hp, bw, adg = self.load_record(st, pen)
        self._drivers = None if self.gas is None else self.gas.drivers(pen["heads"] > 0)
        load = HerdLoad(float(pen["heads"]), bw if math.isfinite(bw) else 1.0, adg, hp, gas=self._drivers)
        loads = diurnal_loads(load, self.hours)
        return DayPlan(day, date, (day - 1) * cfg.steps_per_day, ctx, phase, day_start.guidance, day_start.weights,
                       loads, hp, bw, pen)

    def pen(self, st: EpisodeState, day: int) -> dict:
        """The pen during ``day``: heads present, day on feed (the SARG reference's day) and batch
        number; a growth model without batches has cfg.n_head heads on feed since day 1."""
        f = getattr(self.growth, "pen", None)
        if f is None:
            first = day == 1
            return {"heads": self.cfg.n_head, "day_on_feed": day, "batch": 1,
                    "bought": self.cfg.n_head if first else 0,
                    "kg_bought": self.cfg.n_head * float(st.rec_prev["bw_kg"]) if first else 0.0}
        return dict(f(st.growth_state))

    def load_record(self, st: EpisodeState, pen: dict) -> tuple[float, float, float]:
        """(heat W/head, mass kg, gain kg/d) of the day's herd load: yesterday's herd record; an
        empty pen none (0 W, mass NaN); a batch on its first day the entry load (CIGR 2002 heat
        at the entry weight and ENTRY_ADG_KG: end_day sets it as the record before day 1)."""
        if pen["heads"] <= 0:
            return 0.0, math.nan, 0.0
        hp, bw = float(st.rec_prev["hp_w_head"]), float(st.rec_prev["bw_kg"])
        # the gain only feeds CIGR when no heat is given; a day of weight loss enters as 0
        adg = min(LOAD_ADG_MAX_KG, max(0.0, float(st.rec_prev.get("adg_kg", ENTRY_ADG_KG))))
        return hp, bw, adg

    def run_day(self, st: EpisodeState, plan: DayPlan) -> Recorder:
        """The closed loop over the day's steps; advances st.x and st.u_prev."""
        rec = Recorder(self.cfg.steps_per_day)
        x, cmd = self.loop.run(st.x, Command.from_array(st.u_prev), self.W, plan.k0, plan.loads,
                               plan.guidance, self.hours, rec)
        st.x, st.u_prev = x, cmd.as_array()
        return rec

    def day_buffer(self, plan: DayPlan, rec: Recorder) -> np.ndarray:
        """The day's step records (records.STEP_FLOAT_COLS) with the indicators and rewards."""
        cfg, spd, k0 = self.cfg, self.cfg.steps_per_day, plan.k0
        buf = new_buffer(spd)
        for name, col in rec.columns().items():
            if name in IDX:
                buf[:, IDX[name]] = col
        for c in RECORDED_GUIDANCE:
            buf[:, IDX[c]] = getattr(plan.guidance, c)
        for n, v in zip(WEIGHT_NAMES, plan.weights, strict=True):
            buf[:, IDX[f"w_{n}"]] = v
        buf[:, IDX["hp_load_w_head"]], buf[:, IDX["bw_load_kg"]] = plan.load_hp_w_head, plan.load_bw_kg
        buf[:, IDX["activity"]] = self.act
        for j, n in enumerate(W_NAMES[:4]):
            buf[:, IDX[n]] = self.W[k0:k0 + spd, j]
        U = buf[:, [IDX[n] for n in U_NAMES]]
        X = buf[:, [IDX[n] for n in STATE_NAMES]]
        buf[:, IDX["air_speed_ms"]] = sim.derived(X, self.W[k0:k0 + spd], self.plant_spec, U)["air_speed_ms"]
        t, rh, thi, co2 = X[:, 0], buf[:, IDX["rh_in_pct"]], buf[:, IDX["thi_in"]], X[:, 3]
        kwh = sum(buf[:, IDX[n]] for n in ("e_fan_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh"))
        ind = step_indicators(t, rh, thi, co2, kwh, plan.guidance, cfg.n_head, spd)
        for c, v in zip(("comfort", "comfort_fixed", "unsafe", "reward"), ind, strict=True):
            buf[:, IDX[c]] = v
        return buf

    def end_day(self, st: EpisodeState, plan: DayPlan, rec: Recorder) -> tuple[pd.DataFrame, dict]:
        """Growth, SARG, reward and learners at the end of the day; (steps frame, day row)."""
        cfg, day, spd, k0 = self.cfg, plan.day, self.cfg.steps_per_day, plan.k0
        buf = self.day_buffer(plan, rec)
        agg = day_aggregate(buf, self.W[k0:k0 + spd], self.P_pa[k0:k0 + spd])
        iday = indoor_day(agg["t_in_mean_c"], min(100.0, agg["rh_in_mean_pct"]), agg["air_speed_mean_ms"],
                          agg["t_in_min_c"], agg["t_in_max_c"], agg["vp_in_kpa"], agg["pressure_kpa"])
        st.growth_state, out = self.growth.step_day(st.growth_state, iday)
        st.growth_updates += 1
        hrec = herd_outputs(out)
        dof, occupied = plan.pen["day_on_feed"], plan.pen["heads"] > 0
        hrec["adg_tn_kg_d"], hrec["dmi_tn_kg_d"] = (thermoneutral_rates(hrec, buf, st.rec_prev if dof > 1 else {})
                                                    if occupied else (math.nan, math.nan))
        bio_ok, bio_flags = clean_bio_row(hrec)
        ref_d = self.ref.get(dof) or {}
        feat = feature_bio_row({**hrec, "heat_frac": agg["heat_frac"], "cold_frac": agg["cold_frac"]},
                               self.ref.get(dof), float(st.rec_prev.get("bw_kg", math.nan)) if dof > 1 else math.nan)
        cconf = float(plan.context.get("confidence", math.nan)) if self.ccll else 1.0
        ctx_sarg = context_sarg_row(feat, plan.phase, ref_d.get("diet", ""), bio_ok,
                                    cconf if math.isfinite(cconf) else 0.0)
        next_date = self.dates[day] if day < cfg.n_days else None
        prior = self.ccll.get(next_date) if (next_date and cfg.use_ccll) else None
        pen_next = self.pen(st, day + 1)
        floor = {"t_high_floor_c": self.t_floor(day + 1)}
        rec_next = hrec
        if pen_next["heads"] <= 0:     # an empty pen: the default band, nothing to guide by
            g_next = Guidance(prices=price_scenario(cfg.prices))
        elif pen_next["day_on_feed"] == 1:     # a new batch tomorrow: as the episode's day 0
            rec_next = entry_rec(self.growth, st.growth_state)
            g_next = make_guidance(cfg, rec_next, None, phase_of(self.ref, 1), floor, prior)
        else:
            g_next = make_guidance(cfg, hrec, feat, phase_of(self.ref, pen_next["day_on_feed"]),
                                   {**agg, **floor}, prior)
        r_d = self.day_reward(buf, hrec, plan.guidance, float(ref_d.get("adg_ref_kg", math.nan)), occupied)
        self.cycle.end(EpisodeLearners(cfg, st), r_d, day, str(plan.context.get("context_id", "")), plan.phase)
        fixed = buf[:, IDX["comfort_fixed"]] > 0.5
        st.totals["steps"] += spd
        st.totals["comfort_fixed"] += int(fixed.sum())
        st.totals["unsafe"] += int((buf[:, IDX["unsafe"]] > 0.5).sum())
        ctx_id = str(plan.context.get("context_id", ""))
        steps_df = steps_frame(buf, self.times.iloc[k0:k0 + spd], day, ctx_id, plan.phase, rec.interventions)
        row = _day_row(plan, hrec, g_next, feat, ctx_sarg, ref_d, agg, buf, r_d, bio_ok, bio_flags,
                       float(self.obs_backed[k0:k0 + spd].mean()), rec.interventions)
        row.update(batch_fields(plan.pen, out))
        row.update(self.estimate_record())
        row.update(self.gas_record(out, buf, day))
        st.rec_prev, st.guidance, st.day = rec_next, g_next, day
        st.controller = self.ctrl.get_state()
        st.actuators = self.loop.plant.actuators.get_state()
        if self.estimator is not None:
            st.estimator = self.estimator.get_state()
        if self.gas is not None:
            st.gas = {"episode": self.gas.get_state(), "air": [float(v) for v in self.loop.plant.gas]}
        if self.memory is not None:
            self.memory.learn_day(self.W, k0, spd, ctx_id)
            st.forecast_memory = self.memory.to_dict()
        return steps_df, row

    def gas_record(self, herd: dict, buf: np.ndarray, day: int) -> dict:
        """The day row's gas fields (GAS_DAY_FIELDS; NaN without the layer): the reservoirs
        advanced over the day from the herd's excretion and the plant's gas flows."""
        if self.gas is None:
            return dict(NO_GAS_DAY)
        cols = {c: buf[:, IDX[c]] for c in ("nh3_ppm", "ch4_ppm", "n2o_ppm", "t_struct_c")}
        plant = self.loop.plant
        return self.gas.end_day(herd, plant.take_gas_flows(), plant, cols, day, self._drivers)

    def estimate_record(self) -> dict:
        """The day row's estimates (est_f_*, est_sd_f_*, NaN without an estimator) beside the
        plant's true factors (plant_f_*: written for the evaluation, never read by a controller)."""
        est = None if self.estimator is None else self.estimator.estimate_
        if est is None:
            names = [f"est_{p}f_{n}" for p in ("", "sd_") for n in FACTOR_NAMES]
            rec = dict.fromkeys(names, math.nan) | {"est_valid": False, "fault_alarm_steps": 0, "fault_reason": ""}
        else:
            n, first = self.estimator.take_alarms()
            rec = est.as_record() | {"est_valid": bool(est.valid), "fault_alarm_steps": n, "fault_reason": first}
            rec.pop("fault_alarm")
        return rec | self.plant_factors

    def day_reward(self, buf: np.ndarray, herd: dict, g: Guidance, adg_ref_kg: float,
                   occupied: bool = True) -> float:
        """What the learners maximise: with the EUR objective, minus the day's realised
        bio-economic cost per head (EUR, at the guidance's prices; per place of cfg.n_head, and
        no heat-stress hours in an empty pen); with the paper objective, the source paper's
        daily reward (comfort in the band, safety, energy, growth shortfall)."""
        if self.cfg.objective != "bioeconomic":
            return daily_reward(buf[:, IDX["reward"]], herd["adg_kg"], adg_ref_kg)
        energy = buf[:, [IDX[c] for c in ("e_fan_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh")]]
        thi = buf[:, IDX["thi_in"]] if occupied else np.zeros(buf.shape[0])
        return -realised_cost_eur_head(energy, self.hours, buf[:, IDX["water_l"]], thi, herd,
                                       g.prices or price_scenario(self.cfg.prices), self.cfg.n_head,
                                       self.cfg.dt_s)


def _day_row(plan: DayPlan, rec: dict, g_next: Guidance, feat: dict, ctx_sarg: dict, ref_d: dict,
             agg: dict, buf: np.ndarray, r_d: float, bio_ok: bool, bio_flags: str, obs_backed: float,
             interventions: list[str]) -> dict:
    """The ss_day record: growth outputs, the guidance produced today (in force tomorrow), the
    day's contexts, features, climate aggregate, comfort, reward and data quality."""
    band, fixed, bad = (buf[:, IDX[c]] > 0.5 for c in ("comfort", "comfort_fixed", "unsafe"))
    ctx = plan.context
    return dict(
        day=plan.day, date=plan.date, bw_kg=rec["bw_kg"], adg_kg=rec["adg_kg"], dmi_kg=rec["dmi_kg"],
        fe=rec["fe"], hp_w_head=rec["hp_w_head"], hp_sensible_w_head=rec["hp_sensible_w_head"],
        hp_latent_w_head=rec["hp_latent_w_head"], lct_c=rec["lct_c"], uct_c=rec["uct_c"],
        limiting_factor=rec["limiting_factor"], growth_updates=1,
        hp_load_w_head=plan.load_hp_w_head, bw_load_kg=plan.load_bw_kg,
        t_low_c=g_next.t_low_c, t_high_c=g_next.t_high_c, thi_max=g_next.thi_max,
        lambda_comfort=g_next.lambda_comfort, lambda_energy=g_next.lambda_energy,
        lambda_vent_heat=g_next.lambda_vent_heat, beta_bio=g_next.beta_bio, tnz_low_c=g_next.tnz_low_c,
        tnz_high_c=g_next.tnz_high_c, phase_next=g_next.phase,
        context_id=str(ctx.get("context_id", "")), ccll_confidence=float(ctx.get("confidence", math.nan)),
        phase=plan.phase,
        **{k: feat[k] for k in ("bw_dev_pct", "adg_ratio", "fi_ratio", "fe_ratio", "hp_ratio", "risk_level",
                                "dbw_kg")},
        **{("sarg_confidence" if k == "confidence" else k): v for k, v in ctx_sarg.items()},
        bw_ref_kg=float(ref_d.get("bw_ref_kg", math.nan)), adg_ref_kg=float(ref_d.get("adg_ref_kg", math.nan)),
        **agg,
        comfort_pct=100.0 * float(fixed.mean()), comfort_band_pct=100.0 * float(band.mean()),
        unsafe_pct=100.0 * float(bad.mean()), reward=r_d,
        n_interventions=int(buf[:, IDX["n_interventions"]].sum()),
        bio_ok=bool(bio_ok), bio_flags=bio_flags, weather_obs_backed_frac=obs_backed,
        failsafe_steps=int(sum("failsafe" in t for t in interventions)),
    )


def entry_rec(growth, state) -> dict:
    """The herd record before a batch's first day: the entry weight (the growth state's mean),
    ENTRY_ADG_KG, its thermoneutral rates and CIGR (2002) heat at that weight and gain."""
    rec = _entry_record(growth, state)
    rec["adg_kg"] = ENTRY_ADG_KG
    rec["adg_tn_kg_d"], rec["dmi_tn_kg_d"] = ENTRY_ADG_KG, FEED_GAIN_DEFAULT * ENTRY_ADG_KG
    rec["hp_w_head"] = float(cigr_total_heat_w(rec["bw_kg"], ENTRY_ADG_KG))
    rec.setdefault("limiting_factor", "")
    return rec


def batch_fields(pen: dict, out: dict) -> dict:
    """The day record's batch columns: ``batch`` number, ``day_on_feed`` (0 while the pen is
    empty), ``heads_present`` during the day, ``heads_bought`` and ``kg_bought`` (live weight, kg)
    entering at its start (the entry day of every batch, the episode's first day included),
    ``heads_sold`` and ``kg_sold`` (live weight, kg) at its end, ``herd_event`` ("sale",
    "cleaning" or "")."""
    return {"batch": int(out.get("batch", pen["batch"])), "day_on_feed": int(out.get("day_on_feed", pen["day_on_feed"])),
            "heads_present": int(pen["heads"]), "heads_bought": int(pen.get("bought", 0)),
            "kg_bought": float(pen.get("kg_bought", 0.0)), "heads_sold": int(out.get("n_slaughtered", 0)),
            "kg_sold": float(out.get("kg_sold", 0.0)), "herd_event": str(out.get("event", ""))}


def _entry_record(growth, state) -> dict:
    f = getattr(growth, "entry_record", None)
    if f is not None:
        return dict(f(state))
    bw = float(np.mean(state.bw_kg)) if hasattr(state, "bw_kg") else math.nan
    return {"bw_kg": bw}


def run_episode(weather_5min: pd.DataFrame, ccll_daily: pd.DataFrame | None,
                sarg_ref: pd.DataFrame | None, config: EpisodeConfig,
                on_day: Callable | None = None, resume: dict | None = None,
                progress: Callable | None = None, growth=None, spec=None,
                controller=None) -> EpisodeResult:
    """Run (or continue) one coupled episode; see the module docstring and docs/episode.md.

    growth: a GrowthModel (models/guidance/growth_port.py); default models.growth barn mode with
    ``config.growth`` as HerdConfig fields. spec: BarnSpec (default ``default_barn()``).
    controller: overrides the scenario's controller. resume: a dict from a previous run's
    ``checkpoint_fn()``; the run continues with the day after it and produces exactly the
    records an uninterrupted run would. progress(day, n_days, steps_per_s, comfort_pct).
    """
    cfg = config
    ep = Episode(weather_5min, ccll_daily, sarg_ref, cfg, growth=growth, spec=spec, controller=controller)
    st = ep.initial_state() if resume is None else ep.resume_state(resume)
    day0 = st.day
    day_rows: list[dict] = []
    kept: list[pd.DataFrame] = []
    ck: dict = {}
    t_wall0, steps_run, decide_s = time.perf_counter(), 0, 0.0
    for day in range(day0 + 1, cfg.n_days + 1):
        plan = ep.start_day(st, day)
        rec = ep.run_day(st, plan)
        steps_df, row = ep.end_day(st, plan, rec)
        steps_run += cfg.steps_per_day
        decide_s += float(rec.decide_s.sum())
        ck = st.to_json(ep.growth, cfg.config_hash())
        if on_day is not None:
            on_day(day, steps_df, row, lambda ck=ck: ck)
        day_rows.append(row)
        if cfg.keep_steps:
            kept.append(steps_df)
        if progress is not None:
            el = time.perf_counter() - t_wall0
            progress(day, cfg.n_days, steps_run / el if el > 0 else math.nan,
                     100.0 * st.totals["comfort_fixed"] / max(1, st.totals["steps"]))
    wall = time.perf_counter() - t_wall0
    final = ck or (resume or {})
    days = pd.DataFrame(day_rows)
    days.attrs["uncertainty"] = ep.uncertainty
    return EpisodeResult(
        days=days, steps=pd.concat(kept, ignore_index=True) if kept else None,
        days_done=int(final.get("day", day0)), wall_s=wall,
        steps_per_s=steps_run / wall if wall > 0 else math.nan, final_state=final,
        meta={"scenario": cfg.scenario, "config_hash": cfg.config_hash(), "steps_run": steps_run,
              "decide_s": decide_s, "uncertainty": ep.uncertainty})
