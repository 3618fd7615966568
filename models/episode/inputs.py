"""The episode's inputs as arrays and maps: the disturbance window, CCLL days, SARG reference."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from models.episode.config import EpisodeConfig

#: the columns of the weather chain's 5-minute frame that ``weather_array`` reads
EPISODE_WEATHER_COLUMNS = ("time_utc", "temp_c", "rh_pct", "wind_ms", "ghi_wm2", "pressure_hpa", "obs_backed")


def weather_array(weather_5min: pd.DataFrame, cfg: EpisodeConfig, spec):
    """(K, 5) disturbance array for the episode window, its times and quality flags."""
    def col(*names):
        for n in names:
            if n in weather_5min.columns:
                return n
        raise ValueError(f"weather_5min lacks a column {names[0]!r} (or {', '.join(names[1:])})")

    tcol = col("time_utc")
    t = pd.to_datetime(weather_5min[tcol], utc=True)
    start = (pd.Timestamp(cfg.start_date, tz="UTC") - pd.Timedelta(hours=cfg.utc_offset_h))
    K = cfg.n_days * cfg.steps_per_day
    tn = t.dt.tz_convert("UTC").dt.tz_localize(None).to_numpy().astype("datetime64[ns]")
    i0 = int(np.searchsorted(tn, start.tz_localize(None).to_datetime64()))
    if i0 >= len(t) or t.iloc[i0] != start:
        raise ValueError(f"weather_5min: no row at the episode start {start} (local midnight of "
                         f"{cfg.start_date}, UTC{cfg.utc_offset_h:+g} h); covers {t.iloc[0]}..{t.iloc[-1]}")
    if i0 + K > len(t):
        raise ValueError(f"weather_5min: {cfg.n_days} days from {cfg.start_date} need {K} rows from "
                         f"row {i0 + 1}, only {len(t) - i0} left (ends {t.iloc[-1]})")
    win = weather_5min.iloc[i0:i0 + K]
    tw = t.iloc[i0:i0 + K]
    dt = np.diff(tn[i0:i0 + K].astype("datetime64[s]").astype(np.int64))
    bad = np.flatnonzero(dt != int(cfg.dt_s))
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"weather_5min: row {i0 + j + 2} (time_utc {tw.iloc[j + 1]}) is not "
                         f"{cfg.dt_s:g} s after the previous row")
    cols = [col("t_out_c", "temp_c"), col("rh_out_pct", "rh_pct"), col("wind_ms"),
            col("ghi_wm2"), col("pressure_hpa")]
    W = np.column_stack([win[c].to_numpy(dtype=float, na_value=np.nan) for c in cols])
    W[:, 4] = np.where(np.isfinite(W[:, 4]), W[:, 4], spec.p_site_pa / 100.0)
    for j, c in enumerate(cols[:4]):
        nb = np.flatnonzero(~np.isfinite(W[:, j]))
        if nb.size:
            raise ValueError(f"weather_5min: row {i0 + int(nb[0]) + 1}, field '{c}' is not finite")
    obs = (win["obs_backed"].to_numpy(bool) if "obs_backed" in win.columns else np.ones(K, bool))
    return W, tw.reset_index(drop=True), obs


def ccll_map(ccll_daily: pd.DataFrame | None) -> dict:
    if ccll_daily is None or len(ccll_daily) == 0:
        return {}
    need = ["date", "context_id", "confidence", "vent_bias", "heat_bias", "comfort_weight_adj"]
    miss = [c for c in need if c not in ccll_daily.columns]
    if miss:
        raise ValueError(f"ccll_daily lacks columns {miss}")
    d = pd.to_datetime(ccll_daily["date"]).dt.strftime("%Y-%m-%d")
    recs = ccll_daily[need[1:]].to_dict("records")
    def conv(kk, v):
        if v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)):
            return "" if kk == "context_id" else math.nan
        return str(v) if kk == "context_id" else float(v)

    return {k: {kk: conv(kk, v) for kk, v in r.items()} for k, r in zip(d, recs)}


def ref_map(sarg_ref: pd.DataFrame | None) -> dict:
    if sarg_ref is None:
        return {}
    return {int(r["day"]): r for r in sarg_ref.to_dict("records")}


