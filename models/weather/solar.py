"""Solar geometry and global horizontal irradiance (GHI) estimated from cloud cover.

Used where a weather source has no measured radiation (SYNOP, OpenWeather): clear-sky GHI from
pvlib's Ineichen-Perez model (Linke turbidity from pvlib's monthly climatology) times the
Kasten & Czeplak (1980) cloud attenuation. Solar time helpers serve the sync stage.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pvlib

#: Kasten & Czeplak (1980), Solar Energy 24(2):177-189, eq. for all cloud types:
#: G = G_clear * (1 - KC_A * n ** KC_B), n = total cloud cover as a fraction (oktas / 8).
KC_A = 0.75
KC_B = 3.4


def _utc_index(time_utc) -> pd.DatetimeIndex:
    idx = pd.DatetimeIndex(time_utc)
    if idx.tz is None:
        raise ValueError("time_utc must be tz-aware (UTC)")
    return idx.tz_convert("UTC")


def clearsky_ghi_wm2(time_utc, lat: float, lon: float, altitude_m: float,
                     pressure_hpa=None) -> np.ndarray:
    """Clear-sky GHI, W/m2, Ineichen & Perez (2002) via pvlib.location.Location.get_clearsky.

    ``pressure_hpa`` (station pressure, scalar or array) sets the absolute air mass; if None pvlib
    derives it from ``altitude_m`` with its standard-atmosphere ``alt2pres``.
    """
    idx = _utc_index(time_utc)
    if len(idx) == 0:
        return np.zeros(0)
    loc = pvlib.location.Location(lat, lon, tz="UTC", altitude=altitude_m)
    kw = {}
    if pressure_hpa is not None:
        p = np.asarray(pressure_hpa, dtype=float) * 100.0
        p = np.where(np.isfinite(p) & (p > 30000) & (p < 110000), p,
                     pvlib.atmosphere.alt2pres(altitude_m))
        kw["pressure"] = p if p.ndim else float(p)
    with warnings.catch_warnings():  # pvlib 0.16 still calls DatetimeIndex.dayofyear
        warnings.simplefilter("ignore", FutureWarning)
        warnings.simplefilter("ignore", DeprecationWarning)
        cs = loc.get_clearsky(idx, model="ineichen", **kw)
    return np.clip(cs["ghi"].to_numpy(dtype=float), 0.0, None)


def kasten_czeplak_factor(cloud_frac) -> np.ndarray:
    """Cloud attenuation factor 1 - 0.75 n^3.4 (Kasten & Czeplak 1980); n clipped to 0..1."""
    n = np.clip(np.asarray(cloud_frac, dtype=float), 0.0, 1.0)
    return 1.0 - KC_A * n**KC_B


def estimate_ghi_wm2(time_utc, lat: float, lon: float, altitude_m: float, cloud_frac,
                     pressure_hpa=None) -> np.ndarray:
    """Estimated GHI, W/m2: pvlib Ineichen clear sky x (1 - 0.75 n^3.4) (Kasten & Czeplak 1980).

    Instantaneous value at each ``time_utc``; NaN in daylight where ``cloud_frac`` is NaN, 0 at night.
    """
    cs = clearsky_ghi_wm2(time_utc, lat, lon, altitude_m, pressure_hpa)
    f = kasten_czeplak_factor(np.broadcast_to(np.asarray(cloud_frac, float), cs.shape))
    return np.where(cs > 0, cs * f, 0.0)  # night is 0 even where the cloud report is missing


def equation_of_time_min(time_utc) -> np.ndarray:
    """Equation of time, minutes (Spencer 1971 via pvlib.solarposition.equation_of_time_spencer71)."""
    idx = _utc_index(time_utc)
    return np.asarray(pvlib.solarposition.equation_of_time_spencer71(idx.day_of_year), dtype=float)


def solar_time_offset(time_utc, lon: float) -> pd.DatetimeIndex:
    """Apparent (true) solar time at longitude ``lon`` (deg east), tz-naive.

    AST = UTC + lon/15 h + EoT (Spencer 1971); e.g. Qazvin (50.06 E) is about UTC + 3 h 20 min.
    """
    idx = _utc_index(time_utc)
    shift_s = lon / 15.0 * 3600.0 + equation_of_time_min(idx) * 60.0
    return idx.tz_localize(None) + pd.to_timedelta(np.round(shift_s * 1e3), unit="ms")


def solar_hour(time_utc, lon: float) -> np.ndarray:
    """Apparent solar hour of day, 0..24 (12 = solar noon)."""
    ast = solar_time_offset(time_utc, lon)
    return (ast.hour + ast.minute / 60.0 + ast.second / 3600.0 + ast.microsecond / 3.6e9).to_numpy()
