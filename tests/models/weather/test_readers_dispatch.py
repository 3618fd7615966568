"""read_weather detects every real sample format by content and equals the specific reader."""

import shutil

import pandas as pd
import pytest

from models.weather.readers import (detect_format, read_epw, read_meteomanz_raw,
                                    read_owm_bulk_csv, read_owm_json, read_weather)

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
