"""Synthetic weather generator: calibration to the normals, persistence, physics, determinism,
and the OpenWeather History Bulk CSV round trip."""

import numpy as np
import pandas as pd
import pytest

from models.weather import schema
from models.weather.readers import read_owm_bulk_csv, read_weather
from models.weather.synthetic import generate_synthetic, write_owm_bulk_csv

YEARS = 10
IRST = pd.Timedelta(seconds=12600)
# stated tolerances for 10-year monthly means
TOL = {"tmean": 0.5, "tmax": 0.5, "tmin": 0.5, "rh": 3.0, "wind": 0.2, "calm": 0.03, "p": 2.0}


@pytest.fixture(scope="module")
def normals(embedded_dir):
    return pd.read_csv(embedded_dir / "qazvin_normals.csv")


@pytest.fixture(scope="module")
def synth(normals):
    return generate_synthetic(normals, years=YEARS, start_year=2030, seed=0)


def monthly_stats(df):
    local = (df.time_utc + IRST).dt.tz_localize(None)
    m = local.dt.month.to_numpy()
    day = local.dt.floor("D")
    daily = df.groupby(day.to_numpy()).temp_c.agg(["max", "min"])
    dm = pd.DatetimeIndex(daily.index).month
    return pd.DataFrame({
        "tmean": df.temp_c.groupby(m).mean(), "tmax": daily["max"].groupby(dm).mean(),
        "tmin": daily["min"].groupby(dm).mean(), "rh": df.rh_pct.groupby(m).mean(),
        "wind": df.wind_ms.groupby(m).mean(), "calm": (df.wind_ms == 0).groupby(m).mean(),
        "p": df.pressure_hpa.groupby(m).mean(), "rain": df.rain_mm.groupby(m).sum() / YEARS,
    })


def check_against(normals, st):
    ref = {"tmean": "tmean_c", "tmax": "tmax_mean_c", "tmin": "tmin_mean_c", "rh": "rh_mean_pct",
           "wind": "wind_mean_ms", "calm": "calm_frac", "p": "station_p_est_hpa"}
    for k, col in ref.items():
        err = np.abs(st[k].to_numpy() - normals[col].to_numpy())
        assert err.max() <= TOL[k], (k, err.round(3))
    # monthly totals: within 10 % or 0.5 mm
    np.testing.assert_allclose(st["rain"], normals.precip_mm, rtol=0.10, atol=0.5)


def test_ten_year_monthly_means_match_qazvin_normals(normals, synth):
    check_against(normals, monthly_stats(synth))


def test_00_and_12_utc_humidity_match_the_normals(normals, synth):
    """Diurnal RH: mean RH at 00 UTC (~night max) and 12 UTC (~afternoon min) within 4 %."""
    m = synth.time_utc.dt.month.to_numpy()
    for hour, col in [(0, "rh_00utc_pct"), (12, "rh_12utc_pct")]:
        sel = (synth.time_utc.dt.hour == hour).to_numpy()
        got = synth.rh_pct[sel].groupby(m[sel]).mean().to_numpy()
        err = np.abs(got - normals[col].to_numpy())
        assert err.max() <= 4.0, (col, err.round(2))


def test_also_calibrates_to_another_stations_normals(shared_weather):
    tehran = pd.read_csv(shared_weather / "tehran-mehrabad_normals_2011-2023.csv")
    df = generate_synthetic(tehran, years=YEARS, seed=3, lat=35.69, lon=51.31, altitude_m=1190.8)
    check_against(tehran, monthly_stats(df))


def test_hourly_axis_and_schema(synth):
    schema.validate_frame(synth)
    assert list(synth.columns[: len(schema.REQUIRED)]) == schema.REQUIRED
    n_days = (pd.Timestamp("2040-01-01") - pd.Timestamp("2030-01-01")).days
    assert len(synth) == 24 * n_days
    # whole UTC hours covering local (UTC+3:30) 2030-01-01 00:00 .. 2040-01-01 00:00
    assert synth.time_utc.iloc[0] == pd.Timestamp("2029-12-31T21:00Z")
    assert synth.time_utc.iloc[-1] == pd.Timestamp("2039-12-31T20:00Z")
    assert (synth.time_utc.diff().dropna() == pd.Timedelta("1h")).all()


def test_physical_ranges(synth):
    assert synth.rh_pct.between(0, 100).all()
    assert (synth.dew_point_c <= synth.temp_c + 1e-9).all()
    assert (synth.wind_ms >= 0).all() and synth.cloud_frac.between(0, 1).all()
    assert (synth.ghi_wm2 >= 0).all() and (synth.rain_mm >= 0).all()
    assert synth.temp_c.between(-35, 50).all()
    assert synth.pressure_hpa.between(820, 920).all()
    assert synth.wind_dir_deg[synth.wind_ms > 0].between(1, 360).all()
    assert synth.wind_dir_deg[synth.wind_ms == 0].isna().all()
    # no sun at local solar midnight (00:20 IRST ~ 21Z)
    assert (synth.loc[synth.time_utc.dt.hour == 21, "ghi_wm2"] == 0).all()


def test_determinism(normals):
    a = generate_synthetic(normals, years=2, start_year=2030, seed=7)
    b = generate_synthetic(normals, years=2, start_year=2030, seed=7)
    pd.testing.assert_frame_equal(a, b)
    assert a.attrs["events"] == b.attrs["events"]
    other = generate_synthetic(normals, years=2, start_year=2030, seed=8)
    for col in ["temp_c", "rh_pct", "wind_ms", "cloud_frac"]:
        assert not np.allclose(other[col].to_numpy(), a[col].to_numpy()), col


def test_day_to_day_persistence_matches_the_station_record(shared_weather, synth):
    """Lag-1 autocorrelation of daily-mean T anomalies, synthetic vs the real Qazvin 2011-2023."""
    d = pd.read_csv(shared_weather / "meteomanz" / "qazvin_40731_daily_2000-2024.csv",
                    parse_dates=["date"])
    d = d[(d.wmo_id == 40731) & d.date.between("2011-01-01", "2023-12-31")].set_index("date")
    d = d[d.tmax_c.between(-30, 48) & d.tmin_c.between(-35, 35)].asfreq("D")
    t = (d.tmax_c + d.tmin_c) / 2
    real = (t - t.groupby([d.index.year, d.index.month]).transform("mean")).autocorr(1)
    local = (synth.time_utc + IRST).dt.tz_localize(None)
    ts = synth.groupby(local.dt.floor("D").to_numpy()).temp_c.mean()
    idx = pd.DatetimeIndex(ts.index)
    syn = (ts - ts.groupby([idx.year, idx.month]).transform("mean")).autocorr(1)
    assert abs(syn - real) < 0.1, (syn, real)


def test_diurnal_cycle_tmax_afternoon_rh_anticorrelated(synth):
    local = (synth.time_utc + IRST).dt.tz_localize(None)
    day = local.dt.floor("D").to_numpy()
    hour_of_max = local.dt.hour.to_numpy()[synth.groupby(day).temp_c.idxmax().to_numpy()]
    assert 13 <= np.median(hour_of_max) <= 15.5  # 14:30 solar ~ 14:20 IRST
    anom_t = synth.temp_c - synth.groupby(day).temp_c.transform("mean")
    anom_rh = synth.rh_pct - synth.groupby(day).rh_pct.transform("mean")
    assert np.corrcoef(anom_t, anom_rh)[0, 1] < -0.7


def test_heat_waves_and_cold_spells(normals, synth):
    ev = synth.attrs["events"]
    assert {e["event"] for e in ev} == {"heat_wave", "cold_spell"}
    local = (synth.time_utc + IRST).dt.tz_localize(None)
    summer = local.dt.month.isin([6, 7, 8]).to_numpy()
    hw = (synth.event == "heat_wave").to_numpy()
    assert hw.any() and summer[hw].all()
    assert synth.temp_c[hw].mean() > synth.temp_c[summer & ~hw].mean() + 3
    cs = (synth.event == "cold_spell").to_numpy()
    winter = local.dt.month.isin([12, 1, 2]).to_numpy()
    assert cs.any() and winter[cs].all()
    assert synth.temp_c[cs].mean() < synth.temp_c[winter & ~cs].mean() - 3
    calm = generate_synthetic(normals, years=2, seed=0, heat_waves=False, cold_spells=False)
    assert (calm.event == "").all() and calm.attrs["events"] == []


def test_owm_bulk_round_trip(normals, tmp_path):
    df = generate_synthetic(normals, years=1, start_year=2031, seed=5)
    p = tmp_path / "synthetic_owm.csv"
    write_owm_bulk_csv(df, p)
    header = p.read_text().splitlines()[0].split(",")
    assert len(header) == 25 and header[:3] == ["dt", "dt_iso", "timezone"]
    back = read_owm_bulk_csv(p, altitude_m=1279.1)
    pd.testing.assert_frame_equal(back, read_weather(p, altitude_m=1279.1))
    assert len(back) == len(df) and (back.units == "standard").all()
    assert (back.time_utc.to_numpy() == df.time_utc.to_numpy()).all()
    assert (back.utc_offset_s == 12600).all() and not back.pressure_estimated.any()
    np.testing.assert_allclose(back.temp_c, df.temp_c, atol=0.0051)     # 0.01 K in the file
    np.testing.assert_allclose(back.rh_pct, df.rh_pct, atol=0.5)        # integer %
    np.testing.assert_allclose(back.pressure_hpa, df.pressure_hpa, atol=0.5)  # integer hPa
    np.testing.assert_allclose(back.wind_ms, df.wind_ms, atol=0.0051)
    np.testing.assert_allclose(back.cloud_frac, df.cloud_frac, atol=0.0051)
    np.testing.assert_allclose(back.rain_mm, df.rain_mm, atol=0.0051)
    moving = (df.wind_ms > 0).to_numpy()
    np.testing.assert_allclose(back.wind_dir_deg[moving], df.wind_dir_deg[moving], atol=0.5)
    sea = pd.read_csv(p).pressure
    assert sea.between(990, 1040).mean() > 0.99  # the sea-level column looks like sea level


def test_normals_missing_column_is_refused(normals):
    with pytest.raises(ValueError, match="rh_mean_pct"):
        generate_synthetic(normals.drop(columns=["rh_mean_pct"]), years=1)
