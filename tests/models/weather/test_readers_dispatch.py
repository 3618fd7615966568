"""read_weather detects every real sample format by content and equals the specific reader."""

import shutil

import numpy as np
import pandas as pd
import pytest

from models.weather.readers import (
    detect_format,
    read_epw,
    read_meteomanz_raw,
    read_owm_bulk_csv,
    read_owm_json,
    read_weather,
)

CASES = [
    ("meteomanz/qazvin_40731_meteomanz_raw_3h_2015-2024.csv", "meteomanz_raw", read_meteomanz_raw, {}),
    ("owm_samples/history_bulk_jfk_2023-07_2024-07_28col_imperial.csv", "owm_bulk", read_owm_bulk_csv, {}),
    ("owm_samples/history_bulk_london_2020-07-01_25col.csv", "owm_bulk", read_owm_bulk_csv, {}),
    ("owm_samples/history_bulk_legacy_cityid_2017-03.csv", "owm_bulk", read_owm_bulk_csv,
     {"lat": 40.71, "lon": -74.01}),
    ("owm_samples/onecall25_timemachine_chasseneuil_2021-02-01.json", "owm_json", read_owm_json, {}),
    ("epw/IRN_Tehran-Mehrabad.407540_ITMY.epw", "epw", read_epw, {}),
]


@pytest.mark.parametrize("rel,fmt,reader,kw", CASES, ids=[c[0].split("/")[-1][:30] for c in CASES])
def test_detect_and_read_each_sample(shared_weather, tmp_path, rel, fmt, reader, kw):
    src = shared_weather / rel
    # content, not the name, decides: copy under a neutral name
    p = tmp_path / "weather.dat"
    shutil.copy(src, p)
    assert detect_format(p) == fmt
    pd.testing.assert_frame_equal(read_weather(p, **kw), reader(p, **kw))


def test_embedded_default_gz(embedded_dir, embedded_frame):
    p = embedded_dir / "qazvin_40731_synop_3h_2015-2024.csv.gz"
    assert detect_format(p) == "meteomanz_synop"
    d = read_weather(p, lat=36.2616, lon=50.0613, altitude_m=1279.1)
    pd.testing.assert_frame_equal(d, embedded_frame)


def test_site_altitude_reaches_the_meteomanz_reader(embedded_dir, embedded_frame):
    p = embedded_dir / "qazvin_40731_synop_3h_2015-2024.csv.gz"
    d = read_weather(p, altitude_m=0.0)
    pd.testing.assert_series_equal(d.pressure_hpa, d.mslp_hpa, check_names=False)


def test_unknown_option_is_a_clear_type_error(embedded_dir):
    with pytest.raises(TypeError, match="nominal_year"):
        read_weather(embedded_dir / "qazvin_40731_synop_3h_2015-2024.csv.gz", nominal_year=2021)


def test_normalized_csv_round_trip_of_a_reader_frame(embedded_frame, tmp_path):
    from models.weather.readers import read_normalized_csv
    sub = embedded_frame.iloc[:200]
    p = tmp_path / "mine.csv"
    cols = ["time_utc", "temp_c", "rh_pct", "wind_ms", "wind_dir_deg", "pressure_hpa", "rain_mm",
            "rain_period_h", "cloud_frac"]
    sub[cols].to_csv(p, index=False)
    assert detect_format(p) == "normalized_csv"
    with pytest.raises(TypeError, match="lat"):
        read_weather(p)
    d = read_weather(p, lat=36.2616, lon=50.0613, altitude_m=1279.1)
    pd.testing.assert_frame_equal(d, read_normalized_csv(p, 36.2616, 50.0613, 1279.1))
    for c in cols[1:]:
        pd.testing.assert_series_equal(d[c], sub[c].reset_index(drop=True), check_names=False)
    assert (d.time_utc == sub.time_utc.reset_index(drop=True)).all()
    assert d.ghi_estimated.all() and not d.pressure_estimated.any()
    pd.testing.assert_series_equal(d.ghi_wm2, sub.ghi_wm2.reset_index(drop=True))
    # without any pressure column: ICAO standard atmosphere at the site height, flagged
    sub[["time_utc", "temp_c", "rh_pct", "wind_ms"]].to_csv(p, index=False)
    d = read_weather(p, lat=36.2616, lon=50.0613, altitude_m=1279.1)
    # ISA table: 898.7 hPa at 1000 m, 845.5 hPa at 1500 m; log-interpolated to 1279.1 m
    isa = np.exp(np.interp(1279.1, [1000, 1500], np.log([898.7, 845.5])))
    assert d.pressure_estimated.all() and d.pressure_hpa.iloc[0] == pytest.approx(isa, abs=0.3)
