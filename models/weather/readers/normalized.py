"""Reader for a plain CSV already in the normalized column names (the simplest way to bring
weather from any other source: convert it to these columns yourself).

Required: ``time_utc`` (ISO 8601; a time without offset is taken as UTC), ``temp_c``, ``rh_pct``,
``wind_ms``. Optional: ``wind_dir_deg``, ``pressure_hpa`` (station) or ``mslp_hpa`` (sea level,
reduced to station pressure and flagged), ``rain_mm``, ``rain_period_h``, ``cloud_frac``,
``ghi_wm2`` (measured; else estimated from ``cloud_frac``), ``utc_offset_s``. Missing optional
values are NaN; missing pressure altogether is the standard-atmosphere pressure at ``altitude_m``
(flagged).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from models.weather import solar
from models.weather.readers import _common as c

REQUIRED = ["time_utc", "temp_c", "rh_pct", "wind_ms"]
OPTIONAL = ["wind_dir_deg", "pressure_hpa", "mslp_hpa", "rain_mm", "rain_period_h", "cloud_frac",
            "ghi_wm2", "utc_offset_s"]
NORMALIZED_EXTRA = ["rain_period_h"]


def read_normalized_csv(path, lat: float, lon: float, altitude_m: float,
                        utc_offset_s: int = 0) -> pd.DataFrame:
    """Read a CSV with normalized column names (module docstring); site needed for GHI/pressure.

    Parsed in chunks of ``_common.CHUNK_ROWS`` rows, so a multi-million-row one-minute file needs
    memory for its typed columns, not for one Python string per field.
    """
    parts = [c.finish(path, _typed_chunk(path, flat, lat, lon, altitude_m, utc_offset_s), NORMALIZED_EXTRA)
             for flat in c.iter_csv(path, c.text_lines(path), REQUIRED)]
    return parts[0] if len(parts) == 1 else pd.concat(parts, ignore_index=True)


def _typed_chunk(path, flat: pd.DataFrame, lat: float, lon: float, altitude_m: float,
                 utc_offset_s: int) -> pd.DataFrame:
    """One chunk of str columns as the typed normalized columns (pressure and GHI completed)."""
    n = len(flat)
    v = {k: (c.to_float(path, flat, k) if k in flat.columns else np.full(n, np.nan))
         for k in REQUIRED[1:] + OPTIONAL}
    t = c.parse_time_utc(path, flat["time_utc"].to_numpy(), flat["_row"].to_numpy(), "time_utc")
    if "pressure_hpa" in flat.columns:
        p = v["pressure_hpa"]
        p_est = ~np.isfinite(p) & np.isfinite(v["mslp_hpa"])  # fill gaps from mslp_hpa if given
        p = np.where(p_est, c.station_pressure_hpa(v["mslp_hpa"], v["temp_c"], altitude_m), p)
    elif "mslp_hpa" in flat.columns:
        p = c.station_pressure_hpa(v["mslp_hpa"], v["temp_c"], altitude_m)
        p_est = np.ones(n, bool)
    else:  # ICAO standard atmosphere: p = 1013.25 (1 - 0.0065 z / 288.15)^5.255
        p = np.full(n, 1013.25 * (1 - 0.0065 * altitude_m / 288.15) ** 5.255)
        p_est = np.ones(n, bool)
    has_ghi = np.isfinite(v["ghi_wm2"])
    est = solar.estimate_ghi_wm2(t, lat, lon, altitude_m, v["cloud_frac"], p)
    off = np.where(np.isfinite(v["utc_offset_s"]), v["utc_offset_s"], utc_offset_s).astype(np.int64)
    return pd.DataFrame({
        "time_utc": t, "temp_c": v["temp_c"], "rh_pct": v["rh_pct"], "wind_ms": v["wind_ms"],
        "wind_dir_deg": v["wind_dir_deg"], "pressure_hpa": p, "rain_mm": v["rain_mm"],
        "cloud_frac": v["cloud_frac"], "ghi_wm2": np.where(has_ghi, v["ghi_wm2"], est),
        "ghi_estimated": ~has_ghi, "pressure_estimated": p_est,
        "source": f"csv:{Path(path).name}", "source_row": flat["_row"].to_numpy(),
        "utc_offset_s": off, "rain_period_h": v["rain_period_h"],
    })
