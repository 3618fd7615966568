"""The CCLL forecast memory learns each context's forecast error from hindsight and corrects
the forecast by it: on weather whose every day warms by a fixed step, persistence plus
climatology under-forecasts by a known amount, and the memory removes that error."""

import numpy as np
import pytest

from models.control.forecast import PersistenceClimatologyForecast, PersistenceForecast
from models.guidance.forecast_memory import ForecastMemory

SPD, L = 288, 12


def _weather(n_days=10, rise_k_day=0.0, seed=0):
    """(n_days * SPD, 5) outdoor rows: a diurnal T wave on a trend of rise_k_day per day."""
    k = np.arange(n_days * SPD)
    rng = np.random.default_rng(seed)
    t = 20.0 + 8.0 * np.sin(2 * np.pi * (k % SPD) / SPD) + rise_k_day * k / SPD + rng.normal(0, 0.05, k.size)
    return np.column_stack([t, np.full(k.size, 40.0), np.full(k.size, 2.0), np.zeros(k.size), np.full(k.size, 880.0)])


def _mae(fc, W, days, lead):
    errs = [np.abs(W[k:k + lead, 0] - fc(W, k, lead)[:, 0]).mean()
            for d in days for k in range(d * SPD, (d + 1) * SPD - lead, 6)]
    return float(np.mean(errs))


def test_persistence_on_a_rising_wave_errs_by_the_waves_change_over_the_lead_and_the_memory_learns_it():
    W = _weather(6)
    mem = ForecastMemory(PersistenceForecast(), L, min_days=2)
    for d in range(3):
        mem.learn_day(W, d * SPD, SPD, "C07")
    err = mem.mean_error("C07")[:, 0]
    # the mean over the day of T(k + j) - T(k) of a pure sine is zero at every lead
    assert np.allclose(err, 0.0, atol=0.05)
    assert mem.mean_error("C01") is None and ForecastMemory(PersistenceForecast(), L).mean_error("C07") is None


def test_a_warming_trend_is_under_forecast_and_the_memory_removes_most_of_the_error():
    W, lead = _weather(20, rise_k_day=1.5), 96   # an 8-h look-ahead (the MPC's tail)
    base = PersistenceClimatologyForecast(days=7, steps_per_day=SPD)
    mem = ForecastMemory(PersistenceClimatologyForecast(days=7, steps_per_day=SPD), lead, min_days=3)
    for d in range(8, 14):
        mem.context = "C09"
        mem.learn_day(W, d * SPD, SPD, "C09")
    err = mem.mean_error("C09")[:, 0]
    # climatology of the past week lags the trend: the error grows with lead and is positive
    assert err[-1] > 0.3 and err[-1] > err[12] > 0.0
    mem.context = "C09"
    assert _mae(mem, W, range(14, 20), lead) < 0.8 * _mae(base, W, range(14, 20), lead)
    # another context has its own (empty) memory: the base forecast
    mem.context = "C02"
    assert np.array_equal(mem(W, 15 * SPD + 7, lead), base(W, 15 * SPD + 7, lead))


def test_only_the_days_own_hours_are_learned_and_row_0_stays_measured():
    W = _weather(3, rise_k_day=1.0)
    mem = ForecastMemory(PersistenceForecast(), L, sample_every=12, min_days=1)
    mem.learn_day(W, 0, SPD, "C03")
    assert mem.count_["C03"] == len(range(0, SPD - L + 1, 12))
    mem.context = "C03"
    f = mem(W, SPD + 5, L)
    assert f[0, 0] == W[SPD + 5, 0]


def test_state_round_trip_and_the_ablation_changes_nothing():
    W = _weather(4, rise_k_day=2.0)
    mem = ForecastMemory(PersistenceForecast(), L, min_days=1)
    mem.learn_day(W, 0, SPD, "C05")
    other = ForecastMemory(PersistenceForecast(), L, min_days=1)
    other.set_state(mem.to_dict())
    mem.context = other.context = "C05"
    assert np.array_equal(mem(W, SPD + 3, L), other(W, SPD + 3, L))
    off = ForecastMemory(PersistenceForecast(), L, min_days=1, enabled=False)
    off.learn_day(W, 0, SPD, "C05")
    off.context = "C05"
    assert off.days_ == {} and np.array_equal(off(W, SPD + 3, L), PersistenceForecast()(W, SPD + 3, L))
    with pytest.raises(ValueError, match="unknown state kind"):
        other.set_state({"kind": "x"})


def test_with_hour_bins_each_issue_hour_has_its_own_cell():
    W = _weather(3, rise_k_day=1.0)
    mem = ForecastMemory(PersistenceForecast(), L, min_days=1, hour_bins=8)
    mem.learn_day(W, 0, SPD, "C03")
    assert mem.key("C03", 0) == "C03|0" and mem.key("C03", SPD - 1) == "C03|7"
    assert sorted(mem.days_) == [f"C03|{b}" for b in range(8)]
    # 24 samples a day (each hour's 12-step horizon ends inside the day): 3 per 3-h bin
    assert [mem.count_[f"C03|{b}"] for b in range(8)] == [3] * 8
