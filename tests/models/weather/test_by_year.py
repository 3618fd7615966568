"""The weather chain one UTC year at a time gives the whole-record values bit for bit: the 5-minute
grid resampled per year (its long gaps, anomalies and rain intervals reaching across New Year)
and the daily aggregates over yearly parts (the local day cut by a UTC year end carried over)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from _bits import assert_bits_equal
from _raw_meteomanz import normalized

from models.weather.clean import clean_weather
from models.weather.daily import aggregate_daily, aggregate_daily_parts
from models.weather.resample import to_5min, to_5min_by_year
from models.weather.timeaxis import sync_time

#: Qazvin (WMO 40731), the embedded record's station, deg N / deg E
LAT, LON = 36.27, 50.0


@pytest.fixture(scope="module")
def synced_2y() -> pd.DataFrame:
    """The embedded Qazvin record, 2015-2016 (Iran still on DST), cleaned and synced."""
    raw = normalized("2015-01-01")
    raw = raw[raw["time_utc"] < pd.Timestamp("2017-01-01", tz="UTC")].reset_index(drop=True)
    return sync_time(clean_weather(raw).clean)


@pytest.fixture(scope="module")
def whole_2y(synced_2y) -> pd.DataFrame:
    return to_5min(synced_2y, lat_deg=LAT, lon_deg=LON, by_year=False)


def test_per_year_grid_equals_the_whole_record_on_the_qazvin_record(synced_2y, whole_2y):
    # whole local days: the first starts in 2014 UTC, the last observation's local day is 1 Jan 2017
    assert_bits_equal(to_5min(synced_2y, lat_deg=LAT, lon_deg=LON), whole_2y)
    parts = list(to_5min_by_year(synced_2y, lat_deg=LAT, lon_deg=LON))
    assert [p["time_utc"].dt.year.unique().tolist() for p in parts] == [[2014], [2015], [2016], [2017]]
    assert_bits_equal(pd.concat(parts, ignore_index=True), whole_2y)


def test_daily_from_yearly_parts_equals_the_whole_record(whole_2y):
    whole = aggregate_daily(whole_2y)
    parts = [g.reset_index(drop=True) for _, g in whole_2y.groupby(whole_2y["time_utc"].dt.year, sort=True)]
    assert len(parts) == 4
    by_parts = aggregate_daily_parts(parts)
    assert_bits_equal(by_parts, whole)
    assert by_parts["date"].is_unique and (by_parts["n_slots"] == 288).sum() >= 725   # cut days joined again


def test_gap_and_rain_reaching_across_new_year():
    """Observations stop on 30 Dec and resume on 3 Jan (a 4-day gap filled from climatology plus
    the anomalies of the observations either side), and the first report after the gap holds
    78 h of rain (from 30 Dec 18 UTC): per year, the fill, the anomalies and the rain spread over
    both years equal the whole pass."""
    t = np.r_[pd.date_range("2018-12-01", "2018-12-30 21:00", freq="3h", tz="UTC"),
              pd.date_range("2019-01-03", "2019-01-20", freq="3h", tz="UTC")]
    n = len(t)
    rng = np.random.default_rng(7)
    rain = np.zeros(n)
    period = np.full(n, 3.0)
    df = pd.DataFrame({"time_utc": pd.DatetimeIndex(t).as_unit("ns"),
                       "temp_c": 2 + 4 * np.sin(np.arange(n) / 2.5) + rng.normal(0, 1, n),
                       "rh_pct": np.clip(70 + rng.normal(0, 10, n), 5, 100),
                       "wind_ms": np.abs(rng.normal(3, 1.5, n)), "wind_dir_deg": rng.uniform(0, 360, n),
                       "pressure_hpa": 870 + rng.normal(0, 2, n), "rain_mm": rain, "rain_period_h": period,
                       "cloud_frac": rng.uniform(0, 1, n), "ghi_wm2": np.zeros(n)})
    i = int(np.flatnonzero(df["time_utc"] == pd.Timestamp("2019-01-03", tz="UTC"))[0])
    df.loc[i, ["rain_mm", "rain_period_h"]] = [12.4, 78.0]
    s = sync_time(df)
    whole = to_5min(s, by_year=False)
    ny = whole["time_utc"] >= pd.Timestamp("2019-01-01", tz="UTC")
    assert (whole.loc[ny & (whole["time_utc"] < pd.Timestamp("2019-01-02 12:00", tz="UTC")), "fill"] == "clim").all()
    assert whole.loc[~ny, "rain_mm"].sum() > 0 and whole.loc[ny, "rain_mm"].sum() > 0
    assert_bits_equal(to_5min(s), whole)
    assert_bits_equal(pd.concat(list(to_5min_by_year(s)), ignore_index=True), whole)
