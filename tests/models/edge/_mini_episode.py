"""TEST-ONLY: a short real B3 episode (real climate simulator and MPC, stand-in growth) whose
records feed the SETD package tests, the edge runtime tests and the edge CLI test.

Weather is the episode tests' diurnal sine; the CCLL model is fitted on a synthetic 60-day
daily record spanning cold to hot days so that 12 contexts exist; the SARG reference comes
from the stand-in growth model.
"""

from __future__ import annotations

import json
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _episode_growth_standin import StandinGrowth, synthetic_weather
from shared_once import shared_once

from models.climate.spec import default_barn
from models.episode import EpisodeConfig, run_episode
from models.guidance.ccll import assign_contexts, fit_contexts
from models.guidance.sarg import sarg_reference

START = "2016-01-10"
N_DAYS = 3
N_HEAD = 40
SMALL_MPC = {"n_vent_levels": 3, "n_heat_levels": 3, "n_cool_levels": 1, "horizon_steps": 12}


def synthetic_daily(n: int = 60, seed: int = 1) -> pd.DataFrame:
    """Daily climate from -5 to 30 degC with varied RH and wind (CCLL fit input)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(-5.0, 30.0, n) + rng.normal(0, 1.0, n)
    return pd.DataFrame({"date": pd.date_range("2015-06-01", periods=n),
                         "tmean_c": t, "rh_mean_pct": np.clip(80 - 1.5 * t + rng.normal(0, 5, n), 10, 100),
                         "wind_mean_ms": np.abs(2.0 + rng.normal(0, 1.0, n))})


def daily_of_weather(w: pd.DataFrame, utc_offset_h: float = 3.5) -> pd.DataFrame:
    """Local-day means of a 5-min weather frame in the CCLL feature names."""
    loc = pd.to_datetime(w["time_utc"], utc=True) + pd.Timedelta(hours=utc_offset_h)
    g = pd.DataFrame({"date": loc.dt.tz_localize(None).dt.normalize(), "tmean_c": w["temp_c"],
                      "rh_mean_pct": w["rh_pct"], "wind_mean_ms": w["wind_ms"]}).groupby("date").mean()
    return g.reset_index()


@cache
def mini_episode(n_days: int = N_DAYS, t_mean_c: float = 4.0, seed: int = 3, decide_every_steps: int = 1):
    """(steps, days, ccll_model dict, sarg_ref, checkpoint, cfg dict, spec dict, weather); run once
    per test run and shared by the xdist workers (the episode is deterministic)."""
    key = f"mini_episode-{n_days}d-{t_mean_c:g}c-seed{seed}-every{decide_every_steps}"
    return shared_once(key, lambda: _run_mini_episode(n_days, t_mean_c, seed, decide_every_steps))


def _run_mini_episode(n_days: int, t_mean_c: float, seed: int, decide_every_steps: int):
    cfg = EpisodeConfig(n_days=n_days, n_head=N_HEAD, start_date=START, scenario="B3", seed=seed,
                        keep_steps=True, tuner_period_days=2, decide_every_steps=decide_every_steps,
                        **SMALL_MPC)
    w = synthetic_weather(START, n_days, t_mean_c=t_mean_c)
    model = fit_contexts(synthetic_daily(), n_contexts=12, seed=0)
    ccll_daily = assign_contexts(model, daily_of_weather(w))
    ref = sarg_reference(StandinGrowth(N_HEAD), 60)
    cks = {}

    def on_day(day, steps_df, day_row, checkpoint_fn):
        cks[day] = json.loads(json.dumps(checkpoint_fn()))

    res = run_episode(w, ccll_daily, ref, cfg, on_day=on_day, growth=StandinGrowth(N_HEAD))
    return (res.steps, res.days, model.to_dict(), ref, cks[n_days], cfg.model_dump(mode="json"),
            default_barn().model_dump(mode="json"), w)
