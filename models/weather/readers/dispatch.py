"""``read_weather``: pick the reader from the file's content (not its name) and call it."""

from __future__ import annotations

import csv
import inspect
import json

import pandas as pd

from models.weather.readers import _common as c
from models.weather.readers.epw import read_epw, read_epw_location
from models.weather.readers.meteomanz import read_meteomanz_raw, read_meteomanz_synop
from models.weather.readers.normalized import read_normalized_csv
from models.weather.readers.owm import read_owm_bulk_csv, read_owm_json
from models.weather.schema import WeatherFormatError
from models.weather.units import check_temperature_units, site_of

#: format name -> (reader, how it is recognised)
FORMATS = {
    "meteomanz_synop": (read_meteomanz_synop, "CSV header with time_utc, mslp_hpa, wind_speed_ms"),
    "meteomanz_raw": (read_meteomanz_raw, "CSV header 'Station ∆,Date,UTC time,...' (meteomanz.com)"),
    "owm_bulk": (read_owm_bulk_csv, "CSV header with dt, temp, humidity, clouds_all (OpenWeather History Bulk)"),
    "owm_json": (read_owm_json, "JSON object with 'list' (History API) or 'hourly'/'data' (One Call)"),
    "epw": (read_epw, "first line 'LOCATION,...' (EnergyPlus EPW)"),
    "normalized_csv": (read_normalized_csv, ("CSV header with time_utc, temp_c, rh_pct, wind_ms "
                                             "(normalized names; needs lat, lon, altitude_m)")),
}
#: site keyword -> per-reader parameter name
SITE_ALIASES = {"altitude_m": {"read_meteomanz_synop": "station_elevation_m",
                               "read_meteomanz_raw": "station_elevation_m"}}
#: site keywords a caller may always pass; readers that take their own (EPW header) ignore them
SITE_KEYS = {"lat", "lon", "altitude_m"}


def known_formats_text() -> str:
    return "; ".join(f"{k}: {v[1]}" for k, v in FORMATS.items())


def detect_format(path) -> str:
    """Format name from the content: EPW LOCATION line, JSON keys, or the CSV header."""
    cut = c.read_head(path)
    text = c.decode_text(path, cut)
    head = text.lstrip()
    if not head:
        raise WeatherFormatError(str(path), "file is empty")
    first = head.splitlines()[0]
    if first.upper().startswith("LOCATION,"):
        return "epw"
    if head.startswith("{"):
        try:
            doc = json.loads(c.decode_text(path, c.read_bytes(path), csv_header=False))
        except json.JSONDecodeError:
            doc = {}
        if isinstance(doc, dict) and ("list" in doc or "hourly" in doc or "data" in doc
                                      or "current" in doc):
            return "owm_json"
        keys = sorted(doc) if isinstance(doc, dict) else type(doc).__name__
        raise WeatherFormatError(str(path), f"JSON with keys {keys} is no known weather format. "
                                 f"Known formats: {known_formats_text()}")
    cols = {h.strip() for h in next(csv.reader([first]))}
    if {"time_utc", "mslp_hpa", "wind_speed_ms"} <= cols:
        return "meteomanz_synop"
    if "Station ∆" in cols or "Wins speed (Km/h)" in cols:
        return "meteomanz_raw"
    if {"dt", "temp", "humidity"} <= cols:
        return "owm_bulk"
    if {"time_utc", "temp_c", "rh_pct", "wind_ms"} <= cols:
        return "normalized_csv"
    raise WeatherFormatError(str(path), f"unknown weather format (header {first[:120]!r}). "
                             f"Known formats: {known_formats_text()}", row=0)


def read_weather(path, format: str = "auto", **site) -> pd.DataFrame:
    """Read any supported weather file into the normalized frame.

    ``format``: "auto" (detect by content) or one of ``FORMATS``. ``site`` keywords: ``lat``,
    ``lon``, ``altitude_m`` (site; passed to readers that use them, ignored by EPW which has its
    own LOCATION), plus reader options (``units``, ``nominal_year``, ``wmo_id``, ``utc_offset_s``).
    .gz files are read transparently.
    """
    if format == "auto":
        format = detect_format(path)
    if format not in FORMATS:
        raise ValueError(f"unknown format {format!r}; known: {sorted(FORMATS)}")
    reader = FORMATS[format][0]
    params = inspect.signature(reader).parameters
    need = [k for k, p in params.items() if k != "path" and p.default is inspect.Parameter.empty]
    lacking = [k for k in need if k not in site]
    if lacking:
        raise TypeError(f"{reader.__name__} ({format}) needs {lacking} (site keywords)")
    kw = {}
    for k, v in site.items():
        name = SITE_ALIASES.get(k, {}).get(reader.__name__, k)
        if name in params:
            kw[name] = v
        elif k not in SITE_KEYS:
            raise TypeError(f"{reader.__name__} ({format}) takes no option {k!r}; "
                            f"it takes {[p for p in params if p != 'path']}")
    df = reader(path, **kw)
    _check_units(df, path, format, {**{k: p.default for k, p in params.items()}, **kw})
    return df


def _check_units(df: pd.DataFrame, path, format: str, args: dict) -> None:
    """Refuse the file if its temperatures read like degF or K (models.weather.units), against
    the site's normals where the file's site is known."""
    if df.empty or "temp_c" not in df.columns:
        return
    if format == "epw":
        loc = read_epw_location(path)
        lat, lon = loc["lat"], loc["lon"]
    else:
        lat, lon = args.get("lat"), args.get("lon")
    lat = lat if isinstance(lat, (int, float)) else None
    lon = lon if isinstance(lon, (int, float)) else None
    site = site_of(str(df["source"].iloc[0]) if "source" in df.columns else None, lat, lon)
    check_temperature_units(df["time_utc"], df["temp_c"], str(path), lat_deg=lat if lat is not None
                            else (site.lat_deg if site else None), site=site)
