"""Sync stage: Iran's DST change and apparent solar time against independent references."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from pvlib.solarposition import get_solarposition

from models.weather.timeaxis import equation_of_time_min, sync_time


def _frame(times):
    t = pd.Series(pd.to_datetime(times, utc=True))
    return pd.DataFrame({"time_utc": t, "temp_c": np.arange(len(t), dtype=float)})


def test_tehran_offset_before_and_after_dst_abolition():
    # Iran: UTC+04:30 in summer until 2022 (DST), UTC+03:30 all year from 2023 (Law of 2022).
    out = sync_time(_frame(["2021-07-15T12:00:00Z", "2023-07-15T12:00:00Z", "2021-01-15T12:00:00Z"]))
    off = {t.strftime("%Y-%m"): loc.utcoffset() for t, loc in zip(out.time_utc, out.time_local)}
    assert off["2021-07"] == pd.Timedelta(hours=4, minutes=30)  # DST still observed in 2021
    assert off["2023-07"] == pd.Timedelta(hours=3, minutes=30)  # no DST from 2023
    assert off["2021-01"] == pd.Timedelta(hours=3, minutes=30)
    o21 = out.loc[out.time_utc == pd.Timestamp("2021-07-15T12:00Z"), "time_local"].iloc[0]
    assert o21.hour == 16 and o21.minute == 30


def test_axis_sorted_and_duplicates_refused():
    out = sync_time(_frame(["2020-01-01T06:00Z", "2020-01-01T00:00Z", "2020-01-01T03:00Z"]))
    assert out.time_utc.is_monotonic_increasing and list(out.temp_c) == [1.0, 2.0, 0.0]
    with pytest.raises(ValueError, match="duplicate"):
        sync_time(_frame(["2020-01-01T00:00Z", "2020-01-01T00:00Z"]))


def test_equation_of_time_extremes():
    # Published extremes: about -14.2 min near 11 Feb and +16.4 min near 3 Nov.
    eot = equation_of_time_min(pd.DatetimeIndex(["2021-02-11T12:00Z", "2021-11-03T12:00Z"]))
    assert eot[0] == pytest.approx(-14.2, abs=0.6)
    assert eot[1] == pytest.approx(16.4, abs=0.6)


@pytest.mark.parametrize("day", ["2021-02-11", "2021-06-21", "2021-11-03"])
def test_solar_noon_is_when_the_sun_is_highest(day):
    lon = 50.0613
    t = pd.date_range(f"{day} 07:00", f"{day} 10:00", freq="20s", tz="UTC")
    sp = get_solarposition(t, latitude=36.26, longitude=lon)  # NREL SPA, independent of EoT
    t_noon = t[int(np.argmax(sp["apparent_elevation"].to_numpy()))]
    out = sync_time(_frame([t_noon]), lon_deg=lon)
    assert out["solar_hour"].iloc[0] == pytest.approx(12.0, abs=1.0 / 60)  # within a minute
