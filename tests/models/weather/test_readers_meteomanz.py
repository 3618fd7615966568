"""Meteomanz SYNOP readers (tidy and raw string layouts) against the real Qazvin files."""

import numpy as np
import pandas as pd
import pytest

from models.weather import schema
from models.weather.readers import SYNOP_EXTRA, read_meteomanz_raw


def test_embedded_default_has_the_published_2015_2024_row_count(embedded_frame):
    # PROVENANCE: 2015-01-01 .. 2024-05-30: 27,232 of 27,504 slots
    assert len(embedded_frame) == 27232
    assert embedded_frame["time_utc"].iloc[0] == pd.Timestamp("2015-01-01T00:00Z")
    assert embedded_frame["time_utc"].iloc[-1] == pd.Timestamp("2024-05-30T21:00Z")
    assert embedded_frame["time_utc"].is_monotonic_increasing
    assert embedded_frame["time_utc"].is_unique


def test_normalized_columns_first_then_synop_extras(embedded_frame):
    cols = list(embedded_frame.columns)
    assert cols[: len(schema.REQUIRED)] == schema.REQUIRED
    assert cols[len(schema.REQUIRED):] == SYNOP_EXTRA
    for c, (kind, _) in schema.COLUMNS.items():
        if kind in ("float64", "bool", "int64"):
            assert str(embedded_frame[c].dtype) == kind, c
    assert embedded_frame["ghi_estimated"].all() and embedded_frame["pressure_estimated"].all()
    assert (embedded_frame["source"] == "meteomanz:40731").all()


def test_embedded_gz_equals_the_same_rows_of_the_full_file(embedded_frame, tidy_full):
    sub = tidy_full[(tidy_full.time_utc >= "2015-01-01") & (tidy_full.time_utc < "2024-05-31")]
    a = sub.drop(columns=["source_row"]).reset_index(drop=True)
    b = embedded_frame.drop(columns=["source_row"])
    pd.testing.assert_frame_equal(a, b)


def test_raw_errors_pass_through_with_the_published_counts(tidy_full):
    # counts from shared PROVENANCE "Known raw errors", 2000-2024, Qazvin
    d = tidy_full
    assert ((d.temp_c < -35) | (d.temp_c > 48)).sum() == 10
    assert (d.rh_pct > 100).sum() == 45
    assert (d.rh_pct <= 1).sum() == 118
    assert (d.wind_ms > 40).sum() == 32
    assert (d.wind_dir_deg > 360).sum() == 12
    assert (d.rain_mm >= 990).sum() == 1
    assert ((d.mslp_hpa < 960) | (d.mslp_hpa > 1060)).sum() == 3
    assert d.rh_pct.max() == 5939 and d.temp_c.max() == pytest.approx(99.8)


def test_full_file_row_count_and_source_rows(tidy_full, tidy_full_path):
    assert len(tidy_full) == 64440  # PROVENANCE 1a
    assert tidy_full.source_row.tolist() == list(range(1, 64441))
    raw = pd.read_csv(tidy_full_path)
    np.testing.assert_allclose(tidy_full.temp_c, raw.temp_c)
    np.testing.assert_allclose(tidy_full.cloud_frac, raw.cloud_okta / 8)
    assert (tidy_full.rain_trace == (raw.precip_trace == 1)).all()


def test_station_pressure_matches_the_published_monthly_estimate(embedded_frame):
    # normals station_p_est_hpa (2011-2023, from monthly mean T): within 1.5 hPa per month
    normals = {1: 873.8, 4: 871.3, 7: 866.7, 10: 875.1}
    d = embedded_frame[embedded_frame.time_utc < "2024-01-01"]
    ok = d.mslp_hpa.between(960, 1060)
    m = d[ok].groupby(d[ok].time_utc.dt.month).pressure_hpa.mean()
    for mon, p in normals.items():
        assert abs(m[mon] - p) < 1.5, (mon, m[mon], p)


def test_first_row_pressure_by_hand(embedded_frame):
    # 2015-01-01 00Z: mslp 1021.7 hPa, T 0.0 degC, z 1279.1 m; standard formula by hand
    z = 1279.1
    expect = 1021.7 * (1 - 0.0065 * z / (0.0 + 0.0065 * z + 273.15)) ** 5.257
    assert embedded_frame.pressure_hpa.iloc[0] == pytest.approx(expect, rel=1e-9)
    assert 860 < expect < 880


def test_estimated_ghi_zero_at_night_and_positive_at_noon(embedded_frame):
    d = embedded_frame
    night = d[d.time_utc.dt.hour.isin([18, 21])]  # 21:30 / 00:30 local
    assert (night.ghi_wm2.dropna() == 0).all()
    noon = d[(d.time_utc.dt.hour == 9) & (d.cloud_okta == 0) & (d.time_utc.dt.month == 6)]
    assert noon.ghi_wm2.between(850, 1150).all()  # clear June noon at 36 N, 1.3 km


def test_raw_string_layout_agrees_with_tidy_file(shared_weather, embedded_frame):
    r = read_meteomanz_raw(shared_weather / "meteomanz" / "qazvin_40731_meteomanz_raw_3h_2015-2024.csv")
    assert len(r) == 27232
    m = embedded_frame.merge(r, on="time_utc", suffixes=("_t", "_r"))
    assert len(m) == 27232
    for col in ["temp_c", "rh_pct", "wind_ms", "wind_dir_deg", "mslp_hpa", "rain_mm",
                "cloud_frac", "tmax12_c", "tmin12_c", "rain_period_h"]:
        # the tidy file stores km/h / 3.6 rounded to 0.01 m/s
        tol = 0.0051 if col == "wind_ms" else 1e-9
        np.testing.assert_allclose(m[col + "_t"], m[col + "_r"], rtol=0, atol=tol, err_msg=col)
    for col in ["wind_calm", "wind_variable", "rain_trace"]:
        assert (m[col + "_t"] == m[col + "_r"]).all(), col


def test_raw_layout_first_row_by_hand(shared_weather):
    # GHAZVIN,01/01/2015,03Z,-0.4,77%,1023.4 Hpa,020º (N),3.6,0/8,...,-1.4,Clear
    r = read_meteomanz_raw(shared_weather / "meteomanz" / "qazvin_40731_meteomanz_raw_3h_2015-2024.csv")
    row = r.iloc[1]
    assert row.time_utc == pd.Timestamp("2015-01-01T03:00Z")
    assert (row.temp_c, row.rh_pct, row.mslp_hpa, row.wind_dir_deg) == (-0.4, 77, 1023.4, 20)
    assert row.wind_ms == pytest.approx(1.0) and row.tmin12_c == -1.4 and row.cloud_frac == 0
    calm = r.iloc[2]  # 06Z "calm." with empty speed
    assert calm.wind_calm and calm.wind_ms == 0 and np.isnan(calm.wind_dir_deg)
