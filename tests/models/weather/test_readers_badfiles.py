"""Bad input gives a WeatherFormatError whose message names file, row and field."""

import gzip
import json

import pytest

from models.weather.readers import (
    read_epw,
    read_meteomanz_raw,
    read_meteomanz_synop,
    read_owm_bulk_csv,
    read_owm_json,
    read_weather,
)
from models.weather.schema import WeatherFormatError

TIDY_HEADER = ("time_utc,wmo_id,temp_c,rh_pct,mslp_hpa,geopot_m,geopot_level_hpa,wind_calm,"
               "wind_variable,wind_dir_deg,wind_speed_ms,cloud_okta,precip_mm,precip_trace,"
               "precip_period_h,tmax12_c,tmin12_c,low_cloud,conditions")
TIDY_ROWS = [
    "2015-01-01T00:00:00Z,40731,0,74,1021.7,,,0,0,10,1,0,,0,,,,,Clear",
    "2015-01-01T03:00:00Z,40731,-0.4,77,1023.4,,,0,0,20,1,0,,0,,,-1.4,,Clear",
    "2015-01-01T06:00:00Z,40731,6,59,1024.1,,,1,0,,0,1,,0,,,,,\"Few clouds, haze\"",
]
BULK_HEADER = ("dt,dt_iso,timezone,city_name,lat,lon,temp,feels_like,temp_min,temp_max,pressure,"
               "sea_level,grnd_level,humidity,wind_speed,wind_deg,rain_1h,rain_3h,snow_1h,snow_3h,"
               "clouds_all,weather_id,weather_main,weather_description,weather_icon")


def bulk_row(dt, temp):
    return (f"{dt},x,12600,Q,36.27,50.0,{temp},{temp},{temp},{temp},1020,,,40,2.0,90,,,,,0,"
            "800,Clear,clear sky,01d")


def write(tmp_path, name, text, encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding))
    return p


def parts(excinfo):
    e = excinfo.value
    return str(e), e.path, e.row, e.field


def test_the_tidy_fixture_itself_reads(tmp_path):
    d = read_meteomanz_synop(write(tmp_path, "ok.csv", "\n".join([TIDY_HEADER, *TIDY_ROWS]) + "\n"))
    assert len(d) == 3 and d.wind_calm.tolist() == [False, False, True]


def test_missing_column_names_it(tmp_path):
    hdr = TIDY_HEADER.replace("rh_pct,", "")
    rows = [r.split(",") for r in TIDY_ROWS[:2]]
    body = "\n".join([hdr] + [",".join(r[:3] + r[4:]) for r in rows])
    p = write(tmp_path, "nocol.csv", body)
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_synop(p)
    msg, _, _, field = parts(ei)
    assert "nocol.csv" in msg and field == "rh_pct" and "'rh_pct'" in msg and "missing" in msg


def test_empty_file_and_header_only(tmp_path):
    for name, text in [("empty.csv", ""), ("blank.csv", "\n\n")]:
        with pytest.raises(WeatherFormatError, match=f"{name}.*empty"):
            read_meteomanz_synop(write(tmp_path, name, text))
        with pytest.raises(WeatherFormatError, match="empty"):
            read_weather(tmp_path / name)
    with pytest.raises(WeatherFormatError, match="hdr.csv.*no data rows"):
        read_meteomanz_synop(write(tmp_path, "hdr.csv", TIDY_HEADER + "\n"))


def test_garbled_line_names_row(tmp_path):
    body = "\n".join([TIDY_HEADER, TIDY_ROWS[0], "2015-01-01T03:00:00Z,40731,#@!garbage", TIDY_ROWS[2]])
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_synop(write(tmp_path, "garbled.csv", body))
    msg, _, row, field = parts(ei)
    assert "garbled.csv" in msg and row == 2 and "row 2" in msg and field == "temp_c"
    assert "garbled line" in msg


def test_unparsable_value_names_row_and_field(tmp_path):
    bad = TIDY_ROWS[1].replace(",77,", ",7x7,")
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_synop(write(tmp_path, "val.csv", "\n".join([TIDY_HEADER, TIDY_ROWS[0], bad])))
    msg, _, row, field = parts(ei)
    assert (row, field) == (2, "rh_pct") and "'7x7'" in msg and "val.csv" in msg


def test_bad_time_names_row_and_field(tmp_path):
    bad = TIDY_ROWS[2].replace("2015-01-01T06:00:00Z", "2015-13-01T06:00")
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_synop(write(tmp_path, "t.csv", "\n".join([TIDY_HEADER, *TIDY_ROWS[:2], bad])))
    assert parts(ei)[2:] == (3, "time_utc")


def test_latin1_bytes_name_row_and_field(tmp_path):
    rows = TIDY_ROWS[:2] + [TIDY_ROWS[2].replace("Few clouds, haze", "Brume légère")]
    p = write(tmp_path, "latin1.csv", "\n".join([TIDY_HEADER, *rows]), encoding="latin-1")
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_synop(p)
    msg, _, row, field = parts(ei)
    assert "latin1.csv" in msg and "UTF-8" in msg and row == 3 and field == "conditions"


def test_utf16_file_is_refused(tmp_path):
    p = write(tmp_path, "u16.csv", "\n".join([TIDY_HEADER, *TIDY_ROWS]), encoding="utf-16")
    with pytest.raises(WeatherFormatError, match="u16.csv.*UTF-16") as ei:
        read_meteomanz_synop(p)
    assert parts(ei)[2] == 0  # the header row already cannot be decoded
    with pytest.raises(WeatherFormatError, match="UTF-16"):
        read_weather(p)


def test_raw_layout_in_latin1_names_the_header_field(shared_weather, tmp_path):
    src = shared_weather / "meteomanz" / "qazvin_40731_meteomanz_raw_3h_2015-2024.csv"
    lines = src.read_text(encoding="utf-8").splitlines()[:5]
    p = write(tmp_path, "raw_latin1.csv", "\n".join(lines).replace("∆", "D"), encoding="latin-1")
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_raw(p)
    msg, _, row, field = parts(ei)
    assert "raw_latin1.csv" in msg and "UTF-8" in msg
    assert row == 0 and field.startswith("Temp.")  # the header line's first non-UTF-8 byte is in "º"


def test_raw_layout_unparsable_cell(shared_weather, tmp_path):
    src = shared_weather / "meteomanz" / "qazvin_40731_meteomanz_raw_3h_2015-2024.csv"
    lines = src.read_text(encoding="utf-8").splitlines()[:5]
    lines[3] = lines[3].replace("59%", "59 percent")
    with pytest.raises(WeatherFormatError) as ei:
        read_meteomanz_raw(write(tmp_path, "raw.csv", "\n".join(lines)))
    assert parts(ei)[2:] == (3, "Rel. Hum. (%)")


def test_temperatures_that_fit_no_unit(tmp_path):
    body = "\n".join([BULK_HEADER, bulk_row(1700000000, 290.1), bulk_row(1700003600, 20.5),
                      bulk_row(1700007200, 291.0)])
    with pytest.raises(WeatherFormatError) as ei:
        read_owm_bulk_csv(write(tmp_path, "mixed.csv", body))
    msg, _, row, field = parts(ei)
    assert field == "temp" and row == 1 and "fit no unit" in msg and "mixed.csv" in msg
    body = "\n".join([BULK_HEADER, bulk_row(1700000000, 500.0), bulk_row(1700003600, 480.0)])
    with pytest.raises(WeatherFormatError, match="fit no unit"):
        read_owm_bulk_csv(write(tmp_path, "hot.csv", body))


def test_owm_missing_column(tmp_path):
    body = "\n".join([BULK_HEADER.replace("humidity", "humid"), bulk_row(1700000000, 290.0)])
    with pytest.raises(WeatherFormatError) as ei:
        read_owm_bulk_csv(write(tmp_path, "owm.csv", body))
    assert parts(ei)[3] == "humidity"


def test_json_errors(tmp_path):
    with pytest.raises(WeatherFormatError, match="bad.json.*invalid JSON"):
        read_owm_json(write(tmp_path, "bad.json", '{"list": [1, 2'))
    doc = {"list": [{"dt": 1700000000, "main": {"humidity": 40}}]}
    with pytest.raises(WeatherFormatError) as ei:
        read_owm_json(write(tmp_path, "nokey.json", json.dumps(doc)), lat=36, lon=50)
    assert parts(ei)[2:] == (1, "main.temp")


def test_epw_garbled_and_missing_location(shared_weather, tmp_path):
    lines = (shared_weather / "epw" / "IRN_Tehran-Mehrabad.407540_ITMY.epw").read_text().splitlines()
    g = lines[:8] + lines[8:12] + [lines[12][:40]] + lines[13:20]
    with pytest.raises(WeatherFormatError) as ei:
        read_epw(write(tmp_path, "g.epw", "\n".join(g)))
    n_left = len(lines[12][:40].split(","))
    assert parts(ei)[2] == 5 and "garbled" in parts(ei)[0] and parts(ei)[3] is not None
    for cut in (3, 5, 11, 17):  # truncated after fields that are skipped or read
        t = lines[:9] + [",".join(lines[9].split(",")[:cut])] + lines[10:12]
        with pytest.raises(WeatherFormatError) as ei:
            read_epw(write(tmp_path, f"c{cut}.epw", "\n".join(t)))
        assert parts(ei)[2] == 2 and parts(ei)[3] == {3: "hour", 5: "temp_c", 11: "ghi_wm2", 17: "wind_dir_deg"}[cut]
    assert n_left < 24
    v = lines[:8] + [lines[8].replace(",0.7,-2.2,", ",warm,-2.2,", 1)] + lines[9:20]
    with pytest.raises(WeatherFormatError) as ei:
        read_epw(write(tmp_path, "v.epw", "\n".join(v)))
    assert parts(ei)[2:] == (1, "temp_c")
    with pytest.raises(WeatherFormatError, match="LOCATION"):
        read_epw(write(tmp_path, "noloc.epw", "\n".join(lines[1:20])))


def test_unknown_format_lists_known_formats(tmp_path):
    p = write(tmp_path, "other.csv", "a,b,c\n1,2,3\n")
    with pytest.raises(WeatherFormatError) as ei:
        read_weather(p)
    msg = parts(ei)[0]
    assert "other.csv" in msg
    for name in ("meteomanz_synop", "meteomanz_raw", "owm_bulk", "owm_json", "epw"):
        assert name in msg


def test_gzip_is_transparent_and_corrupt_gzip_named(tmp_path):
    text = "\n".join([TIDY_HEADER, *TIDY_ROWS]) + "\n"
    p = tmp_path / "w.csv.gz"
    p.write_bytes(gzip.compress(text.encode()))
    assert len(read_weather(p)) == 3
    q = tmp_path / "bad.csv.gz"
    q.write_bytes(gzip.compress(text.encode())[:30])
    with pytest.raises(WeatherFormatError, match="bad.csv.gz.*gzip"):
        read_weather(q)
