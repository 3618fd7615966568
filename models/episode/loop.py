"""The coupled single episode: 5-minute climate control inside, daily growth and guidance outside.

    for each day d:   (guidance Gamma_{d-1} and herd load h_{d-1} in force)
        for each 5-min step t of d:
            observation -> controller.decide(obs, Gamma_{d-1}) (MPC, safety filter last)
            plant step x_{t+1} = F_c(x_t, u_t, w_t, h_{d-1})      (models.climate, one state)
            record -> preallocated buffer
        daily aggregate x_bar_d -> growth step_day -> y_d (BW, ADG, DMI, FE, HP, LCT/UCT, limit)
        SARG: CleanBio, SyncBioClimate, FeatureBio, ContextSARG -> Gamma_d (for day d+1)
        daily reward -> RL bias update; tuner update at the end of each tuner period
        on_day(d, steps_df, day_row, checkpoint_fn)
Source: source-paper.tex ("Multi-Rate Coupling Between Loops", "Single-Episode Training
Workflow"); docs/episode.md describes each step, the reward and the resume contract.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import pandas as pd

from models.climate import psychrometrics as psy
from models.climate import simulator as sim
from models.climate.herd_load import HerdLoad, activity_factor, cigr_total_heat_w
from models.climate.spec import default_barn
from models.control.command import Command, Guidance, Observation
from models.control.cost import SafetyLimits
from models.control.forecast import make_forecast
from models.episode.config import EpisodeConfig
from models.episode.records import IDX, new_buffer, steps_frame
from models.guidance.bio_features import clean_bio_row, context_sarg_row, feature_bio_row
from models.guidance.growth_port import herd_outputs, indoor_day
from models.guidance.sarg import feasible_t_high_c, guidance_for_day, sarg_reference

CHECKPOINT_KIND = "barn_twin.episode"
CHECKPOINT_VERSION = 1
#: entry-day gain used for the herd load of day 1 (before any growth output exists), kg/d;
#: the low end of fattening ADG 1.1-1.4 (physics sheet 7) [C]
ENTRY_ADG_KG = 1.0
#: reward scales (docs/episode.md "Reward"): energy per head and day that costs one unit
E_SCALE_KWH_PER_HEAD_DAY = 1.0
W_ENERGY, W_UNSAFE, W_GROWTH = 0.2, 0.5, 1.0
#: fixed evaluation band (published before the run; barn-physics-and-metrics.md 5.3 item 1)
EVAL_BAND = Guidance()
LIMITS = SafetyLimits()


@dataclass
class EpisodeResult:
    days: pd.DataFrame
    steps: pd.DataFrame | None
    days_done: int
    wall_s: float
    steps_per_s: float
    final_state: dict
    meta: dict = field(default_factory=dict)


# ---- inputs ------------------------------------------------------------------------------
def _weather_array(weather_5min: pd.DataFrame, cfg: EpisodeConfig, spec):
    """(K, 5) disturbance array for the episode window, its times and quality flags."""
    def col(*names):
        for n in names:
            if n in weather_5min.columns:
                return n
        raise ValueError(f"weather_5min lacks a column {names[0]!r} (or {', '.join(names[1:])})")

    tcol = col("time_utc")
    t = pd.to_datetime(weather_5min[tcol], utc=True)
    start = (pd.Timestamp(cfg.start_date, tz="UTC") - pd.Timedelta(hours=cfg.utc_offset_h))
    K = cfg.n_days * cfg.steps_per_day
    tn = t.dt.tz_convert("UTC").dt.tz_localize(None).to_numpy().astype("datetime64[ns]")
    i0 = int(np.searchsorted(tn, start.tz_localize(None).to_datetime64()))
    if i0 >= len(t) or t.iloc[i0] != start:
        raise ValueError(f"weather_5min: no row at the episode start {start} (local midnight of "
                         f"{cfg.start_date}, UTC{cfg.utc_offset_h:+g} h); covers {t.iloc[0]}..{t.iloc[-1]}")
    if i0 + K > len(t):
        raise ValueError(f"weather_5min: {cfg.n_days} days from {cfg.start_date} need {K} rows from "
                         f"row {i0 + 1}, only {len(t) - i0} left (ends {t.iloc[-1]})")
    win = weather_5min.iloc[i0:i0 + K]
    tw = t.iloc[i0:i0 + K]
    dt = np.diff(tn[i0:i0 + K].astype("datetime64[s]").astype(np.int64))
    bad = np.flatnonzero(dt != int(cfg.dt_s))
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"weather_5min: row {i0 + j + 2} (time_utc {tw.iloc[j + 1]}) is not "
                         f"{cfg.dt_s:g} s after the previous row")
    cols = [col("t_out_c", "temp_c"), col("rh_out_pct", "rh_pct"), col("wind_ms"),
            col("ghi_wm2"), col("pressure_hpa")]
    W = np.column_stack([win[c].to_numpy(dtype=float, na_value=np.nan) for c in cols])
    W[:, 4] = np.where(np.isfinite(W[:, 4]), W[:, 4], spec.p_site_pa / 100.0)
    for j, c in enumerate(cols[:4]):
        nb = np.flatnonzero(~np.isfinite(W[:, j]))
        if nb.size:
            raise ValueError(f"weather_5min: row {i0 + int(nb[0]) + 1}, field '{c}' is not finite")
    obs = (win["obs_backed"].to_numpy(bool) if "obs_backed" in win.columns else np.ones(K, bool))
    return W, tw.reset_index(drop=True), obs


def _ccll_map(ccll_daily: pd.DataFrame | None) -> dict:
    if ccll_daily is None or len(ccll_daily) == 0:
        return {}
    need = ["date", "context_id", "confidence", "vent_bias", "heat_bias", "comfort_weight_adj"]
    miss = [c for c in need if c not in ccll_daily.columns]
    if miss:
        raise ValueError(f"ccll_daily lacks columns {miss}")
    d = pd.to_datetime(ccll_daily["date"]).dt.strftime("%Y-%m-%d")
    recs = ccll_daily[need[1:]].to_dict("records")
    def conv(kk, v):
        if v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)):
            return "" if kk == "context_id" else math.nan
        return str(v) if kk == "context_id" else float(v)

    return {k: {kk: conv(kk, v) for kk, v in r.items()} for k, r in zip(d, recs)}


def _ref_map(sarg_ref: pd.DataFrame | None) -> dict:
    if sarg_ref is None:
        return {}
    return {int(r["day"]): r for r in sarg_ref.to_dict("records")}


# ---- controller and learners ---------------------------------------------------------------
def build_controller(cfg: EpisodeConfig, spec):
    """The scenario's controller and its base MPC parameters; the edge runtime rebuilds the
    training controller with this same function, so a package replays its decisions exactly."""
    from models.control.candidates import CandidateConfig
    from models.control.factory import make_controller
    from models.control.mpc_candidate import MPCParams

    cand = CandidateConfig()
    if any(v is not None for v in (cfg.n_vent_levels, cfg.n_heat_levels, cfg.n_cool_levels)):
        cand = CandidateConfig.with_levels(cfg.n_vent_levels or len(cand.deltas_vent),
                                           cfg.n_heat_levels or len(cand.deltas_heat),
                                           cfg.n_cool_levels or len(cand.deltas_cool))
    params = MPCParams(horizon_steps=cfg.horizon_steps, dt_s=cfg.dt_s, candidates=cand,
                       growth_feedback=cfg.guidance_from_growth)
    if cfg.no_switching_penalty:
        params = replace(params, weights=replace(params.weights, a_sw=0.0))
    kind = "qlpv" if cfg.qlpv_predictor else "mechanistic"
    name = {"B0": "b0", "B1": "b1"}.get(cfg.scenario, "mpc")
    if kind == "qlpv" and name != "b0":
        # the QLPV surrogate's shipped coefficients, handed to the predictor explicitly
        from models.climate import qlpv
        from models.control.baselines import b1_params
        from models.control.mpc_candidate import CandidateMPC
        from models.control.predictor import ClimatePredictor
        from models.control.safety import SafetyFilter, SafetyParams

        pred = ClimatePredictor(spec, kind="qlpv", dt_s=cfg.dt_s, qlpv_model=qlpv.default_model())
        safety = SafetyFilter(SafetyParams(), vent_need=pred.vent_need)
        ctrl = CandidateMPC(pred, b1_params(params) if name == "b1" else params, safety=safety, name=name)
    else:
        ctrl = make_controller(name, spec, predictor_kind=kind, mpc_params=params)
    p = getattr(ctrl, "params", None)
    return ctrl, (p if hasattr(p, "weights") else None)


def _ctrl_state(ctrl) -> dict:
    if hasattr(ctrl, "memory"):
        return {"memory": ctrl.memory.to_dict()}
    if hasattr(ctrl, "stage"):
        return {"stage": int(ctrl.stage), "heat_on": bool(ctrl.heat_on), "cool_on": bool(ctrl.cool_on)}
    return {}


def _set_ctrl_state(ctrl, d: dict) -> None:
    if "memory" in d:
        m = d["memory"]
        ctrl.memory.steps_since_change = np.asarray(m["steps_since_change"], dtype=np.int64)
        ctrl.memory.last_dir = np.asarray(m["last_dir"], dtype=float)
    if "stage" in d:
        ctrl.stage, ctrl.heat_on, ctrl.cool_on = int(d["stage"]), bool(d["heat_on"]), bool(d["cool_on"])


def _learners(cfg: EpisodeConfig):
    from models.control.rl_bias import RLBias
    from models.control.tuner import BayesTuner

    return (RLBias(seed=cfg.seed, enabled=cfg.use_rl),
            BayesTuner(seed=cfg.seed, enabled=cfg.use_tuner))


def _guidance_to_dict(g: Guidance) -> dict:
    return asdict(g)


# ---- daily pieces ---------------------------------------------------------------------------
def day_aggregate(buf: np.ndarray, w_day: np.ndarray, p_pa: np.ndarray) -> dict:
    """The daily indoor climate vector x_bar_d (source-paper.tex, daily aggregation A(D_d)):
    mean/min/max temperature, mean RH and vapour pressure, mean air speed, THI, CO2, energy."""
    t = buf[:, IDX["t_in_c"]]
    pv = psy.pv_from_humidity_ratio(buf[:, IDX["w_in_kgkg"]], p_pa)
    e = {k: float(np.sum(buf[:, IDX[k]])) for k in
         ("e_fan_kwh", "e_heat_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh", "water_l")}
    return dict(
        t_in_mean_c=float(t.mean()), t_in_min_c=float(t.min()), t_in_max_c=float(t.max()),
        rh_in_mean_pct=float(buf[:, IDX["rh_in_pct"]].mean()), vp_in_kpa=float(pv.mean() / 1000.0),
        air_speed_mean_ms=float(buf[:, IDX["air_speed_ms"]].mean()),
        thi_in_mean=float(buf[:, IDX["thi_in"]].mean()), thi_in_max=float(buf[:, IDX["thi_in"]].max()),
        co2_mean_ppm=float(buf[:, IDX["co2_ppm"]].mean()), co2_max_ppm=float(buf[:, IDX["co2_ppm"]].max()),
        t_out_mean_c=float(w_day[:, 0].mean()), t_out_min_c=float(w_day[:, 0].min()),
        t_out_max_c=float(w_day[:, 0].max()), pressure_kpa=float(p_pa.mean() / 1000.0),
        heat_frac=float(np.mean(buf[:, IDX["thi_in"]] > 74.0)),
        cold_frac=float(np.mean(t < buf[:, IDX["tnz_low_c"]])),
        energy_kwh=e["e_fan_kwh"] + e["fuel_kwh"] + e["e_cool_kwh"] + e["e_light_kwh"], **e,
    )


def step_reward(comfort: np.ndarray, unsafe: np.ndarray, kwh: np.ndarray, n_head: int,
                steps_per_day: int) -> np.ndarray:
    """r_t = 1[comfort in the band in force] - 0.5 1[unsafe] - 0.2 E_t / E_scale_step, with
    E_scale_step = 1 kWh per head and day / steps per day (docs/episode.md "Reward")."""
    e_scale = E_SCALE_KWH_PER_HEAD_DAY * n_head / steps_per_day
    return comfort.astype(float) - W_UNSAFE * unsafe.astype(float) - W_ENERGY * kwh / e_scale


def daily_reward(step_rewards: np.ndarray, adg_kg: float, adg_ref_kg: float) -> float:
    """r_d = mean_t r_t - 1.0 max(0, 1 - ADG_d / ADG_ref_d) (growth shortfall; 0 without ref)."""
    short = 0.0
    if math.isfinite(adg_ref_kg) and adg_ref_kg > 0 and math.isfinite(adg_kg):
        short = max(0.0, 1.0 - adg_kg / adg_ref_kg)
    return float(np.mean(step_rewards)) - W_GROWTH * short


# ---- the episode -----------------------------------------------------------------------------
def default_growth(cfg: EpisodeConfig):
    """The episode's growth model: models.growth barn mode with ``cfg.growth`` (HerdConfig fields),
    one batch over the horizon (``cfg.single_batch``), herd-mean TNZ, ``cfg.n_head`` and seed."""
    from models.guidance.growth_port import BarnGrowthAdapter

    if not cfg.growth:
        raise ValueError("EpisodeConfig.growth is empty: pass the herd config (the 'herd' mapping of "
                         "config/herd_default.yaml) or a growth model to run_episode(growth=...)")
    g = dict(cfg.growth)
    if cfg.entry_bw_kg is not None:
        g["entry_bw_kg"] = cfg.entry_bw_kg
    if cfg.single_batch:
        g["slaughter_kg"] = 1.0e6
    g["tnz"] = cfg.growth_tnz
    g["n_head"] = cfg.n_head
    need = int(g.get("entry_age_d", 1) or 1) + cfg.n_days + 10
    g["horizon_days"] = max(int(g.get("horizon_days", 1500) or 1500), need)
    return BarnGrowthAdapter(g, n_head=cfg.n_head, seed=cfg.seed)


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
    controller: overrides the scenario's controller (tests, benches: e.g. a fixed command).
    resume: a dict from a previous run's ``checkpoint_fn()``; the run continues with the day
    after it and produces exactly the records an uninterrupted run would.
    """
    cfg = config
    spec = spec or default_barn()
    growth = growth or default_growth(cfg)
    spd, dt_s = cfg.steps_per_day, cfg.dt_s
    W, times, obs_backed = _weather_array(weather_5min, cfg, spec)
    P_pa = W[:, 4] * 100.0
    ccll = _ccll_map(ccll_daily)          # context labels are recorded in every scenario;
    use_prior = cfg.use_ccll              # the soft priors reach the MPC only in B3
    if cfg.use_sarg and sarg_ref is None:
        sarg_ref = sarg_reference(growth, cfg.n_days)   # growth models are stateless objects
    ref = _ref_map(sarg_ref) if cfg.use_sarg else {}
    ctrl, base_params = build_controller(cfg, spec)
    if controller is not None:
        ctrl = controller
        p = getattr(ctrl, "params", None)
        base_params = p if hasattr(p, "weights") else None
    rl, tuner = _learners(cfg)
    fc = make_forecast(cfg.forecast, cfg.seed)
    H = cfg.horizon_steps
    dates = pd.date_range(cfg.start_date, periods=cfg.n_days, freq="D").strftime("%Y-%m-%d").tolist()
    hours = (np.arange(spd) * dt_s / 3600.0) % 24.0
    act = np.asarray(activity_factor(hours), float)
    ctrl.reset()
    eta_pad = float(spec.cooler.saturation_efficiency)

    def t_floor(d: int) -> float:
        """Barn-feasible floor of T_high for day d (day-ahead weather, as the MPC forecast)."""
        if d > cfg.n_days:
            return math.nan
        a = (d - 1) * spd
        return feasible_t_high_c(W[a:a + spd, 0], W[a:a + spd, 1], P_pa[a:a + spd], eta_pad)

    # ---- state (everything the checkpoint carries) ------------------------------------------
    if resume is None:
        rng = np.random.default_rng(cfg.seed)
        g_state = growth.init()
        rec_prev = _entry_record(growth, g_state)
        rec_prev["adg_kg"] = ENTRY_ADG_KG
        rec_prev["hp_w_head"] = float(cigr_total_heat_w(rec_prev["bw_kg"], ENTRY_ADG_KG))
        rec_prev.setdefault("limiting_factor", "")
        u_prev = np.array([0.2, 0.0, 0.0, 0.28, 0.0])
        load0 = HerdLoad(cfg.n_head, rec_prev["bw_kg"], ENTRY_ADG_KG, rec_prev["hp_w_head"])
        x = np.asarray(sim.initial_state(W[0], spec, load0, u_prev), float)
        day0 = 0
        feat0 = None
        phase_next = _phase(ref, 1)
        guidance = _make_guidance(cfg, rec_prev, feat0, phase_next, {"t_high_floor_c": t_floor(1)},
                                  ccll.get(dates[0]) if use_prior else None)
        tuner_m = {n: 1.0 for n in tuner.names}
        tuner_acc: list[float] = []
        totals = {"steps": 0, "comfort_fixed": 0, "unsafe": 0}
        growth_updates = 0
    else:
        _check_resume(resume, cfg)
        rng = np.random.default_rng()
        rng.bit_generator.state = resume["rng"]
        g_state = growth.state_from_json(resume["growth_state"])
        rec_prev = dict(resume["rec_prev"])
        u_prev = np.asarray(resume["u_prev"], float)
        x = np.asarray(resume["x"], float)
        day0 = int(resume["day"])
        guidance = Guidance(**resume["guidance"])
        _set_ctrl_state(ctrl, resume["controller"])
        from models.control.rl_bias import RLBias
        from models.control.tuner import BayesTuner

        rl = RLBias.from_dict(resume["rl"])
        tuner = BayesTuner.from_dict(resume["tuner"])
        tuner_m = dict(resume["tuner_m"])
        tuner_acc = list(resume["tuner_acc"])
        totals = dict(resume["totals"])
        growth_updates = int(resume["growth_updates"])

    u_cmd = Command.from_array(u_prev)
    day_rows: list[dict] = []
    kept_steps: list[pd.DataFrame] = []
    t_wall0 = time.perf_counter()
    steps_run = 0
    decide_s = 0.0
    state_box: dict = {}

    def checkpoint_fn() -> dict:
        return state_box["ck"]

    for day in range(day0 + 1, cfg.n_days + 1):
        k0 = (day - 1) * spd
        date = dates[day - 1]
        # ---- start of day: learners shape the guidance of the day ----------------------------
        ctx = ccll.get(date, {})
        ctx_id = str(ctx.get("context_id", ""))
        phase = _phase(ref, day)
        g_day = guidance
        if cfg.use_rl:
            g_day = rl.propose(ctx_id, phase).apply(g_day)
        if base_params is not None and cfg.use_tuner and (day - 1) % cfg.tuner_period_days == 0:
            tuner_m = tuner.propose()
        if base_params is not None:
            ctrl.params = replace(base_params, weights=base_params.weights.scaled(**tuner_m))
            from models.control.mpc_candidate import effective_weights

            ew = effective_weights(ctrl.params.weights, ctrl._guidance(g_day), ctrl.params.use_bio)
            wts = (ew.a_c, ew.a_e, ew.a_sw, ew.b_bio)
        else:
            wts = (math.nan,) * 4
        load_hp = float(rec_prev["hp_w_head"])
        load_bw = float(rec_prev["bw_kg"])
        # the gain only feeds CIGR when no heat is given; HerdLoad takes 0..3.33 kg/d, so a day
        # of weight loss (heat stress, mobilisation) enters as 0
        load_adg = min(3.0, max(0.0, float(rec_prev.get("adg_kg", ENTRY_ADG_KG))))
        loads = [HerdLoad(cfg.n_head, load_bw, load_adg, load_hp, float(a)) for a in act]
        buf = new_buffer(spd)
        gcols = ("t_low_c", "t_high_c", "thi_max", "tnz_low_c", "tnz_high_c", "lambda_comfort",
                 "lambda_energy", "lambda_vent_heat", "beta_bio", "vent_bias", "heat_bias",
                 "comfort_weight_adj")
        for c in gcols:
            buf[:, IDX[c]] = getattr(g_day, c)
        buf[:, IDX["w_a_c"]], buf[:, IDX["w_a_e"]], buf[:, IDX["w_a_sw"]], buf[:, IDX["w_b_bio"]] = wts
        buf[:, IDX["hp_load_w_head"]] = load_hp
        buf[:, IDX["bw_load_kg"]] = load_bw
        buf[:, IDX["activity"]] = act
        buf[:, IDX["t_out_c"]:IDX["ghi_wm2"] + 1] = W[k0:k0 + spd, :4]
        inter_txt: list[str] = [""] * spd
        has_last = hasattr(ctrl, "last")
        ke = cfg.decide_every_steps
        safety = getattr(ctrl, "safety", None)
        if ke > 1 and safety is None:
            raise ValueError("decide_every_steps > 1 needs a controller with a safety filter")
        g_safe = ctrl._guidance(g_day) if hasattr(ctrl, "_guidance") else g_day
        held_cmd = u_cmd

        # ---- the 5-minute loop ---------------------------------------------------------------
        for s in range(spd):
            k = k0 + s
            w = W[k]
            p = P_pa[k]
            rh = float(psy.relative_humidity(x[0], x[2], p))
            thi = float(psy.thi_nrc(x[0], rh))
            obs = Observation(time_s=k * dt_s, x=x, w=w, W=fc(W, k, H), u_prev=u_cmd,
                              load=loads[s], t_in_c=float(x[0]), rh_in_pct=rh,
                              co2_ppm=float(x[3]), thi_in=thi, hour_local=float(hours[s]))
            t0 = time.perf_counter()
            held = ke > 1 and s % ke != 0
            if held:   # move blocking in time: the last decision, re-checked by the safety filter
                cmd = safety.apply(held_cmd, obs, g_safe)
            else:
                cmd = ctrl.decide(obs, g_day)
                held_cmd = Command.from_array(cmd.as_array(), reason=cmd.reason + " | held")
            dec = time.perf_counter() - t0
            u = cmd.as_array()
            x_next, fl = sim.step(x, u, w, loads[s], spec, dt_s)
            row = buf[s]
            row[0:4] = x[0], x[1], x[2], rh
            row[4] = thi
            row[5] = x[3]
            row[IDX["u_vent"]:IDX["u_light"] + 1] = u
            if held:
                row[IDX["n_candidates"]] = 0
                row[IDX["n_feasible"]] = 0
            elif has_last and ctrl.last:
                L = ctrl.last
                row[IDX["cost_total"]] = L.get("J", math.nan)
                row[IDX["cost_comfort"]] = L.get("comfort", math.nan)
                row[IDX["cost_energy"]] = L.get("energy", math.nan)
                row[IDX["cost_safety"]] = L.get("safety", math.nan)
                row[IDX["cost_conflict"]] = L.get("conflict", math.nan)
                row[IDX["cost_switching"]] = L.get("switching", math.nan)
                row[IDX["bio_benefit"]] = L.get("bio", math.nan)
                row[IDX["n_candidates"]] = L.get("n_candidates", 1)
                row[IDX["n_feasible"]] = L.get("n_feasible", 1)
            else:
                row[IDX["n_candidates"]] = 1
                row[IDX["n_feasible"]] = 1
            row[IDX["n_interventions"]] = len(cmd.interventions)
            if cmd.interventions:
                inter_txt[s] = " | ".join(cmd.interventions)
            row[IDX["e_fan_kwh"]] = fl.e_fan_kwh
            row[IDX["e_heat_kwh"]] = fl.e_heat_kwh
            row[IDX["fuel_kwh"]] = fl.fuel_kwh
            row[IDX["e_cool_kwh"]] = fl.e_cool_kwh
            row[IDX["e_light_kwh"]] = fl.e_light_kwh
            row[IDX["water_l"]] = fl.water_l
            decide_s += dec
            x = np.asarray(x_next, float)
            u_cmd = cmd
        steps_run += spd

        # ---- vectorised per-step indicators ---------------------------------------------------
        U_day = buf[:, IDX["u_vent"]:IDX["u_light"] + 1]
        Xd = buf[:, [IDX["t_in_c"], IDX["t_struct_c"], IDX["w_in_kgkg"], IDX["co2_ppm"]]]
        buf[:, IDX["air_speed_ms"]] = sim.derived(Xd, W[k0:k0 + spd], spec, U_day)["air_speed_ms"]
        t_in, rh_in, thi_in, co2 = Xd[:, 0], buf[:, IDX["rh_in_pct"]], buf[:, IDX["thi_in"]], Xd[:, 3]
        band = ((t_in >= g_day.t_low_c) & (t_in <= g_day.t_high_c) & (thi_in <= g_day.thi_max)
                & (rh_in >= g_day.rh_min_pct) & (rh_in <= g_day.rh_max_pct))
        fixed = ((t_in >= EVAL_BAND.t_low_c) & (t_in <= EVAL_BAND.t_high_c) & (thi_in <= EVAL_BAND.thi_max)
                 & (rh_in >= EVAL_BAND.rh_min_pct) & (rh_in <= EVAL_BAND.rh_max_pct))
        unsafe = ((co2 > LIMITS.co2_hard_ppm) | (rh_in > LIMITS.rh_hard_pct) | (thi_in >= LIMITS.thi_danger)
                  | (t_in < LIMITS.t_min_safe_c) | (t_in > LIMITS.t_max_safe_c))
        kwh = (buf[:, IDX["e_fan_kwh"]] + buf[:, IDX["fuel_kwh"]] + buf[:, IDX["e_cool_kwh"]]
               + buf[:, IDX["e_light_kwh"]])
        r_t = step_reward(band, unsafe, kwh, cfg.n_head, spd)
        buf[:, IDX["comfort"]] = band
        buf[:, IDX["comfort_fixed"]] = fixed
        buf[:, IDX["unsafe"]] = unsafe
        buf[:, IDX["reward"]] = r_t

        # ---- daily aggregation -> growth -> SARG -> guidance for day + 1 ---------------------
        agg = day_aggregate(buf, W[k0:k0 + spd], P_pa[k0:k0 + spd])
        iday = indoor_day(agg["t_in_mean_c"], min(100.0, agg["rh_in_mean_pct"]), agg["air_speed_mean_ms"],
                          agg["t_in_min_c"], agg["t_in_max_c"], agg["vp_in_kpa"], agg["pressure_kpa"])
        g_state, out = growth.step_day(g_state, iday)
        growth_updates += 1
        rec = herd_outputs(out)
        bio_ok, bio_flags = clean_bio_row(rec)
        ref_d = ref.get(day)
        feat = feature_bio_row({**rec, "heat_frac": agg["heat_frac"], "cold_frac": agg["cold_frac"]},
                               ref_d, float(rec_prev.get("bw_kg", math.nan)) if day > 1 else math.nan)
        cconf = float(ctx.get("confidence", math.nan)) if ccll else 1.0
        ctx_sarg = context_sarg_row(feat, phase, (ref_d or {}).get("diet", ""), bio_ok,
                                    cconf if math.isfinite(cconf) else 0.0)
        next_date = dates[day] if day < cfg.n_days else None
        prior = ccll.get(next_date) if (next_date and use_prior) else None
        guidance_next = _make_guidance(cfg, rec, feat, _phase(ref, day + 1),
                                       {**agg, "t_high_floor_c": t_floor(day + 1)}, prior)
        r_d = daily_reward(r_t, rec["adg_kg"], float((ref_d or {}).get("adg_ref_kg", math.nan)))
        if cfg.use_rl:
            rl.update(r_d)
        if base_params is not None and cfg.use_tuner:
            tuner_acc.append(r_d)
            if day % cfg.tuner_period_days == 0 or day == cfg.n_days:
                tuner.update(float(np.mean(tuner_acc)))
                tuner_acc = []
        totals["steps"] += spd
        totals["comfort_fixed"] += int(fixed.sum())
        totals["unsafe"] += int(unsafe.sum())

        steps_df = steps_frame(buf, times.iloc[k0:k0 + spd], day, ctx_id, phase, inter_txt)
        day_row = dict(
            day=day, date=date, bw_kg=rec["bw_kg"], adg_kg=rec["adg_kg"], dmi_kg=rec["dmi_kg"],
            fe=rec["fe"], hp_w_head=rec["hp_w_head"], hp_sensible_w_head=rec["hp_sensible_w_head"],
            hp_latent_w_head=rec["hp_latent_w_head"], lct_c=rec["lct_c"], uct_c=rec["uct_c"],
            limiting_factor=rec["limiting_factor"], growth_updates=1,
            hp_load_w_head=load_hp, bw_load_kg=load_bw,
            # guidance produced today (in force on day + 1)
            t_low_c=guidance_next.t_low_c, t_high_c=guidance_next.t_high_c,
            thi_max=guidance_next.thi_max, lambda_comfort=guidance_next.lambda_comfort,
            lambda_energy=guidance_next.lambda_energy, lambda_vent_heat=guidance_next.lambda_vent_heat,
            beta_bio=guidance_next.beta_bio, tnz_low_c=guidance_next.tnz_low_c,
            tnz_high_c=guidance_next.tnz_high_c, phase_next=guidance_next.phase,
            # contexts of today
            context_id=ctx_id, ccll_confidence=float(ctx.get("confidence", math.nan)), phase=phase,
            **{k: feat[k] for k in ("bw_dev_pct", "adg_ratio", "fi_ratio", "fe_ratio", "hp_ratio",
                                    "risk_level", "dbw_kg")},
            **{("sarg_confidence" if k == "confidence" else k): v for k, v in ctx_sarg.items()},
            bw_ref_kg=float((ref_d or {}).get("bw_ref_kg", math.nan)),
            adg_ref_kg=float((ref_d or {}).get("adg_ref_kg", math.nan)),
            **agg,
            comfort_pct=100.0 * float(fixed.mean()), comfort_band_pct=100.0 * float(band.mean()),
            unsafe_pct=100.0 * float(unsafe.mean()), reward=r_d,
            n_interventions=int(buf[:, IDX["n_interventions"]].sum()),
            # data quality
            bio_ok=bool(bio_ok), bio_flags=bio_flags,
            weather_obs_backed_frac=float(obs_backed[k0:k0 + spd].mean()),
            failsafe_steps=int(sum("failsafe" in t for t in inter_txt)),
        )
        rec_prev = rec
        guidance = guidance_next
        # the state after day `day`, as JSON-able plain data (everything the next day reads)
        state_box["ck"] = {
            "kind": CHECKPOINT_KIND, "version": CHECKPOINT_VERSION, "config_hash": cfg.config_hash(),
            "day": day, "x": [float(v) for v in x], "u_prev": [float(v) for v in u_cmd.as_array()],
            "growth_state": growth.state_to_json(g_state), "rec_prev": _jsonable(rec),
            "guidance": _guidance_to_dict(guidance), "controller": _ctrl_state(ctrl),
            "rl": rl.to_dict(), "tuner": tuner.to_dict(), "tuner_m": dict(tuner_m),
            "tuner_acc": list(tuner_acc), "totals": dict(totals), "growth_updates": growth_updates,
            "rng": rng.bit_generator.state}
        if on_day is not None:
            on_day(day, steps_df, day_row, checkpoint_fn)
        day_rows.append(day_row)
        if cfg.keep_steps:
            kept_steps.append(steps_df)
        if progress is not None:
            el = time.perf_counter() - t_wall0
            progress(day, cfg.n_days, steps_run / el if el > 0 else math.nan,
                     100.0 * totals["comfort_fixed"] / max(1, totals["steps"]))

    wall = time.perf_counter() - t_wall0
    final = state_box.get("ck") or (resume or {})
    return EpisodeResult(
        days=pd.DataFrame(day_rows), steps=pd.concat(kept_steps, ignore_index=True) if kept_steps else None,
        days_done=int(final.get("day", day0)), wall_s=wall,
        steps_per_s=steps_run / wall if wall > 0 else math.nan, final_state=final,
        meta={"scenario": cfg.scenario, "config_hash": cfg.config_hash(), "steps_run": steps_run,
              "decide_s": decide_s})


def _phase(ref: dict, day: int) -> str:
    r = ref.get(day)
    return str(r.get("phase", "")) if r is not None else ""


def _make_guidance(cfg: EpisodeConfig, rec: dict, feat: dict | None, phase: str, agg: dict,
                   prior: dict | None) -> Guidance:
    """Gamma for the next day by scenario: B0/B1 the fixed default band; B2 the growth-driven
    rules without reference, phase or priors; B3 the full SARG rules with CCLL priors."""
    if not cfg.guidance_from_growth:
        return Guidance()
    if not cfg.use_sarg:
        feat = None if feat is None else {**feat, "hp_ratio": math.nan, "fe_ratio": math.nan,
                                          "adg_ratio": math.nan}
    return guidance_for_day(rec, feat, phase or None, agg, prior if cfg.use_ccll else None)


def _check_resume(resume: dict, cfg: EpisodeConfig) -> None:
    if resume.get("kind") != CHECKPOINT_KIND:
        raise ValueError(f"resume: not an episode checkpoint (kind {resume.get('kind')!r})")
    if resume.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"resume: checkpoint version {resume.get('version')} != {CHECKPOINT_VERSION}")
    if resume.get("config_hash") != cfg.config_hash():
        raise ValueError(f"resume: checkpoint was made with config {resume.get('config_hash')}, "
                         f"this run is {cfg.config_hash()}")
    if not 0 <= int(resume.get("day", -1)) <= cfg.n_days:
        raise ValueError(f"resume: checkpoint day {resume.get('day')} outside 0..{cfg.n_days}")


def _jsonable(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, (np.floating, np.integer)):
            v = v.item()
        elif isinstance(v, np.ndarray):
            v = v.tolist()
        out[k] = v
    return out


_default_growth = default_growth
