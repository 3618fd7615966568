"""Aggregate stage (paper: Y4 = Aggregate(Y3)): daily climate indicators per LOCAL date.

The day is the local civil date (Asia/Tehran by default): the barn's routines (feeding, daily
growth step) and the daily indicators the growth model consumes follow local days, not UTC days.
Statistics are over the 5-minute slots of that local day (288, or 276/300 on the old Iranian DST
change days). Equations: THI NRC (1971) and VPD Magnus-Tetens / FAO-56, see ``indices``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from models.weather.indices import THI_COMFORT, THI_DANGER, thi_nrc1971, vpd_kpa

DAILY_COLUMNS = [
    "date", "tmin_c", "tmax_c", "tmean_c", "rh_mean_pct", "rh_min_pct", "rh_max_pct",
    "wind_mean_ms", "wind_max_ms", "ghi_sum_kwh_m2", "rain_sum_mm", "vpd_mean_kpa",
    "thi_mean", "thi_max", "hours_thi_ge_72", "hours_thi_ge_79", "season",
    "frac_interp", "frac_clim", "n_slots",
]

#: meteorological seasons by month (WMO convention: DJF, MAM, JJA, SON)
SEASON_OF_MONTH = {12: "DJF", 1: "DJF", 2: "DJF", 3: "MAM", 4: "MAM", 5: "MAM",
                   6: "JJA", 7: "JJA", 8: "JJA", 9: "SON", 10: "SON", 11: "SON"}


def season_of(dates) -> np.ndarray:
    """Meteorological season code (DJF/MAM/JJA/SON) of each date."""
    m = pd.DatetimeIndex(dates).month.to_numpy()
    return np.array([SEASON_OF_MONTH[int(x)] for x in range(1, 13)], dtype=object)[m - 1]


def aggregate_daily(df5: pd.DataFrame, tz: str = "Asia/Tehran") -> pd.DataFrame:
    """One row per local date with the columns of ``DAILY_COLUMNS`` (units in the names).

    ``df5`` is the 5-minute frame of ``to_5min`` (``time_utc``, temp_c, rh_pct, wind_ms,
    ghi_wm2, rain_mm, fill). Sums: GHI W/m2 x 300 s -> kWh/m2; rain mm per slot summed. Hours
    above a THI threshold count 5-min slots with THI >= threshold (x 5/60 h). ``frac_interp`` /
    ``frac_clim`` are the shares of the day's slots flagged 'interp' / 'clim'. ``date`` is a
    datetime64 at midnight (the KStore stores it as DATE).
    """
    if len(df5) == 0:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in DAILY_COLUMNS})
    t = pd.to_datetime(df5["time_utc"], utc=True)
    ns = pd.DatetimeIndex(t).as_unit("ns").asi8
    step_s = float(np.median(np.diff(ns))) / 1e9 if len(t) > 1 else 300.0
    date = t.dt.tz_convert(tz).dt.tz_localize(None).dt.normalize()
    temp = df5["temp_c"].to_numpy(float)
    rh = df5["rh_pct"].to_numpy(float)
    thi = thi_nrc1971(temp, rh)
    fill = df5["fill"].astype(str).to_numpy() if "fill" in df5 else np.full(len(df5), "obs")
    work = pd.DataFrame({
        "date": date.to_numpy(),
        "temp": temp, "rh": rh,
        "wind": df5["wind_ms"].to_numpy(float),
        "ghi": df5["ghi_wm2"].to_numpy(float) if "ghi_wm2" in df5 else np.nan,
        "rain": df5["rain_mm"].to_numpy(float) if "rain_mm" in df5 else np.nan,
        "vpd": vpd_kpa(temp, rh),
        "thi": thi,
        "ge72": (thi >= THI_COMFORT).astype(float),
        "ge79": (thi >= THI_DANGER).astype(float),
        "interp": (fill == "interp").astype(float),
        "clim": (fill == "clim").astype(float),
    })
    g = work.groupby("date", sort=True)
    h_per_slot = step_s / 3600.0
    out = pd.DataFrame({
        "tmin_c": g["temp"].min(), "tmax_c": g["temp"].max(), "tmean_c": g["temp"].mean(),
        "rh_mean_pct": g["rh"].mean(), "rh_min_pct": g["rh"].min(), "rh_max_pct": g["rh"].max(),
        "wind_mean_ms": g["wind"].mean(), "wind_max_ms": g["wind"].max(),
        "ghi_sum_kwh_m2": g["ghi"].sum(min_count=1) * step_s / 3.6e6,
        "rain_sum_mm": g["rain"].sum(min_count=1),
        "vpd_mean_kpa": g["vpd"].mean(),
        "thi_mean": g["thi"].mean(), "thi_max": g["thi"].max(),
        "hours_thi_ge_72": g["ge72"].sum() * h_per_slot,
        "hours_thi_ge_79": g["ge79"].sum() * h_per_slot,
        "frac_interp": g["interp"].mean(), "frac_clim": g["clim"].mean(),
        "n_slots": g.size().astype(np.int64),
    }).reset_index()
    out["season"] = pd.Series(season_of(out["date"]), dtype="string")
    out["date"] = pd.to_datetime(out["date"])
    return out[DAILY_COLUMNS]
