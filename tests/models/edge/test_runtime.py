"""The online edge controller on closed-loop simulator traces: faults flagged and handled by a
safe fallback, comfort kept outside them, exact restart from the saved state, bounded online
adaptation, refused packages, and cold start versus package start (numbers printed)."""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _mini_episode import N_HEAD, SMALL_MPC, mini_episode
from _trace import (
    NOISE,
    faults_default,
    in_band,
    in_guidance_band,
    run_closed_loop,
    weather,
    within_welfare_limits,
)

from models.climate.spec import default_barn
from models.control.rl_bias import RLBias
from models.control.tuner import BayesTuner
from models.edge import adapt
from models.edge.package_content import build_setd_parts
from models.edge.policy import EdgeHerd, EdgePolicy, PackageMismatch
from models.edge.runtime import EdgeController, FallbackParams
from models.edge.state import EdgeState

HERD = EdgeHerd(n_head=N_HEAD, mean_weight_kg=252.0)
START = "2016-02-01T20:30:00Z"        # local midnight (UTC+03:30)
U = ["u_vent", "u_heat", "u_cool", "u_damper", "u_light"]


@pytest.fixture(scope="module")
def parts():
    s, d, m, r, ck, cfg, spec, _ = mini_episode()
    return build_setd_parts(s, d, m, r, ck, cfg, spec, {"run_id": "test"})


@pytest.fixture(scope="module")
def fault_run(parts):
    n = 432   # 1.5 days
    faults = faults_default(n)
    ctrl = EdgeController(EdgePolicy.from_parts(*parts), HERD)
    df = run_closed_loop(ctrl, weather(START, n, 4.0), n_head=N_HEAD, bw_kg=252.0, faults=faults, seed=1)
    return df, faults


def test_one_valid_non_conflicting_command_per_reading_through_every_fault(fault_run):
    df, _ = fault_run
    assert len(df) == 432
    u = df[U].to_numpy(float)
    assert np.isfinite(u).all() and (u >= 0).all() and (u <= 1).all()
    assert df["reason"].str.len().gt(0).all()


def test_every_detectable_fault_reading_gets_the_safe_fallback_with_an_alarm(fault_run):
    df, f = fault_run
    must = set(f["dropout"]) | set(f["spike"]) | set(f["clock_fwd"]) | set(list(f["clock_back"])[:3])
    must |= set(list(f["stuck"])[11:])          # stuck is visible from the 12th identical value
    fb = df.set_index("k")
    assert fb.loc[sorted(must), "fallback"].all()
    sel = fb.loc[sorted(must)]
    assert sel["alarm"].all()
    # safe command: minimum ventilation (or more if the safety filter asks); heater and pad off:
    # test_fallback_switches_off_the_pad_and_heater_it_interrupts, on a trace that heats and cools
    assert (sel.u_vent >= 0.1 - 1e-12).all() and (sel.u_vent <= 0.5).all()
    assert sel["reason"].str.startswith("FALLBACK").all()


def swing_weather(n: int) -> pd.DataFrame:
    """n readings from 10 h local: 35 degC with sun to 16 h, a cold front to -25 degC by 24 h, held
    (the control tests' hot-afternoon/cold-front trace, tests/models/control, with a colder and
    earlier night: at -20 degC from 04 h the package's MPC held the barn at the calves' LCT of
    5 degC with 8 heated steps in 30 h, too few to test the interlock on)."""
    hours = 10.0 + np.arange(n) / 12.0
    temp = np.interp(hours, [10, 16, 20, 24, 40], [35, 35, 0, -25, -25])
    ghi = np.clip(850 * np.sin(np.pi * (hours - 6.0) / 12.0), 0, None) * (hours < 18)
    return pd.DataFrame({"time_utc": pd.date_range(SWING_START, periods=n, freq="300s", tz="UTC"),
                         "t_out_c": temp, "rh_out_pct": np.clip(70 - 1.5 * temp, 10, 95), "wind_ms": 1.5,
                         "ghi_wm2": ghi, "pressure_hpa": 868.0, "hour_local": hours % 24.0})


SWING_START = "2016-02-02T06:30:00Z"   # 10 h local
SWING_HERD = EdgeHerd(n_head=20, mean_weight_kg=100.0)   # too little body heat for a -20 degC night


@pytest.fixture(scope="module")
def swing_fault_run():
    """The fault windows on the swing trace, with a package whose MPC may cool (the mini
    episode's searches one pad level, off: n_cool_levels 3 here)."""
    s, d, m, r, ck, cfg, spec, _ = mini_episode()
    parts = build_setd_parts(s, d, m, r, ck, {**cfg, "n_cool_levels": 3}, spec, {"run_id": "test-swing"})
    n = 360   # 30 h
    faults = faults_default(n)
    faults["dropout"] = [*faults["dropout"], *range(340, 346)]   # and 30 min in the heated night
    ctrl = EdgeController(EdgePolicy.from_parts(*parts), SWING_HERD)
    df = run_closed_loop(ctrl, swing_weather(n), n_head=SWING_HERD.n_head, bw_kg=SWING_HERD.mean_weight_kg,
                         faults=faults, seed=1)
    return df, faults


def test_heats_and_cools_through_the_faults_but_never_at_once(swing_fault_run):
    df, _ = swing_fault_run
    heating, cooling = df.u_heat > 0, df.u_cool > 0
    assert heating.sum() >= 12 and cooling.sum() >= 12, (heating.sum(), cooling.sum())
    assert not (heating & cooling).any(), df.loc[heating & cooling, "k"].tolist()[:10]


def test_fallback_switches_off_the_pad_and_heater_it_interrupts(swing_fault_run):
    """The safe command has no pad and, above the frost limit, no heat, also where the
    controller was cooling or heating right before the fault."""
    df, _ = swing_fault_run
    fb = df.set_index("k")
    falls = fb[fb.fallback]
    assert len(falls) >= 20
    before = fb.loc[[71, 339]]   # the readings before the two dropouts: pad on, heater on
    assert before.u_cool.iloc[0] > 0 and before.u_heat.iloc[1] > 0, before[["u_heat", "u_cool"]]
    last_trusted = fb.true_t_in_c.where(~fb.fallback).ffill().shift(1)   # what the frost rule reads
    assert (last_trusted.loc[falls.index] > FallbackParams().frost_c + 3 * NOISE["t_in_c"]).all()  # no frost
    assert (falls.u_cool == 0).all() and (falls.u_heat == 0).all(), falls.loc[(falls.u_cool > 0) | (falls.u_heat > 0)]


def test_fallback_happens_only_on_faults_and_the_controller_recovers_right_after(fault_run):
    df, f = fault_run
    injected = set(df.loc[df.injected != "", "k"])
    back_end = max(f["clock_back"]) + 1        # the clock jumps forward again: one stale reading
    allowed = injected | {back_end}
    assert set(df.loc[df.fallback, "k"]) <= allowed
    for window in ("dropout", "stuck", "clock_back"):
        after = max(f[window]) + 2
        assert not df.loc[df.k == after, "fallback"].item(), window
    for k in f["spike"]:
        assert not df.loc[df.k == k + 1, "fallback"].item()


def test_welfare_limits_are_kept_outside_the_faults(fault_run):
    """The package's EUR objective keeps the herd above its LCT and below the THI and CO2 limits
    (the band is a price there, not a target: its share is printed)."""
    df, _ = fault_run
    ok = df[(~df.fallback) & (df.k >= 24)]           # after a 2 h start-up from the initial state
    share = within_welfare_limits(ok).mean()
    print(f"\noutside faults: within welfare limits {100 * share:.1f} %, guidance band "
          f"{100 * in_guidance_band(ok).mean():.1f} %, fixed 10-20 degC band {100 * in_band(ok).mean():.1f} % "
          f"of {len(ok)} readings")
    assert share >= 0.95


def _readings(n, seed=0):
    rng = np.random.default_rng(seed)
    t = pd.date_range(START, periods=n, freq="300s")
    h = np.arange(n) / 12.0
    return [{"time_utc": t[i].isoformat(), "t_in_c": 14 + 2 * np.sin(h[i] / 4) + 0.1 * rng.standard_normal(),
             "rh_in_pct": 60 + rng.standard_normal(), "co2_ppm": 1500 + 30 * rng.standard_normal(),
             "t_out_c": 3 + 5 * np.sin(h[i] / 4) + 0.2 * rng.standard_normal(), "rh_out_pct": 65.0 + rng.standard_normal(),
             "wind_ms": 2.0 + 0.1 * rng.standard_normal(), "ghi_wm2": 0.0} for i in range(n)]


def test_a_restart_from_the_saved_state_continues_exactly_like_an_uninterrupted_run(parts):
    rd = _readings(330)                  # crosses a local midnight (adaptation at day end)
    rd[40]["t_in_c"] = None              # a fault before the cut
    a = EdgeController(EdgePolicy.from_parts(*parts), HERD)
    full = [a.step(r)[0] for r in rd]
    b = EdgeController(EdgePolicy.from_parts(*parts), HERD)
    first = [b.step(r)[0] for r in rd[:150]]
    saved = json.loads(json.dumps(b.state().to_dict()))
    c = EdgeController(EdgePolicy.from_parts(*parts), HERD, EdgeState.from_dict(saved))
    rest = [c.step(r)[0] for r in rd[150:]]
    assert first + rest == full
    assert c.state().day_index == a.state().day_index == 2 and len(c.state().day_rewards) == 1


def test_a_state_from_another_package_is_refused(parts):
    st = EdgeController(EdgePolicy.from_parts(*parts, package_sha256="a" * 64), HERD).state().to_dict()
    with pytest.raises(ValueError, match="another --state directory"):
        EdgeState.from_dict(st, package_sha256="b" * 64)


def test_online_adaptation_stays_inside_its_documented_limits():
    ad = adapt.EdgeAdapter(RLBias(seed=1), BayesTuner(seed=1), {"a_c": 1.0, "a_e": 1.0, "a_sw": 1.0, "b_bio": 1.0})
    rng = np.random.default_rng(0)
    for day in range(60):
        _, mult, _ = ad.start_day("C03", "P2")
        for v in mult.values():
            assert abs(math.log2(v)) <= adapt.TUNER_TRUST_LOG2 + 1e-12
        ad.end_day("C03", "P2", float(rng.choice([-50.0, 50.0])), float(rng.random()), float(rng.random()))
    q = np.array([v for row in ad.rl.q.values() for v in row])
    assert (np.abs(q) <= adapt.REWARD_CLIP + 1e-12).all()
    assert all(abs(o) <= adapt.PRIOR_OFFSET_MAX for o in ad.offsets["C03"])
    assert ad.rl._eps() <= adapt.EPSILON_MAX
    # warm days push the ventilation prior up and the heating prior down, never past the limit
    ad2 = adapt.EdgeAdapter(RLBias(seed=1), BayesTuner(seed=1, enabled=False), {})
    for _ in range(30):
        ad2.start_day("C09", "P3")
        ad2.end_day("C09", "P3", 0.5, 0.6, 0.0)
    assert ad2.offsets["C09"] == [adapt.PRIOR_OFFSET_MAX, -adapt.PRIOR_OFFSET_MAX]


def test_mismatched_packages_are_refused(parts):
    tables, docs = parts
    other = default_barn().model_dump(mode="json")
    other["altitude_m"] = 10.0
    with pytest.raises(PackageMismatch, match="another barn.*altitude_m"):
        EdgePolicy.from_parts(tables, docs, barn_spec=other)
    EdgePolicy.from_parts(tables, docs, barn_spec=default_barn().model_dump(mode="json"))   # same barn: ok
    with pytest.raises(PackageMismatch, match="content"):
        EdgePolicy.from_parts(tables, {**docs, "setd": {**docs["setd"], "content_version": 1}})
    with pytest.raises(PackageMismatch, match="every 300"):
        EdgePolicy.from_parts(tables, {**docs, "runtime": {**docs["runtime"], "dt_s": 600.0}})
    with pytest.raises(PackageMismatch, match="lacks tables"):
        EdgePolicy.from_parts({k: v for k, v in tables.items() if k != "coverage"}, docs)
    bad_cfg = {**docs["runtime"], "episode_config": {**docs["runtime"]["episode_config"], "unknown_knob": 1}}
    with pytest.raises(PackageMismatch, match="runtime doc unusable"):
        EdgePolicy.from_parts(tables, {**docs, "runtime": bad_cfg})


def test_cold_start_versus_package_start_on_the_same_trace(parts):
    """Report both; assert only what holds with margin (both keep the welfare limits of their
    EUR objective; the band shares are printed)."""
    n = 576
    res = {}
    for name, pol in (("package", EdgePolicy.from_parts(*parts)),
                      ("cold", EdgePolicy.cold_start(n_head=N_HEAD, **SMALL_MPC))):
        ctrl = EdgeController(pol, HERD)
        df = run_closed_loop(ctrl, weather(START, n, 4.0), n_head=N_HEAD, bw_kg=252.0, seed=2)
        df["day"] = df.k // 288
        days = pd.DataFrame(ctrl.state().day_rewards)
        res[name] = (df, days, ctrl)
        per_day = df.groupby("day").apply(lambda g: pd.Series({
            "welfare_pct": 100 * within_welfare_limits(g).mean(),
            "guidance_band_pct": 100 * in_guidance_band(g).mean(), "fixed_band_pct": 100 * in_band(g).mean(),
            "heat_mean": g.u_heat.mean()}), include_groups=False)
        print(f"\n{name}: context day 1 {ctrl.state().context or '-'}\n{per_day.round(2).to_string()}\n"
              f"daily reward {days['reward'].round(3).tolist()}")
    for name, (df, _, _) in res.items():
        assert within_welfare_limits(df[df.k >= 24]).mean() >= 0.95, name
    assert res["package"][2].state().context != "" and res["cold"][2].state().context == ""
    # the day's guidance is the herd on the barn (its weight, about 252 kg on arrival plus two
    # days of gain), not the reference herd's, and carries the trainer's prices
    for name, (_, _, ctrl) in res.items():
        assert abs(ctrl.g.herd_bw_kg - 252.0) < 6.0, (name, ctrl.g.herd_bw_kg)
        assert 0.3 < ctrl.g.adg_tn_kg_d < 2.0 and ctrl.g.dmi_tn_kg_d > ctrl.g.adg_tn_kg_d
    from models.control.prices import Prices, price_scenario
    trained = Prices(**parts[1]["runtime"]["prices"])
    assert trained == price_scenario(parts[1]["runtime"]["episode_config"]["prices"])
    g = res["package"][2].g                 # feed at the ration of the herd's weight
    assert g.prices == trained.at_weight(g.herd_bw_kg) and g.prices.feed_eur_kg_dm != trained.feed_eur_kg_dm


def test_a_cell_the_package_learned_is_exploited_with_at_most_the_capped_exploration():
    rl = RLBias(seed=4, epsilon=0.5)                      # episode exploration 0.5
    k = rl.key("C02", "P1")
    rl.q[k] = [0.0] * len(rl.actions)
    rl.n[k] = [1] * len(rl.actions)
    rl.q[k][7] = 1.0                                       # arm 7 clearly best
    ad = adapt.EdgeAdapter(rl, BayesTuner(seed=4, enabled=False), {})
    picks = []
    for _ in range(200):
        a, _, _ = ad.start_day("C02", "P1")
        picks.append(rl.actions.index(a))
        ad.end_day("C02", "P1", 0.0, 0.0, 0.0)             # a neutral day keeps arm 7 best
    share = np.mean(np.array(picks) == 7)
    assert share >= 1 - 2 * adapt.EPSILON_MAX, share       # eps capped at 0.05 (expected >= 0.95)


def test_actuator_feedback_far_from_the_command_raises_an_alarm_but_keeps_control(parts):
    ctrl = EdgeController(EdgePolicy.from_parts(*parts), HERD)
    rd = _readings(3)
    first, _, _ = ctrl.step(rd[0])
    ok, _, _ = ctrl.step({**rd[1], "fb_u_heat": first["u_heat"], "fb_u_vent": first["u_vent"]})
    assert not ok["alarm"] and "feedback" not in ok["flags"]
    bad, log, _ = ctrl.step({**rd[2], "fb_u_vent": min(1.0, ok["u_vent"] + 0.5)})   # fan not following
    assert bad["alarm"] and not bad["fallback"] and "feedback_mismatch:u_vent" in bad["flags"]
    assert "feedback_mismatch:u_vent" in log["flags"]


def test_a_package_trained_with_the_thermostat_is_refused(parts):
    tables, docs = parts
    rt = {**docs["runtime"], "episode_config": {**docs["runtime"]["episode_config"], "scenario": "B0"}}
    with pytest.raises(PackageMismatch, match="candidate MPC"):
        EdgePolicy.from_parts(tables, {**docs, "runtime": rt})


def test_an_empty_barn_between_batches_is_controlled_without_error(parts):
    """Zero head (the pen cleaned between batches): the herd config is accepted without a date
    or weight, the load the controller predicts with carries no herd heat, and every reading of
    a winter day gets a valid command of the controller itself, no fallback."""
    from models.climate.herd_load import herd_total_heat_w

    empty = EdgeHerd.from_dict({"herd": {"n_head": 0}})
    ctrl = EdgeController(EdgePolicy.from_parts(*parts), empty)
    df = run_closed_loop(ctrl, weather(START, 288, 4.0), n_head=0, bw_kg=252.0, seed=1)
    u = df[U].to_numpy(float)
    assert len(df) == 288 and np.isfinite(u).all() and (u >= 0).all() and (u <= 1).all()
    assert not df["fallback"].any() and not df["reason"].str.contains("internal error").any()
    load = ctrl._load(12.0)
    assert load.n_head == 0 and herd_total_heat_w(load, 15.0) == 0.0
    assert ctrl.herd_rec["hp_w_head"] == 0.0
    with pytest.raises(ValueError, match="n_head must be"):
        EdgeHerd(n_head=0.5)
    with pytest.raises(ValueError, match="exactly one"):
        EdgeHerd(n_head=40)
