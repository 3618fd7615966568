"""Blocking asset checks: bad data stops here instead of poisoning what follows."""


import dagster as dg
import numpy as np
import pandas as pd

from assets._common import gate
from assets.ccll import ccll_contexts, ccll_daily
from assets.weather import weather_5min, weather_clean, weather_daily
from pipelines.resources import TwinResource

# Physical ranges after cleaning (same envelope as the cleaning limits; a value outside means the
# cleaning stage let something through).
_RANGES = {
    "temp_c": (-35.0, 48.0),
    "rh_pct": (0.0, 100.0),
    "wind_ms": (0.0, 40.0),
    "wind_dir_deg": (0.0, 360.0),
    "pressure_hpa": (500.0, 1100.0),
    "rain_mm": (0.0, 300.0),
    "cloud_frac": (0.0, 1.0),
    "ghi_wm2": (0.0, 1400.0),
}


def _time_axis_ok(t: pd.Series) -> tuple[bool, dict]:
    dup = int(t.duplicated().sum())
    mono = bool(t.is_monotonic_increasing)
    nat = int(t.isna().sum())
    return (dup == 0 and mono and nat == 0), {"duplicates": dup, "monotonic": mono, "nat": nat}


@dg.asset_check(asset=weather_clean, blocking=True, description="time axis unique and monotonic")
def weather_clean_time_axis(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                            weather_clean: pd.DataFrame) -> dg.AssetCheckResult:
    ok, md = _time_axis_ok(weather_clean["time_utc"])
    return gate(context, twin, dg.AssetCheckResult(passed=ok, metadata=md))


@dg.asset_check(asset=weather_clean, blocking=True, description="every value within physical range")
def weather_clean_physical_ranges(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                                  weather_clean: pd.DataFrame) -> dg.AssetCheckResult:
    bad = {}
    for col, (lo, hi) in _RANGES.items():
        if col in weather_clean:
            v = weather_clean[col].astype(float)
            n = int(((v < lo) | (v > hi)).sum())
            if n:
                bad[col] = n
    return gate(context, twin,
                dg.AssetCheckResult(passed=not bad, metadata={"out_of_range": dg.MetadataValue.json(bad)}))


@dg.asset_check(asset=weather_5min, blocking=True, description="regular 5-min UTC grid, unique and monotonic")
def weather_5min_grid(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                      weather_5min: pd.DataFrame) -> dg.AssetCheckResult:
    t = weather_5min["time_utc"]
    ok, md = _time_axis_ok(t)
    steps = np.unique(np.diff(t.dt.tz_convert(None).to_numpy().astype("datetime64[s]").astype(np.int64)))
    md["steps_s"] = dg.MetadataValue.json([int(x) for x in steps[:5]])
    return gate(context, twin, dg.AssetCheckResult(passed=ok and steps.tolist() == [300], metadata=md))


@dg.asset_check(asset=weather_5min, blocking=True,
                description="share of 5-min slots backed by observations >= configured floor")
def weather_5min_obs_backed(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                            weather_5min: pd.DataFrame) -> dg.AssetCheckResult:
    floor = twin.settings().weather.min_obs_backed_frac
    frac = float(weather_5min["obs_backed"].mean())
    return gate(context, twin,
                dg.AssetCheckResult(passed=frac >= floor, metadata={"obs_backed_frac": frac, "floor": floor}))


@dg.asset_check(asset=weather_daily, blocking=True, description="one row per day, no missing day")
def weather_daily_complete(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                           weather_daily: pd.DataFrame) -> dg.AssetCheckResult:
    d = pd.to_datetime(weather_daily["date"])
    expected = pd.date_range(d.min(), d.max(), freq="D")
    missing = len(expected.difference(d))
    dup = int(d.duplicated().sum())
    return gate(context, twin, dg.AssetCheckResult(passed=missing == 0 and dup == 0,
                                                   metadata={"missing_days": missing, "duplicates": dup}))


@dg.asset_check(asset=ccll_contexts, blocking=True, description="the configured number of contexts, none empty")
def ccll_contexts_non_empty(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                            ccll_contexts: dict) -> dg.AssetCheckResult:
    n_expected = twin.settings().ccll.n_contexts
    n_days = list(ccll_contexts["n_days"])
    ok = len(n_days) == n_expected and min(n_days) > 0
    return gate(context, twin,
                dg.AssetCheckResult(passed=ok, metadata={"n_contexts": len(n_days), "min_days": int(min(n_days))}))


@dg.asset_check(asset=ccll_daily, blocking=True, additional_ins={"weather_daily": dg.AssetIn("weather_daily")},
                description="every day of weather_daily mapped to exactly one context")
def ccll_daily_every_day_mapped(context: dg.AssetCheckExecutionContext, twin: TwinResource,
                                ccll_daily: pd.DataFrame, weather_daily: pd.DataFrame) -> dg.AssetCheckResult:
    days = set(pd.to_datetime(weather_daily["date"]).dt.date)
    mapped = pd.to_datetime(ccll_daily["date"]).dt.date
    unmapped = len(days - set(mapped[ccll_daily["context_id"].notna()]))
    dup = int(mapped.duplicated().sum())
    return gate(context, twin, dg.AssetCheckResult(passed=unmapped == 0 and dup == 0,
                                                   metadata={"unmapped_days": unmapped, "duplicates": dup}))


ALL_CHECKS = [
    weather_clean_time_axis,
    weather_clean_physical_ranges,
    weather_5min_grid,
    weather_5min_obs_backed,
    weather_daily_complete,
    ccll_contexts_non_empty,
    ccll_daily_every_day_mapped,
]
