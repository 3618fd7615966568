"""Named windows picked from a constructed weather_daily with known hottest/coldest fortnights."""

import numpy as np
import pandas as pd
import pytest

from models.evaluation.windows import WINDOW_NAMES, pick_windows, windows_table


def _daily(years=(2017, 2018)):
    d = pd.date_range(f"{years[0]}-01-01", f"{years[-1]}-12-31", freq="D")
    doy = d.day_of_year.to_numpy()
    # seasonal cycle: coldest mid-January (~2 degC), warmest mid-July (~27 degC)
    t = 14.5 - 12.5 * np.cos(2 * np.pi * (doy - 15) / 365.25)
    return pd.DataFrame({"date": d, "tmean_c": t})


def test_known_hottest_and_coldest_fortnight_are_found():
    df = _daily()
    hot = (df["date"] >= "2018-07-02") & (df["date"] <= "2018-07-15")
    cold = (df["date"] >= "2017-01-20") & (df["date"] <= "2017-02-02")
    df.loc[hot, "tmean_c"] += 10.0
    df.loc[cold, "tmean_c"] -= 10.0
    w = pick_windows(df)
    assert list(w) == list(WINDOW_NAMES)
    assert w["peak_heat"].start_date == "2018-07-02" and w["peak_heat"].end_date == "2018-07-15"
    assert w["peak_cold"].start_date == "2017-01-20"
    assert w["peak_heat"].score_tmean_c == pytest.approx(df.loc[hot, "tmean_c"].mean())
    # BOPTEST: one week of warm-up before the 14 scored days
    assert w["peak_heat"].run_start_date == "2018-06-25" and w["peak_heat"].run_days == 21


def test_typical_and_shoulder_windows_are_in_their_seasons():
    w = pick_windows(_daily())
    c = {k: pd.Timestamp(v.center_date).month for k, v in w.items()}
    assert c["typical_heat"] in (6, 7, 8)
    assert c["typical_cold"] in (12, 1, 2)
    assert c["shoulder"] in (4, 5, 9, 10)
    # typical heat is not the peak; shoulder is near the all-window median (~14.5 degC)
    assert w["typical_heat"].score_tmean_c < w["peak_heat"].score_tmean_c
    assert abs(w["shoulder"].score_tmean_c - 14.5) < 1.5


def test_windows_need_complete_days_and_respect_the_period():
    df = _daily()
    df.loc[(df["date"] >= "2018-07-01") & (df["date"] <= "2018-07-31"), "tmean_c"] = np.nan
    w = pick_windows(df, start="2018-01-01")
    for v in w.values():
        a = pd.Timestamp(v.run_start_date)
        assert a >= pd.Timestamp("2018-01-01")
        # no evaluated or warm-up day falls in the missing July
        days = pd.date_range(a, periods=v.run_days, freq="D")
        assert not ((days >= "2018-07-01") & (days <= "2018-07-31")).any()
    assert len(windows_table(w)) == 5


def test_too_short_weather_is_a_clear_error():
    with pytest.raises(ValueError, match="at least 21"):
        pick_windows(_daily().iloc[:10])
    with pytest.raises(ValueError, match="tmean_c"):
        pick_windows(pd.DataFrame({"date": []}))


def test_window_herd_enters_mid_fattening():
    from models.episode import EpisodeConfig
    from models.evaluation.windows import WINDOW_HERD_ENTRY, window_base_config

    base = EpisodeConfig(n_days=5, growth={"breed": "holstein", "entry_age_d": 1}, entry_bw_kg=60.0, seed=4)
    w = window_base_config(base)
    assert w.growth["entry_age_d"] == WINDOW_HERD_ENTRY["entry_age_d"] == 300
    assert w.growth["entry_bw_kg"] == 350.0 and w.growth["breed"] == "holstein"
    assert w.entry_bw_kg is None and (w.seed, w.n_days) == (4, 5)
