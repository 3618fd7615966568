"""Weather assets: Y -> Clean -> Sync -> ResampleFill -> Aggregate (the paper's CCLL input chain).

Each asset reads its inputs, calls one or two domain functions and returns the value with metadata.
"""


import dagster as dg
import pandas as pd

from assets._common import GROUP_WEATHER, KSTORE_POOL, log_lineage, md_table, store_table
from assets.fingerprints import stage_fingerprints
from models.weather.clean import CleaningLimits, clean_weather
from models.weather.daily import aggregate_daily
from models.weather.readers import read_weather
from models.weather.resample import to_5min
from models.weather.timeaxis import sync_time
from warehouse.kstore import append_rows
from warehouse.lineage import fingerprint_file, record_lineage


def weather_files(s) -> list:
    """The configured weather files, then the inbox folder's files in name order."""
    files = [s.resolve(p) for p in s.weather.paths]
    if s.weather.inbox_dir is not None:
        inbox = s.resolve(s.weather.inbox_dir)
        if inbox.is_dir():
            files += sorted(f for f in inbox.iterdir() if f.is_file() and not f.name.startswith("."))
    return files


def _restrict_period(df: pd.DataFrame, tz: str, start: str | None, end: str | None) -> pd.DataFrame:
    """Keep the rows whose LOCAL date is within [start, end] (inclusive)."""
    if start is None and end is None:
        return df
    local_date = df["time_utc"].dt.tz_convert(tz).dt.date
    keep = pd.Series(True, index=df.index)
    if start is not None:
        keep &= local_date >= pd.Timestamp(start).date()
    if end is not None:
        keep &= local_date <= pd.Timestamp(end).date()
    return df.loc[keep].reset_index(drop=True)


@dg.asset(group_name=GROUP_WEATHER, required_resource_keys={"twin"}, pool=KSTORE_POOL, kinds={"pandas"})
def raw_weather(context: dg.AssetExecutionContext) -> dg.Output[pd.DataFrame]:
    """Every configured weather file read into the normalized frame (format detected per file)."""
    s = context.resources.twin.settings()
    frames, inputs = [], []
    for path in weather_files(s):
        frames.append(
            read_weather(
                path,
                format=s.weather.format,
                lat=s.site.lat_deg,
                lon=s.site.lon_deg,
                altitude_m=s.site.altitude_m,
            )
        )
        inputs.append(fingerprint_file(path))
        context.log.info(f"read {len(frames[-1]):,} rows from {path.name}")
    df = pd.concat(frames, ignore_index=True).sort_values("time_utc", kind="stable")
    df = _restrict_period(df.reset_index(drop=True), s.site.timezone, s.weather.start, s.weather.end)
    if df.empty:
        raise ValueError(
            f"no weather rows in the configured period {s.weather.start}..{s.weather.end} "
            f"for {[str(p) for p in s.weather.paths]}"
        )
    log_lineage(context, context.resources.twin, inputs, len(df),
                details={"start": s.weather.start, "end": s.weather.end, "format": s.weather.format,
                         "stage_fingerprint": stage_fingerprints(s)["weather"]})
    return dg.Output(
        df,
        metadata={
            "rows": len(df),
            "first_utc": str(df["time_utc"].min()),
            "last_utc": str(df["time_utc"].max()),
            "sources": ", ".join(sorted(df["source"].astype(str).unique())),
            "inputs": dg.MetadataValue.json(inputs),
        },
    )


@dg.asset(group_name=GROUP_WEATHER, required_resource_keys={"twin"}, pool=KSTORE_POOL, kinds={"pandas", "duckdb"})
def weather_clean(context: dg.AssetExecutionContext, raw_weather: pd.DataFrame) -> dg.Output[pd.DataFrame]:
    """Duplicates, invalid times, impossible values, spikes and inconsistencies removed to quarantine."""
    twin = context.resources.twin
    res = clean_weather(raw_weather, CleaningLimits(altitude_m=twin.settings().site.altitude_m))
    q = res.quarantine.assign(run_id=context.run.run_id)
    with twin.kstore().writer() as con:
        # quarantine is an append-only history: each run adds its own rejected values
        append_rows(con, "quarantine", q)
        record_lineage(
            con, "weather_clean", context.run.run_id, twin.settings().config_hash(),
            inputs={"raw_weather_rows": len(raw_weather)}, row_count=len(res.clean),
            details={"quarantined_values": len(q), "counts": res.counts},
        )
    by_reason = q.groupby(q["reason"].astype(str).str.split(":").str[0]).size()
    return dg.Output(
        res.clean,
        metadata={
            "rows_in": len(raw_weather),
            "rows_out": len(res.clean),
            "quarantined_values": len(q),
            "quarantine_by_reason": dg.MetadataValue.json({k: int(v) for k, v in by_reason.items()}),
            "counts": dg.MetadataValue.json({k: int(v) for k, v in res.counts.items()}),
        },
    )


@dg.asset(group_name=GROUP_WEATHER, required_resource_keys={"twin"}, pool=KSTORE_POOL, kinds={"pandas"})
def weather_synced(context: dg.AssetExecutionContext, weather_clean: pd.DataFrame) -> dg.Output[pd.DataFrame]:
    """One unique, monotonic UTC axis with local (Asia/Tehran) and apparent solar time columns."""
    s = context.resources.twin.settings()
    df = sync_time(weather_clean, tz=s.site.timezone, lon_deg=s.site.lon_deg)
    log_lineage(context, context.resources.twin, {"weather_clean_rows": len(weather_clean)}, len(df))
    return dg.Output(df, metadata={"rows": len(df), "timezone": s.site.timezone})


@dg.asset(
    group_name=GROUP_WEATHER,
    required_resource_keys={"twin"},
    pool=KSTORE_POOL,
    kinds={"pandas", "parquet"},
    metadata={"partition_by": "year"},
)
def weather_5min(context: dg.AssetExecutionContext, weather_synced: pd.DataFrame) -> dg.Output[pd.DataFrame]:
    """Regular 5-minute grid: short gaps interpolated, long gaps from climatology, each slot flagged."""
    s = context.resources.twin.settings()
    df = to_5min(weather_synced, max_interp_gap_h=s.weather.max_interp_gap_h,
                 lat_deg=s.site.lat_deg, lon_deg=s.site.lon_deg)  # GHI follows the sun between obs
    df = df.assign(year=df["time_utc"].dt.year.astype("int32"))
    log_lineage(context, context.resources.twin, {"weather_synced_rows": len(weather_synced)}, len(df),
                details={"max_interp_gap_h": s.weather.max_interp_gap_h})
    fill_counts = df["fill"].astype(str).value_counts().to_dict() if "fill" in df else {}
    return dg.Output(
        df,
        metadata={
            "slots": len(df),
            "obs_backed_frac": float(df["obs_backed"].mean()),
            "fill": dg.MetadataValue.json({k: int(v) for k, v in fill_counts.items()}),
            "years": dg.MetadataValue.json(sorted(int(y) for y in df["year"].unique())),
        },
    )


@dg.asset(group_name=GROUP_WEATHER, required_resource_keys={"twin"}, pool=KSTORE_POOL, kinds={"pandas", "duckdb"})
def weather_daily(context: dg.AssetExecutionContext, weather_5min: pd.DataFrame) -> dg.Output[pd.DataFrame]:
    """Per local day: temperature, humidity, wind, radiation, rain, VPD, THI and filled fractions."""
    s = context.resources.twin.settings()
    daily = aggregate_daily(weather_5min, tz=s.site.timezone)
    store_table(context, context.resources.twin, "weather_daily", daily,
                inputs={"weather_5min_slots": len(weather_5min)})
    return dg.Output(
        daily,
        metadata={
            "days": len(daily),
            "tmean_c_mean": float(daily["tmean_c"].mean()),
            "days_thi_max_ge_72": int((daily["thi_max"] >= 72).sum()),
            "preview": md_table(daily[["date", "tmin_c", "tmax_c", "rh_mean_pct", "thi_max", "season"]]),
        },
    )
