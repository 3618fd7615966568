"""OpenWeather readers on the three real History Bulk layouts and the One Call sample, plus a
History API JSON fixture; expectations computed independently from the raw text with pandas."""

import json

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from models.weather import schema
from models.weather.readers import OWM_EXTRA, detect_units, read_owm_bulk_csv, read_owm_json


@pytest.fixture(scope="module")
def owm(shared_weather):
    return shared_weather / "owm_samples"


@pytest.fixture(scope="module")
def jfk_path(owm):
    return owm / "history_bulk_jfk_2023-07_2024-07_28col_imperial.csv"


@pytest.fixture(scope="module")
def jfk(jfk_path):
    return read_owm_bulk_csv(jfk_path)


def test_jfk_one_row_per_hour_after_merging_conditions(jfk, jfk_path):
    raw = pd.read_csv(jfk_path)
    assert len(raw) == 10216 and raw.dt.duplicated().sum() == 688  # PROVENANCE
    assert len(jfk) == raw.dt.nunique() == 10216 - 688
    assert jfk.time_utc.is_unique and jfk.time_utc.is_monotonic_increasing
    assert (jfk.time_utc.diff().dropna() == pd.Timedelta("1h")).all()  # no hour missing
    assert jfk.time_utc.iloc[0] == pd.Timestamp("2023-07-01T00:00Z")
    assert jfk.time_utc.iloc[-1] == pd.Timestamp("2024-07-31T23:00Z")
    counts = raw.groupby("dt").size()
    assert (jfk.n_conditions.to_numpy() == counts.sort_index().to_numpy()).all()
    dup = counts[counts == 3].index[0]
    descs = raw.loc[raw.dt == dup, "weather_description"].tolist()
    got = jfk.loc[jfk.time_utc == pd.Timestamp(dup, unit="s", tz="UTC"), "weather_description"].item()
    assert got.split(", ") == list(dict.fromkeys(descs))


def test_multi_condition_rows_are_identical_but_true_duplicates_are_flagged(jfk, owm, tmp_path):
    assert not jfk.merged_differs.any()  # PROVENANCE: duplicated dt rows have identical measurements
    lines = (owm / "history_bulk_london_2020-07-01_25col.csv").read_text().splitlines()
    dup = lines[1].replace(",289.89,", ",295.00,", 1)  # same dt, different temperature
    p = tmp_path / "dup.csv"
    p.write_text("\n".join([lines[0], lines[1], dup] + lines[2:]) + "\n")
    d = read_owm_bulk_csv(p)
    assert len(d) == 48 and d.merged_differs.tolist() == [True] + [False] * 47
    assert d.temp_c.iloc[0] == pytest.approx(289.89 - 273.15)  # first row kept


def test_jfk_imperial_units_detected_and_converted_by_hand(jfk):
    assert (jfk.units == "imperial").all()
    r = jfk.iloc[0]  # 72.81 degF, 11.5 mph, dew 64.04 degF, 74 %, 1017 hPa, clouds 75
    assert r.temp_c == pytest.approx((72.81 - 32) * 5 / 9) and round(r.temp_c, 2) == 22.67
    assert r.wind_ms == pytest.approx(11.5 * 0.44704)
    assert r.dew_point_c == pytest.approx((64.04 - 32) / 1.8)
    assert (r.rh_pct, r.wind_dir_deg, r.cloud_frac) == (74, 170, 0.75)
    assert r.pressure_hpa == 1017 and r.pressure_estimated  # sea_level->station at altitude 0
    assert list(jfk.columns) == schema.REQUIRED + OWM_EXTRA


def test_jfk_timezone_offset_switches_at_dst(jfk):
    assert set(jfk.utc_offset_s) == {-14400, -18000}
    first_est = jfk.loc[jfk.utc_offset_s == -18000, "time_utc"].iloc[0]
    assert first_est == pd.Timestamp("2023-11-05T06:00Z")


def test_station_pressure_derived_from_sea_level_with_site_altitude(jfk_path):
    d = read_owm_bulk_csv(jfk_path, altitude_m=1279.1)
    r = d.iloc[0]
    t = (72.81 - 32) / 1.8
    expect = 1017 * (1 - 0.0065 * 1279.1 / (t + 0.0065 * 1279.1 + 273.15)) ** 5.257
    assert r.pressure_hpa == pytest.approx(expect)


def test_units_override_equals_detection(jfk_path, jfk):
    d = read_owm_bulk_csv(jfk_path, units="imperial")
    pd.testing.assert_frame_equal(d, jfk)


def test_london_25col_kelvin(owm):
    p = owm / "history_bulk_london_2020-07-01_25col.csv"
    d = read_owm_bulk_csv(p)
    raw = pd.read_csv(p)
    assert len(d) == raw.dt.nunique() == 48
    assert (d.units == "standard").all()
    np.testing.assert_allclose(d.temp_c, raw.temp - 273.15)
    np.testing.assert_allclose(d.wind_ms, raw.wind_speed)
    assert (d.utc_offset_s == 3600).all()
    assert d.dew_point_c.isna().all()  # the 2020 layout has no dew point
    # rain_1h where given, else 0 (OpenWeather omits zero amounts)
    np.testing.assert_allclose(d.rain_mm, raw.rain_1h.fillna(raw.rain_3h).fillna(0))


def test_legacy_cityid_layout_merges_duplicate_hour_and_keeps_the_gap(owm):
    p = owm / "history_bulk_legacy_cityid_2017-03.csv"
    raw = pd.read_csv(p)
    with pytest.raises(schema.WeatherFormatError, match="lat"):
        read_owm_bulk_csv(p)  # lat/lon empty in the file: needed for the GHI estimate
    d = read_owm_bulk_csv(p, lat=40.71, lon=-74.01)
    assert len(d) == raw.dt.nunique() == len(raw) - 1
    merged = d.loc[d.time_utc == pd.Timestamp(1489622400, unit="s", tz="UTC")].iloc[0]
    assert merged.n_conditions == 2
    assert set(merged.weather_main.split(", ")) == {"Snow", "Mist"}
    gaps = d.time_utc.diff().dropna()
    assert gaps.max() == pd.Timestamp("2017-03-16T00:00Z") - pd.Timestamp("2017-03-15T04:00Z")
    np.testing.assert_allclose(d.temp_c.iloc[0], 271.91 - 273.15)
    assert (d.utc_offset_s == 0).all()


def test_onecall25_timemachine(owm):
    p = owm / "onecall25_timemachine_chasseneuil_2021-02-01.json"
    doc = json.loads(p.read_text())
    d = read_owm_json(p)
    assert len(d) == len(doc["hourly"]) == 24
    assert (d.utc_offset_s == doc["timezone_offset"]).all()
    np.testing.assert_allclose(d.temp_c, [h["temp"] - 273.15 for h in doc["hourly"]])
    np.testing.assert_allclose(d.rh_pct, [h["humidity"] for h in doc["hourly"]])
    assert d.time_utc.iloc[0] == pd.Timestamp(doc["hourly"][0]["dt"], unit="s", tz="UTC")
    assert d.source.iloc[0].startswith("owm_onecall:")


def test_onecall30_data_shape(tmp_path, owm):
    doc = json.loads((owm / "onecall25_timemachine_chasseneuil_2021-02-01.json").read_text())
    p = tmp_path / "oc30.json"
    p.write_text(json.dumps({k: doc[k] for k in ("lat", "lon", "timezone", "timezone_offset")}
                            | {"data": [doc["current"]]}))
    d = read_owm_json(p)
    assert len(d) == 1 and d.temp_c.iloc[0] == pytest.approx(doc["current"]["temp"] - 273.15)


def test_history_api_json_fixture(tmp_path):
    doc = {"city_id": 418863, "list": [
        {"dt": 1700000000, "main": {"temp": 290.15, "humidity": 40, "pressure": 1020},
         "wind": {"speed": 3.0, "deg": 90}, "clouds": {"all": 0},
         "weather": [{"id": 800, "main": "Clear", "description": "clear sky"}]},
        {"dt": 1700003600, "main": {"temp": 289.15, "humidity": 45, "pressure": 1021,
                                    "grnd_level": 871.5},
         "wind": {"speed": 2.0, "deg": 100}, "clouds": {"all": 50}, "rain": {"1h": 0.4},
         "weather": [{"id": 500, "main": "Rain", "description": "light rain"}]},
    ]}
    p = tmp_path / "history.json"
    p.write_text(json.dumps(doc))
    d = read_owm_json(p, lat=36.27, lon=50.0, altitude_m=1280)
    assert len(d) == 2 and (d.units == "standard").all()
    np.testing.assert_allclose(d.temp_c, [17.0, 16.0])
    assert d.pressure_estimated.tolist() == [True, False]
    assert d.pressure_hpa.iloc[1] == 871.5
    assert 860 < d.pressure_hpa.iloc[0] < 880  # 1020 hPa at sea level -> ~870 at 1280 m
    assert d.rain_mm.tolist() == [0.0, 0.4] and d.cloud_frac.tolist() == [0.0, 0.5]
    assert d.source_row.tolist() == [1, 2]


def test_dew_point_consistency_resolves_degc_vs_degf(jfk):
    # January JFK in degF all lie in -90..60, so the range alone cannot tell degC from degF
    jan = jfk[jfk.time_utc.dt.month == 1]
    t_f, td_f = jan.temp_c * 1.8 + 32, jan.dew_point_c * 1.8 + 32
    assert t_f.max() < 60
    rows = np.arange(1, len(jan) + 1)
    assert detect_units("x", t_f, rows, td_f, jan.rh_pct) == "imperial"
    assert detect_units("x", jan.temp_c, rows, jan.dew_point_c, jan.rh_pct) == "metric"
    with pytest.raises(schema.WeatherFormatError, match="ambiguous"):
        detect_units("x", jan.temp_c, rows)


@settings(max_examples=60, deadline=None)
@given(t_c=st.lists(st.floats(-40, 45), min_size=5, max_size=40),
       spread=st.lists(st.floats(0.5, 25), min_size=5, max_size=40),
       system=st.sampled_from(["standard", "metric", "imperial"]))
def test_detect_units_recovers_the_unit_system_of_consistent_data(t_c, spread, system):
    """Any Earth-plausible temperatures with a consistent dew point and RH: the system is found."""
    n = min(len(t_c), len(spread))
    t = np.array(t_c[:n])
    td = t - np.array(spread[:n])
    rh = 100 * np.exp(17.625 * td / (243.04 + td)) / np.exp(17.625 * t / (243.04 + t))
    conv = {"standard": lambda x: x + 273.15, "metric": lambda x: x,
            "imperial": lambda x: x * 1.8 + 32}[system]
    assert detect_units("f", conv(t), np.arange(1, n + 1), conv(td), rh) == system
