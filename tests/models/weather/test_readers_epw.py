"""EPW reader on the Tehran-Mehrabad ITMY file."""

import numpy as np
import pandas as pd
import pytest

from models.weather.readers import read_epw

# PROVENANCE (shared/data/weather): monthly mean GHI of the file, kWh/m2/day
TEHRAN_GHI_KWH = [3.06, 4.17, 5.50, 6.48, 7.95, 8.74, 7.99, 7.83, 6.81, 4.98, 3.95, 2.81]


@pytest.fixture(scope="module")
def epw_path(shared_weather):
    return shared_weather / "epw" / "IRN_Tehran-Mehrabad.407540_ITMY.epw"


@pytest.fixture(scope="module")
def epw(epw_path):
    return read_epw(epw_path)


def test_8760_rows_monotonic_unique_on_one_nominal_year(epw):
    assert len(epw) == 8760
    assert epw.time_utc.is_monotonic_increasing and epw.time_utc.is_unique
    assert (epw.time_utc.diff().dropna() == pd.Timedelta("1h")).all()
    # hour 1 of 1 Jan local standard time (UTC+3) ends at 01:00 local = 22:00 UTC the day before
    assert epw.time_utc.iloc[0] == pd.Timestamp("2020-12-31T22:00Z")
    assert epw.time_utc.iloc[-1] == pd.Timestamp("2021-12-31T21:00Z")
    assert (epw.utc_offset_s == 10800).all()
    assert epw.source_year.nunique() == 12  # typical months from 12 source years
    assert epw.attrs["location"]["elevation_m"] == 1190.0


def test_measured_ghi_monthly_means_match_provenance(epw):
    local_month = (epw.time_utc - pd.Timedelta(hours=3) - pd.Timedelta(minutes=30)).dt.month
    kwh = epw.groupby(local_month).ghi_wm2.mean() * 24 / 1000
    np.testing.assert_allclose(kwh.to_numpy(), TEHRAN_GHI_KWH, atol=0.006)
    assert not epw.ghi_estimated.any()


def test_units_and_missing_codes_by_hand(epw, epw_path):
    first = epw_path.read_text().splitlines()[8].split(",")
    r = epw.iloc[0]
    assert r.temp_c == float(first[6]) and r.rh_pct == float(first[8])
    assert r.pressure_hpa == pytest.approx(float(first[9]) / 100)  # Pa -> hPa, ~878
    assert not r.pressure_estimated and r.cloud_frac == float(first[22]) / 10
    assert epw.rain_mm.isna().all()  # precipitation coded 999 throughout (PROVENANCE)
    assert epw.pressure_hpa.between(850, 900).all()


def test_nominal_year_none_on_a_typical_year_is_rejected_as_non_monotonic(epw_path):
    from models.weather.schema import WeatherFormatError
    with pytest.raises(WeatherFormatError, match="monotonic"):
        read_epw(epw_path, nominal_year=None)


def test_missing_codes_become_nan(epw_path, tmp_path):
    lines = epw_path.read_text().splitlines()
    f = lines[8 + 12].split(",")  # 1 Jan hour 13: daylight
    f[6], f[8], f[9], f[13], f[20], f[21], f[22] = "99.9", "999", "999999", "9999", "999", "999", "99"
    p = tmp_path / "m.epw"
    p.write_text("\n".join(lines[:20] + [",".join(f)] + lines[21:]) + "\n")
    d = read_epw(p)
    r = d.iloc[12]
    for col in ["temp_c", "rh_pct", "pressure_hpa", "ghi_wm2", "wind_dir_deg", "wind_ms", "cloud_frac"]:
        assert np.isnan(r[col]), col
    assert d.iloc[11].ghi_wm2 == float(lines[8 + 11].split(",")[13])
