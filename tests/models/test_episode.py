"""The coupled episode: exact resume, coupling checks that pass and fail, herd-load physics,
guidance by scenario. Growth is the test-only stand-in (tests/models/_episode_growth_standin.py);
the climate simulator and controllers are the real ones."""

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _episode_growth_standin import StandinGrowth, synthetic_weather

from models.climate import simulator as sim
from models.climate.herd_load import HerdLoad
from models.climate.spec import default_barn
from models.control.baselines import ConstantController
from models.control.command import Command
from models.episode import EpisodeConfig, run_episode
from models.episode.checks import ALL_CHECKS, run_all
from models.guidance.sarg import sarg_reference

SMALL_MPC = {"n_vent_levels": 3, "n_heat_levels": 2, "n_cool_levels": 1, "horizon_steps": 3}
START = "2016-01-10"


def _ccll(start, n):
    d = pd.date_range(start, periods=n)
    return pd.DataFrame({"date": d, "context_id": [f"C{i % 3:02d}" for i in range(n)],
                         "confidence": 0.8, "vent_bias": np.linspace(-0.2, 0.2, n), "heat_bias": 0.1,
                         "comfort_weight_adj": 0.05})


class Collect:
    def __init__(self):
        self.steps, self.days, self.cks = [], [], {}

    def __call__(self, day, steps_df, day_row, checkpoint_fn):
        self.steps.append(steps_df)
        self.days.append(day_row)
        self.cks[day] = json.loads(json.dumps(checkpoint_fn()))   # must survive JSON

    def frames(self):
        return pd.concat(self.steps, ignore_index=True), pd.DataFrame(self.days)


def test_resume_from_checkpoint_is_bit_identical_to_an_uninterrupted_run():
    n = 6
    # 30-min steps keep the test fast; the loop does not depend on the step length
    cfg = EpisodeConfig(n_days=n, n_head=40, start_date=START, scenario="B3", seed=3,
                        forecast="noisy", tuner_period_days=2, steps_per_day=48, **SMALL_MPC)
    w = synthetic_weather(START, n, t_mean_c=2.0, steps_per_day=48)
    ccll = _ccll(START, n)
    ref = sarg_reference(StandinGrowth(40), n)
    a = Collect()
    run_episode(w, ccll, ref, cfg, on_day=a, growth=StandinGrowth(40))
    # first part: days 1..3 of a run, then a fresh process-like resume from the JSON checkpoint
    part = Collect()
    with pytest.raises(_Stop):
        run_episode(w, ccll, ref, cfg, on_day=_stop_after(part, 3), growth=StandinGrowth(40))
    rest = Collect()
    res = run_episode(w, ccll, ref, cfg, on_day=rest, resume=part.cks[3], growth=StandinGrowth(40))
    assert res.days_done == n
    s_all, d_all = a.frames()
    s_cut = pd.concat(part.steps + rest.steps, ignore_index=True)
    d_cut = pd.DataFrame(part.days + rest.days)
    pd.testing.assert_frame_equal(s_all, s_cut, check_exact=True)
    pd.testing.assert_frame_equal(d_all, d_cut, check_exact=True)
    # the learners really were active (so the resume carried real state)
    assert d_all["phase"].ne("").all() and s_all["context_id"].ne("").all()
    assert a.cks[n]["rl"]["steps"] == n and len(a.cks[n]["tuner"]["y"]) == n // 2
    # the CCLL forecast memory learned one day per day, under each day's context, and resumed
    assert a.cks[n]["forecast_memory"]["days"] == {"C00": 2, "C01": 2, "C02": 2}


class _Stop(Exception):
    pass


def _stop_after(col, day):
    def f(d, s, r, ck):
        col(d, s, r, ck)
        if d == day:
            raise _Stop
    return f


def test_resume_with_another_config_is_refused():
    n = 2
    w = synthetic_weather(START, n)
    cfg = EpisodeConfig(n_days=n, n_head=10, start_date=START, scenario="B0")
    c = Collect()
    run_episode(w, None, None, cfg, on_day=c, growth=StandinGrowth(10))
    with pytest.raises(ValueError, match="config"):
        run_episode(w, None, None, cfg.model_copy(update={"seed": 9}), resume=c.cks[1],
                    growth=StandinGrowth(10))


@pytest.fixture(scope="module")
def b0_run():
    n = 3
    cfg = EpisodeConfig(n_days=n, n_head=60, start_date=START, scenario="B0")
    g = StandinGrowth(60)
    c = Collect()
    res = run_episode(synthetic_weather(START, n), None, None, cfg, on_day=c, growth=g)
    return c, res, g


def test_records_have_288_steps_per_day_one_growth_update_and_all_checks_pass(b0_run):
    c, _res, g = b0_run
    steps, days = c.frames()
    assert g.calls == 3 and len(days) == 3 and len(steps) == 3 * 288
    assert steps.groupby("day").size().tolist() == [288, 288, 288]
    for name, (ok, det) in run_all(steps, days).items():
        assert ok, (name, det)
    need = {"time_utc", "day", "t_in_c", "rh_in_pct", "thi_in", "co2_ppm", "context_id", "phase",
            "u_vent", "u_heat", "u_cool", "u_damper", "u_light", "cost_total", "n_candidates",
            "guidance_day", "reward", "n_interventions", "e_fan_kwh", "e_heat_kwh", "e_cool_kwh",
            "e_light_kwh", "water_l", "t_out_c", "rh_out_pct", "lambda_comfort", "w_a_c"}
    assert need <= set(steps.columns)
    dneed = {"day", "date", "bw_kg", "adg_kg", "dmi_kg", "fe", "hp_w_head", "limiting_factor",
             "t_low_c", "t_high_c", "context_id", "phase", "energy_kwh", "t_in_mean_c", "bio_ok"}
    assert dneed <= set(days.columns)
    # energy of the day is the sum of its steps (final energy: fan + fuel + pad + lights)
    e = steps.groupby("day")[["e_fan_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh"]].sum().sum(axis=1)
    np.testing.assert_allclose(days["energy_kwh"], e.to_numpy(), rtol=1e-12)


def _corruptions():
    def drop_step(s, d):
        return s.drop(index=300), d

    def shift_guidance(s, d):
        s = s.copy()
        s.loc[s["day"] == 2, "guidance_day"] = 2
        return s, d

    def wrong_load(s, d):
        s = s.copy()
        s.loc[s["day"] == 3, "hp_load_w_head"] *= 1.01
        return s, d

    def swap_time(s, d):
        s = s.copy()
        t = s["time_utc"].to_numpy().copy()
        t[[10, 11]] = t[[11, 10]]
        s["time_utc"] = t
        return s, d

    def double_growth(s, d):
        d = d.copy()
        d.loc[1, "growth_updates"] = 2
        return s, d

    def lost_guidance(s, d):
        s = s.copy()
        s.loc[s["day"] == 3, "t_high_c"] += 0.5
        return s, d

    return [("steps_per_day", drop_step), ("guidance_version", shift_guidance),
            ("herd_load_lag", wrong_load), ("time_ordered", swap_time),
            ("one_growth_update_per_day", double_growth), ("guidance_reaches_mpc", lost_guidance)]


@pytest.mark.parametrize("name, corrupt", _corruptions())
def test_each_check_fails_on_a_corrupted_frame(b0_run, name, corrupt):
    steps, days = b0_run[0].frames()
    s, d = corrupt(steps, days)
    ok, det = ALL_CHECKS[name](s, d)
    assert not ok, det


def test_heavier_herd_heats_the_winter_barn_as_the_steady_state_predicts():
    """Fixed commands, constant cold outdoor air: the herd heat of day d-1 drives day d. The
    daily mean indoor temperature must approach the simulator's closed-form steady state for
    that load, and rise with the herd's heat (CIGR heat grows with mass)."""
    n = 3
    spec = default_barn()
    u = Command(0.15, 0.0, 0.0, 0.25, 0.0)
    w = synthetic_weather(START, n, t_mean_c=-2.0, amp_k=0.0)
    w["ghi_wm2"] = 0.0
    out = {}
    for bw0 in (250.0, 600.0):
        cfg = EpisodeConfig(n_days=n, n_head=120, start_date=START, scenario="B0")
        c = Collect()
        run_episode(w, None, None, cfg, on_day=c, growth=StandinGrowth(120, bw0_kg=bw0),
                    controller=ConstantController(u))
        s, d = c.frames()
        out[bw0] = (s, d)
        # day 3: load = growth output of day 2; compare its mean with the steady state
        load = HerdLoad(120, float(d["bw_kg"].iloc[1]), float(d["adg_kg"].iloc[1]),
                        float(d["hp_w_head"].iloc[1]))
        w0 = w[["temp_c", "rh_pct", "wind_ms", "ghi_wm2", "pressure_hpa"]].iloc[0].to_numpy(float)
        x_ss = sim.steady_state(u.as_array(), w0, load, spec)
        t3 = s.loc[s["day"] == 3, "t_in_c"].mean()
        assert abs(t3 - float(x_ss[0])) < 0.5, (bw0, t3, float(x_ss[0]))
    s_l, d_l = out[250.0]
    s_h, d_h = out[600.0]
    assert (d_h["hp_w_head"] > 1.4 * d_l["hp_w_head"]).all()
    assert s_h.loc[s_h["day"] == 3, "t_in_c"].mean() > s_l.loc[s_l["day"] == 3, "t_in_c"].mean() + 1.0
    # the growing herd: day-to-day load rises, and so does the day-3 vs day-2 indoor mean
    assert d_l["hp_w_head"].is_monotonic_increasing


def test_guidance_by_scenario_b1_fixed_b2_follows_tnz_b3_adds_reference_and_phase():
    n = 2
    w = synthetic_weather(START, n, t_mean_c=4.0, steps_per_day=48)
    res = {}
    for sc, bw0 in (("B1", 200.0), ("B2", 200.0), ("B2", 600.0), ("B3", 200.0)):
        cfg = EpisodeConfig(n_days=n, n_head=30, start_date=START, scenario=sc, steps_per_day=48,
                            **SMALL_MPC)
        # B3 reference: a lighter herd, so the real herd's heat is >10 % above reference
        ref = sarg_reference(StandinGrowth(30, bw0_kg=150.0), n) if sc == "B3" else None
        c = Collect()
        run_episode(w, None, ref, cfg, on_day=c, growth=StandinGrowth(30, bw0_kg=bw0))
        res[(sc, bw0)] = c.frames()
    s1, _d1 = res[("B1", 200.0)]
    assert (s1["t_low_c"] == 10.0).all() and (s1["t_high_c"] == 20.0).all()
    _, d2l = res[("B2", 200.0)]
    _, d2h = res[("B2", 600.0)]
    # light herd (LCT about 5 degC) gets the 10 degC lower limit, heavy (LCT -5) the 5 degC one
    assert d2l["t_low_c"].iloc[-1] == pytest.approx(10.0, abs=0.2)
    assert d2h["t_low_c"].iloc[-1] == 5.0
    assert (d2l["phase"] == "").all()
    s3, d3 = res[("B3", 200.0)]
    assert (d3["hp_ratio"] > 1.1).all()
    # B3: heat above reference lowers the upper bound by 1 K and raises comfort priority
    assert (d3["t_high_c"] == d2l["t_high_c"] - 1.0).all()
    assert (d3["lambda_comfort"] > d2l["lambda_comfort"]).all()
    assert (d3["phase"] == "P1").all()
    # and it is what the MPC had in force the next day
    day2 = s3[s3["day"] == 2]
    assert (day2["t_high_c"] == d3["t_high_c"].iloc[0]).all()


def test_weather_that_does_not_cover_the_horizon_is_refused_with_its_row():
    w = synthetic_weather(START, 1)
    with pytest.raises(ValueError, match="rows"):
        run_episode(w, None, None, EpisodeConfig(n_days=5, start_date=START, scenario="B0"),
                    growth=StandinGrowth(2))
    w2 = synthetic_weather(START, 2).drop(index=100).reset_index(drop=True)
    with pytest.raises(ValueError, match="row 101"):
        run_episode(w2, None, None, EpisodeConfig(n_days=1, start_date=START, scenario="B0"),
                    growth=StandinGrowth(2))


@pytest.mark.slow
def test_resume_is_bit_identical_with_the_real_growth_model():
    """Same contract with models.growth barn mode (HerdState.to_dict/from_dict in the checkpoint)."""
    import yaml

    herd = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "herd_default.yaml")
                          .read_text())["herd"]
    n = 4
    cfg = EpisodeConfig(n_days=n, n_head=8, start_date=START, scenario="B3", seed=1, growth=herd,
                        steps_per_day=48, tuner_period_days=3, **SMALL_MPC)
    w = synthetic_weather(START, n, t_mean_c=3.0, steps_per_day=48)
    ccll = _ccll(START, n)
    from models.episode import default_growth

    ref = sarg_reference(default_growth(cfg), n)
    a = Collect()
    run_episode(w, ccll, ref, cfg, on_day=a)
    part = Collect()
    with pytest.raises(_Stop):
        run_episode(w, ccll, ref, cfg, on_day=_stop_after(part, 2))
    rest = Collect()
    run_episode(w, ccll, ref, cfg, on_day=rest, resume=part.cks[2])
    pd.testing.assert_frame_equal(a.frames()[0], pd.concat(part.steps + rest.steps, ignore_index=True),
                                  check_exact=True)
    pd.testing.assert_frame_equal(a.frames()[1], pd.DataFrame(part.days + rest.days), check_exact=True)
    d = a.frames()[1]
    assert (d["bw_kg"].diff().iloc[1:] > 0).all() and (d["hp_w_head"] > 0).all()


def test_decide_every_k_steps_holds_the_command_and_still_resumes_exactly():
    n = 2
    cfg = EpisodeConfig(n_days=n, n_head=20, start_date=START, scenario="B2", steps_per_day=48,
                        decide_every_steps=3, **SMALL_MPC)
    w = synthetic_weather(START, n, t_mean_c=1.0, steps_per_day=48)
    a = Collect()
    run_episode(w, None, None, cfg, on_day=a, growth=StandinGrowth(20))
    s, _ = a.frames()
    decided = s["n_candidates"] > 0
    assert (decided == (s["step"] % 3 == 0)).all()
    # between decisions the command only changes where the safety filter intervened
    u = s[["u_vent", "u_heat", "u_cool"]].to_numpy()
    same = (np.abs(np.diff(u, axis=0)).max(axis=1) == 0)
    held_next = ~decided.to_numpy()[1:]
    assert (same[held_next] | (s["n_interventions"].to_numpy()[1:][held_next] > 0)).all()
    part = Collect()
    with pytest.raises(_Stop):
        run_episode(w, None, None, cfg, on_day=_stop_after(part, 1), growth=StandinGrowth(20))
    rest = Collect()
    run_episode(w, None, None, cfg, on_day=rest, resume=part.cks[1], growth=StandinGrowth(20))
    pd.testing.assert_frame_equal(s, pd.concat(part.steps + rest.steps, ignore_index=True), check_exact=True)
    with pytest.raises(ValueError, match="divide"):
        EpisodeConfig(steps_per_day=48, decide_every_steps=5)


def test_growing_herd_warms_the_winter_barn_day_by_day_as_the_steady_state_slope_predicts():
    """Fixed command, constant cold air: the herd grows, its heat (growth output of the day
    before) rises every day, and the daily mean indoor temperature rises with it; the late
    day-to-day rise matches the simulator's closed-form steady-state slope dT/dHP."""
    n = 6
    spec = default_barn()
    u = Command(0.2, 0.0, 0.0, 0.28, 0.0)
    w = synthetic_weather(START, n, t_mean_c=-2.0, amp_k=0.0)
    w["ghi_wm2"] = 0.0
    cfg = EpisodeConfig(n_days=n, n_head=120, start_date=START, scenario="B0")
    c = Collect()
    run_episode(w, None, None, cfg, on_day=c, growth=StandinGrowth(120, bw0_kg=300.0),
                controller=ConstantController(u))
    s, _ = c.frames()
    t_mean = s.groupby("day")["t_in_c"].mean().to_numpy()
    load = s.groupby("day")["hp_load_w_head"].first().to_numpy()
    assert np.all(np.diff(load) > 0) and np.all(np.diff(t_mean) > 0)
    w0 = w[["temp_c", "rh_pct", "wind_ms", "ghi_wm2", "pressure_hpa"]].iloc[0].to_numpy(float)

    def t_ss(hp):
        return float(sim.steady_state(u.as_array(), w0, HerdLoad(120, 300.0, 1.0, hp), spec)[0])

    slope = (t_ss(load[-1]) - t_ss(load[-3])) / (load[-1] - load[-3])      # K per W/head
    rise = (t_mean[-1] - t_mean[-3]) / (load[-1] - load[-3])
    assert slope > 0
    assert rise == pytest.approx(slope, rel=0.3)


def test_a_day_of_weight_loss_does_not_break_the_herd_load():
    """Heat stress can make ADG negative; the load still carries the growth model's heat."""
    n = 2
    w = synthetic_weather(START, n, t_mean_c=33.0, amp_k=3.0)
    cfg = EpisodeConfig(n_days=n, n_head=10, start_date=START, scenario="B0")
    c = Collect()
    g = StandinGrowth(10, bw0_kg=700.0, heat_cut=0.8)     # 80 % per K above UCT: ADG < 0
    run_episode(w, None, None, cfg, on_day=c, growth=g,
                controller=ConstantController(Command(0.1, 0.0, 0.0, 0.2, 0.0)))
    s, d = c.frames()
    assert (d["adg_kg"] < 0).any()
    np.testing.assert_allclose(s.loc[s["day"] == 2, "hp_load_w_head"], d["hp_w_head"].iloc[0])


def test_with_the_eur_objective_the_learners_reward_is_minus_the_days_realised_cost_per_head():
    """Episode.day_reward on a made-up day: 0.2 kWh of fan electricity per step, 2 l of pad water
    per step, 6 h at THI 75, the herd at 80 % of its thermoneutral gain; against hand arithmetic
    at the eu prices. With the paper objective it is the source paper's daily reward."""
    from models.control.prices import price_scenario
    from models.episode.loop import Episode
    from models.episode.records import IDX, new_buffer
    from models.vocabulary import daily_reward

    cfg = EpisodeConfig(n_days=1, n_head=40, start_date=START, scenario="B3", steps_per_day=48, **SMALL_MPC)
    ep = Episode(synthetic_weather(START, 1, steps_per_day=48), None, None, cfg, growth=StandinGrowth(40))
    buf = new_buffer(48)
    for c in ("e_fan_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh", "water_l"):
        buf[:, IDX[c]] = 0.0
    buf[:, IDX["e_fan_kwh"]], buf[:, IDX["water_l"]] = 0.2, 2.0
    buf[:, IDX["thi_in"]] = np.where(np.arange(48) < 12, 75.0, 65.0)
    buf[:, IDX["reward"]] = 0.5
    herd = {"adg_kg": 0.8, "dmi_kg": 7.5, "adg_tn_kg_d": 1.0, "dmi_tn_kg_d": 8.0}
    eu = price_scenario("eu")
    g = ep.initial_state().guidance
    # feed at the phase ration the herd is fed at its weight (the grower below 350 kg)
    feed = float(eu.feed_eur_kg_dm_at(g.herd_bw_kg))
    assert g.herd_bw_kg < 350 and feed == pytest.approx(eu.ration_eur_kg_dm("grower"))
    want = (48 * (0.2 * eu.electricity_eur_kwh + 2.0 * eu.water_eur_m3 / 1000) / 40
            + (eu.live_weight_eur_kg * 1.0 + eu.fixed_eur_head_day) * 0.2 - feed * 0.5
            + 6.0 * (1.0 + 75.0 - 72.0) * eu.welfare_eur_head_h)   # 6 h at THI 75: 4 welfare units an hour
    assert ep.day_reward(buf, herd, g, 1.1) == pytest.approx(-want, rel=1e-12)
    paper = Episode(synthetic_weather(START, 1, steps_per_day=48), None, None,
                    cfg.model_copy(update={"objective": "paper"}), growth=StandinGrowth(40))
    assert paper.day_reward(buf, herd, g, 1.1) == daily_reward(buf[:, IDX["reward"]], 0.8, 1.1)


@pytest.mark.parametrize(("fields", "has_memory"), [
    ({"forecast": "noisy"}, True), ({"forecast": "perfect"}, False),
    ({"forecast": "noisy", "no_forecast_memory": True}, False), ({"forecast": "noisy", "no_ccll": True}, False),
    ({"forecast": "noisy", "scenario": "B2"}, False)])
def test_the_forecast_memory_runs_in_b3_with_ccll_and_a_forecast_that_errs(fields, has_memory):
    from models.episode.loop import Episode

    cfg = EpisodeConfig(n_days=1, n_head=40, start_date=START, steps_per_day=48, **{"scenario": "B3", **fields},
                        **SMALL_MPC)
    ep = Episode(synthetic_weather(START, 1, steps_per_day=48), _ccll(START, 1), None, cfg, growth=StandinGrowth(40))
    assert (ep.memory is not None) == has_memory
    assert (ep.loop.forecast is ep.memory) == has_memory
