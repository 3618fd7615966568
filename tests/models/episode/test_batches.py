"""Fattening in all-in/all-out batches: sale at the slaughter weight, an empty pen for the
cleaning gap, restock at entry, the same path again; first on the daily herd layer (barn mode
under a constant thermoneutral indoor day), then through the coupled episode loop."""

import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _episode_growth_standin import synthetic_weather

from models.episode import EpisodeConfig, run_episode
from models.episode.config import BatchConfig
from models.growth.barn_mode import BarnGrowthModel, default_herd_config

ENTRY_KG, ENTRY_AGE_D, SLAUGHTER_KG, GAP_D, N = 190.0, 165, 650.0, 14, 10
#: the optimum 10-15 degC of fattening bulls, RH 65 %, still air: no heat or cold stress
THERMONEUTRAL = {"t_mean_c": 12.5, "rh_pct": 65.0, "air_speed_ms": 0.3}


def _pen_run(n_days: int, **changes):
    cfg = default_herd_config(n_head=N, tnz="off", batches="all_in_all_out", entry_age_d=ENTRY_AGE_D,
                              entry_bw_kg=ENTRY_KG, slaughter_kg=SLAUGHTER_KG, gap_d=GAP_D,
                              horizon_days=1200, **changes)
    indoor = pd.DataFrame({k: np.full(n_days, v) for k, v in THERMONEUTRAL.items()})
    return BarnGrowthModel.run(cfg, indoor, keep_animals=True)


@pytest.fixture(scope="module")
def pen():
    """800 days of a 10-head pen with the default individual variation: two batches to 650 kg."""
    return _pen_run(800)


def _sales(days):
    return days.index[days["event"] == "sale"].tolist()


def test_each_batch_is_sold_on_the_first_day_its_mean_weight_reaches_the_slaughter_weight(pen):
    days, _ = pen
    sales = _sales(days)
    assert len(sales) == 2
    for i in sales:
        batch = days[(days["batch"] == days.at[i, "batch"]) & (days["n_head"] > 0)]
        reached = batch.index[batch["bw_mean_kg"] >= SLAUGHTER_KG]
        assert reached[0] == i                      # the first day at or above 650 kg
        assert days.at[i, "n_slaughtered"] == N     # the whole pen goes
        # live weight sold = heads x the mean end-of-day weight
        assert days.at[i, "kg_sold"] == pytest.approx(N * days.at[i, "bw_mean_kg"], rel=1e-12)
    assert days["n_slaughtered"].sum() == 2 * N     # nobody leaves on another day


def test_the_pen_is_empty_exactly_gap_days_with_no_heat_co2_or_moisture(pen):
    days, _ = pen
    for i in _sales(days):
        gap = days.iloc[i + 1:i + 1 + GAP_D]
        assert (gap["event"] == "cleaning").all() and (gap["n_head"] == 0).all()
        for k in ("hp_total_kw", "co2_kg_d", "moisture_kg_h", "dmi_total_kg", "kg_sold"):
            assert (gap[k] == 0.0).all(), k
        after = days.iloc[i + 1 + GAP_D] if i + 1 + GAP_D < len(days) else None
        if after is not None:
            assert after["n_head"] == N and after["day_on_feed"] == 1
            assert after["batch"] == days.at[i, "batch"] + 1


def test_restock_is_at_the_entry_weight_and_age(pen):
    days, animals = pen
    firsts = days.index[days["day_on_feed"] == 1]
    assert len(firsts) == 3
    for i in firsts:
        np.testing.assert_allclose(animals["bw_start_kg"][i], ENTRY_KG, rtol=1e-9)
        assert (animals["age_d"][i] == ENTRY_AGE_D).all()


def test_days_on_feed_are_the_weight_to_gain_over_the_mean_daily_gain(pen):
    """D days of mean gain ADG take the batch from entry to >= slaughter and D - 1 do not:
    (slaughter - entry) / ADG lies within one day below D."""
    days, _ = pen
    for i in _sales(days):
        batch = days[(days["batch"] == days.at[i, "batch"]) & (days["n_head"] > 0)]
        d = int(days.at[i, "day_on_feed"])
        assert d == len(batch)
        x = (SLAUGHTER_KG - ENTRY_KG) / batch["adg_mean_kg"].mean()
        assert d - 1 <= x <= d + 1e-9, (d, x)


def test_a_second_batch_repeats_the_first_on_the_same_climate():
    """Without individual variation the second batch is the first again, day by day."""
    days, _ = _pen_run(800, birth_weight_cv=0.0, potential_cv=0.0)
    occ = days[days["n_head"] > 0]
    b1, b2 = (occ[occ["batch"] == b].reset_index(drop=True) for b in (1, 2))
    assert len(b1) == len(b2) == int(days.loc[_sales(days)[0], "day_on_feed"])
    np.testing.assert_allclose(b2["bw_mean_kg"], b1["bw_mean_kg"], rtol=1e-12)
    np.testing.assert_allclose(b2["dmi_mean_kg"], b1["dmi_mean_kg"], rtol=1e-12)


def test_with_individual_variation_the_second_batch_stays_within_the_sampling_band(pen):
    """Each batch draws its own animals (potential cv 0.05): the pen mean of 10 has a cv of
    0.05 / sqrt(10) = 1.6 %, so days on feed of two batches differ by less than 3 x sqrt(2) x
    1.6 % = 6.7 %."""
    days, _ = pen
    d1, d2 = (int(days.at[i, "day_on_feed"]) for i in _sales(days))
    assert abs(d2 - d1) / d1 < 3 * math.sqrt(2) * 0.05 / math.sqrt(N)


E2E_SLAUGHTER_KG, E2E_GAP_D, E2E_N, E2E_DAYS = 205.0, 3, 20, 24
START = "2016-01-10"


@pytest.fixture(scope="module")
def episode():
    """24 winter days of the full twin (B3, a small MPC) with 20 bulls bought at 190 kg and sold
    at 205 kg: two short batches, each followed by a 3-day cleaning gap."""
    from models.growth.barn_mode import DEFAULT_DIET_PROGRAM

    cfg = EpisodeConfig(n_days=E2E_DAYS, n_head=E2E_N, start_date=START, scenario="B3", n_vent_levels=3,
                        n_heat_levels=2, n_cool_levels=1, horizon_steps=3, keep_steps=True,
                        growth={"diet_program": DEFAULT_DIET_PROGRAM},
                        batches=BatchConfig(slaughter_kg=E2E_SLAUGHTER_KG, gap_d=E2E_GAP_D))
    res = run_episode(synthetic_weather(START, E2E_DAYS), None, None, cfg)
    return res.days, res.steps


def test_in_the_episode_the_batch_is_sold_the_pen_cleaned_and_restocked(episode):
    days, _ = episode
    sales = days.index[days["herd_event"] == "sale"].tolist()
    assert len(sales) == 2 and days["heads_sold"].sum() == 2 * E2E_N
    for i in sales:
        batch = days[(days["batch"] == days.at[i, "batch"]) & (days["heads_present"] > 0)]
        assert batch.index[batch["bw_kg"] >= E2E_SLAUGHTER_KG][0] == i
        assert days.at[i, "kg_sold"] == pytest.approx(E2E_N * days.at[i, "bw_kg"], rel=1e-12)
        gap = days.iloc[i + 1:i + 1 + E2E_GAP_D]
        assert len(gap) == E2E_GAP_D and (gap["heads_present"] == 0).all()
        assert (gap["herd_event"] == "cleaning").all() and (gap["day_on_feed"] == 0).all()
        assert gap["bw_kg"].isna().all()            # no animal, no herd figure
        if i + 1 + E2E_GAP_D < len(days):
            new = days.iloc[i + 1 + E2E_GAP_D]
            assert new["day_on_feed"] == 1 and new["heads_present"] == E2E_N
            assert new["batch"] == days.at[i, "batch"] + 1
            assert ENTRY_KG < new["bw_kg"] < ENTRY_KG + 3.0     # one day's gain above entry


def test_an_empty_pen_puts_no_herd_heat_or_co2_into_the_plant(episode):
    """With no animals the only CO2 source is the direct-fired heater: over a step without fuel
    the indoor CO2 (above the outdoor level) cannot rise. With the herd in, it does."""
    days, steps = episode
    empty = set(days.loc[days["heads_present"] == 0, "day"])
    assert len(empty) == 2 * E2E_GAP_D
    s = steps.sort_values(["day", "step"]).reset_index(drop=True)
    rise = s["co2_ppm"].shift(-1) - s["co2_ppm"]
    no_fuel = (s["fuel_kwh"] == 0.0) & s["day"].eq(s["day"].shift(-1))
    in_gap = s["day"].isin(empty)
    assert (s.loc[in_gap, "hp_load_w_head"] == 0.0).all()
    assert no_fuel[in_gap].sum() > 50                          # the check has steps to look at
    assert (rise[in_gap & no_fuel] <= 1e-9).all()
    assert (rise[~in_gap & no_fuel] > 0.0).any()               # the herd's CO2 shows


def test_the_sarg_reference_and_phases_restart_with_each_batch(episode):
    days, _ = episode
    occ = days[days["heads_present"] > 0]
    b1, b2 = (occ[occ["batch"] == b].set_index("day_on_feed") for b in (1, 2))
    common = b1.index.intersection(b2.index)
    assert len(common) >= 5
    np.testing.assert_array_equal(b2.loc[common, "bw_ref_kg"], b1.loc[common, "bw_ref_kg"])
    assert (b2.loc[common, "phase"] == b1.loc[common, "phase"]).all()
    assert b1.loc[1, "bw_ref_kg"] == pytest.approx(ENTRY_KG, abs=3.0)   # the reference starts at entry


def test_the_calves_are_bought_on_the_first_day_of_each_batch(episode):
    """Every batch's first day on feed (the episode's first day too) buys the whole pen at the
    entry weight; no other day buys anything."""
    days, _ = episode
    first = days["day_on_feed"] == 1
    assert first.sum() == 2 and bool(first.iloc[0])
    assert (days.loc[first, "heads_bought"] == E2E_N).all()
    np.testing.assert_allclose(days.loc[first, "kg_bought"], E2E_N * ENTRY_KG, rtol=1e-9)
    assert (days.loc[~first, "heads_bought"] == 0).all() and (days.loc[~first, "kg_bought"] == 0.0).all()
    # two batches bought and sold; the third would enter after the last day
    assert days["heads_bought"].sum() == days["heads_sold"].sum() == 2 * E2E_N


def test_the_coupling_checks_pass_across_sales_cleaning_and_restock(episode):
    """The herd load of a day is the herd of the day before, an empty pen none and a new batch's
    first day its entry load: every coupling check of the single_episode asset holds across the
    two sales, the cleaning gaps and the restock (the batch boundaries are in the frames)."""
    from models.episode.checks import run_all

    days, steps = episode
    assert (days["heads_present"] == 0).any() and (days["heads_bought"].iloc[1:] > 0).any()
    results = run_all(steps, days)
    assert all(ok for ok, _ in results.values()), {k: d for k, (ok, d) in results.items() if not ok}


def test_the_herd_load_check_still_finds_a_load_taken_from_the_wrong_day(episode):
    """The load check of a batched episode fails when an occupied day's load is not the day
    before's herd heat."""
    from models.episode.checks import check_herd_load_lag

    days, steps = episode
    occupied = days.loc[(days["heads_present"] > 0) & (days["heads_bought"] == 0), "day"].iloc[2]
    wrong = steps.copy()
    wrong.loc[wrong["day"] == occupied, "hp_load_w_head"] *= 1.01
    ok, det = check_herd_load_lag(wrong, days)
    assert not ok and det["mismatch"][0]["day"] == occupied


def test_calves_entering_at_birth_are_bought_once_though_they_eat_no_dry_matter_for_days():
    """A herd entering at birth without batches drinks milk for days before it eats dry matter:
    the pen reports its purchase on day 1 only (heads and live weight at entry), never again."""
    from models.guidance.growth_port import BarnGrowthAdapter, indoor_day

    g = BarnGrowthAdapter(default_herd_config(n_head=N, tnz="off", entry_age_d=1, horizon_days=200), n_head=N)
    state = g.init()
    first = g.pen(state)
    assert first["bought"] == N and first["kg_bought"] == pytest.approx(float(np.sum(state.bw_kg)), rel=1e-12)
    dmi = []
    for _ in range(20):
        state, out = g.step_day(state, indoor_day(12.5, 65.0, 0.3))
        dmi.append(out["dmi_total_kg"])
        assert g.pen(state)["bought"] == 0 and g.pen(state)["kg_bought"] == 0.0
    assert dmi[0] == 0.0                     # the case: days without dry matter after entry


def test_the_coupling_checks_pass_for_calves_entering_at_birth_without_batches():
    """The paper's herd (calves at birth, no batches, milk before dry matter): each day's load is
    the day before's herd heat; no day after the first is an entry day."""
    from models.episode.checks import run_all
    from models.growth.barn_mode import DEFAULT_DIET_PROGRAM

    cfg = EpisodeConfig(n_days=4, n_head=E2E_N, start_date=START, scenario="B3", n_vent_levels=3,
                        n_heat_levels=2, n_cool_levels=1, horizon_steps=3, keep_steps=True, batches=None,
                        growth={"diet_program": DEFAULT_DIET_PROGRAM, "entry_age_d": 1})
    res = run_episode(synthetic_weather(START, cfg.n_days), None, None, cfg)
    assert res.days["heads_bought"].tolist() == [E2E_N, 0, 0, 0]
    assert (res.days["dmi_kg"] == 0.0).all()                  # milk only: no ration, no rumen yet
    for col in ("ch4_ppm", "nh3_ppm", "n2o_ppm"):              # the barn's air stays defined
        assert np.isfinite(res.steps[col]).all(), col
    assert (res.days["ch4_kg"] == 0.0).all() and np.isfinite(res.days["ch4_ppm_mean"]).all()
    results = run_all(res.steps, res.days)
    assert all(ok for ok, _ in results.values()), {k: d for k, (ok, d) in results.items() if not ok}
