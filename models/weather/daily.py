"""Aggregate stage (paper: Y4 = Aggregate(Y3)): daily climate indicators per LOCAL date.

The day is the local civil date (Asia/Tehran by default): the barn's routines (feeding, daily
growth step) and the daily indicators the growth model consumes follow local days, not UTC days.
Statistics are over the 5-minute slots of that local day (288, or 276/300 on the old Iranian DST
change days). Equations: THI NRC (1971) and VPD Magnus-Tetens / FAO-56, see ``indices``.
"""

from __future__ import annotations

from collections.abc import Iterable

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


def aggregate_daily(df5: pd.DataFrame, tz: str = "Asia/Tehran", step_s: float | None = None) -> pd.DataFrame:
    """One row per local date with the columns of ``DAILY_COLUMNS`` (units in the names).

    ``df5`` is the 5-minute frame of ``to_5min`` (``time_utc``, temp_c, rh_pct, wind_ms,
    ghi_wm2, rain_mm, fill). Sums: GHI W/m2 x 300 s -> kWh/m2; rain mm per slot summed. Hours
    above a THI threshold count 5-min slots with THI >= threshold (x 5/60 h). ``frac_interp`` /
    ``frac_clim`` are the shares of the day's slots flagged 'interp' / 'clim'. ``date`` is a
    datetime64 at midnight (the KStore stores it as DATE). ``step_s`` is the slot length, s
    (default: the median spacing of the rows).
    """
    if len(df5) == 0:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in DAILY_COLUMNS})
    t = pd.DatetimeIndex(pd.to_datetime(df5["time_utc"], utc=True))
    order = None
    if not t.is_monotonic_increasing:
        order = np.argsort(t.as_unit("ns").asi8, kind="stable")
        t = t[order]
    ns = t.as_unit("ns").asi8
    if step_s is None:
        step_s = float(np.median(np.diff(ns))) / 1e9 if len(t) > 1 else 300.0
    local_day = t.tz_convert(tz).tz_localize(None).normalize()
    # rows are in time order, so each local day is one contiguous run: reduce over run starts
    day_ns = local_day.as_unit("ns").asi8
    starts = np.flatnonzero(np.r_[True, day_ns[1:] != day_ns[:-1]])
    counts = np.diff(np.r_[starts, len(day_ns)])

    def col(name):
        if name not in df5:
            return np.full(len(t), np.nan)
        v = df5[name].to_numpy(dtype=float, na_value=np.nan)
        return v[order] if order is not None else v

    def mean(x):
        ok = np.isfinite(x)
        n = np.add.reduceat(ok.astype(float), starts)
        sm = np.add.reduceat(np.where(ok, x, 0.0), starts)
        return np.divide(sm, n, out=np.full(starts.size, np.nan), where=n > 0)

    def total(x):
        ok = np.isfinite(x)
        n = np.add.reduceat(ok.astype(np.int64), starts)
        return np.where(n > 0, np.add.reduceat(np.where(ok, x, 0.0), starts), np.nan)

    def vmin(x):
        return np.fmin.reduceat(x, starts)

    def vmax(x):
        return np.fmax.reduceat(x, starts)

    temp, rh, wind = col("temp_c"), col("rh_pct"), col("wind_ms")
    thi = thi_nrc1971(temp, rh)
    if "fill" in df5:
        fill = df5["fill"]
        interp = (fill == "interp").to_numpy(dtype=float)
        clim = (fill == "clim").to_numpy(dtype=float)
        if order is not None:
            interp, clim = interp[order], clim[order]
    else:
        interp = clim = np.zeros(len(t))
    h_per_slot = step_s / 3600.0
    dates = pd.DatetimeIndex(day_ns[starts])
    out = pd.DataFrame({
        "date": dates,
        "tmin_c": vmin(temp), "tmax_c": vmax(temp), "tmean_c": mean(temp),
        "rh_mean_pct": mean(rh), "rh_min_pct": vmin(rh), "rh_max_pct": vmax(rh),
        "wind_mean_ms": mean(wind), "wind_max_ms": vmax(wind),
        "ghi_sum_kwh_m2": total(col("ghi_wm2")) * step_s / 3.6e6,
        "rain_sum_mm": total(col("rain_mm")),
        "vpd_mean_kpa": mean(vpd_kpa(temp, rh)),
        "thi_mean": mean(thi), "thi_max": vmax(thi),
        "hours_thi_ge_72": np.add.reduceat((thi >= THI_COMFORT).astype(float), starts) * h_per_slot,
        "hours_thi_ge_79": np.add.reduceat((thi >= THI_DANGER).astype(float), starts) * h_per_slot,
        "season": pd.Series(season_of(dates), dtype="string"),
        "frac_interp": np.add.reduceat(interp, starts) / counts,
        "frac_clim": np.add.reduceat(clim, starts) / counts,
        "n_slots": counts.astype(np.int64),
    })
    return out[DAILY_COLUMNS]


def aggregate_daily_parts(parts: Iterable[pd.DataFrame], tz: str = "Asia/Tehran",
                          step_s: float = 300.0) -> pd.DataFrame:
    """``aggregate_daily`` over a 5-minute record delivered in consecutive time-ordered parts (e.g.
    one UTC year each), holding one part at a time: a local day cut by a part's end is carried
    into the next part, so every day is reduced over all its slots at once and the rows equal
    those of ``aggregate_daily`` on the whole record with slots of ``step_s`` seconds."""
    days: list[pd.DataFrame] = []
    carry: pd.DataFrame | None = None
    for part in parts:
        df = part if carry is None else pd.concat([carry, part], ignore_index=True)
        if len(df) == 0:
            continue
        local = pd.DatetimeIndex(pd.to_datetime(df["time_utc"], utc=True)).tz_convert(tz).tz_localize(None)
        last_day = local[-1].normalize()
        cut = int(np.searchsorted(local.normalize().as_unit("ns").asi8, last_day.as_unit("ns").value))
        if cut:
            days.append(aggregate_daily(df.iloc[:cut], tz, step_s))
        carry = df.iloc[cut:].reset_index(drop=True)
        del df, part
    if carry is not None and len(carry):
        days.append(aggregate_daily(carry, tz, step_s))
    if not days:
        return aggregate_daily(pd.DataFrame(), tz, step_s)
    return pd.concat(days, ignore_index=True)
