"""Study assets: the weather of each site and one scenario run per (site, run) partition.

Sites and runs are dynamic partitions (``barntwin sweep``, ``barntwin run`` and ``barntwin
evaluate`` add them); each run partition writes its own Parquet segment (warehouse/segments.py)
and never the KStore, so partitions can run side by side, in processes or on Celery workers.
``sweep_result`` and ``evaluation`` aggregate the segments through DuckDB.
"""

import json
import warnings
from datetime import UTC, datetime
from pathlib import Path

import dagster as dg
import pandas as pd

from assets._common import KSTORE_POOL, asset_options
from assets.checks import daily_complete_ok, grid_5min_ok
from assets.resources import TwinResource
from assets.settings import (
    barn_path,
    barn_spec,
    episode_config,
    qlpv_barn_warning,
    run_config_hash,
)
from models.evaluation.runs import RunKey, reference_for, reference_key, run_scenario
from models.evaluation.study import study_table
from models.weather import pipeline as wp
from models.weather.site import Site
from warehouse import segments
from warehouse.kstore import replace_table
from warehouse.lineage import code_version, content_sha256, record_lineage
from warehouse.schema import table_columns

GROUP_STUDIES = "studies"
_OPTS = asset_options(GROUP_STUDIES, "study", "assets/studies.py", "models", "warehouse")
site_partitions = dg.DynamicPartitionsDefinition(name="site")
run_partitions = dg.DynamicPartitionsDefinition(name="run")
study_partitions = dg.MultiPartitionsDefinition({"site": site_partitions, "run": run_partitions})
#: the 5-minute columns a run reads
W5_COLUMNS = ("time_utc", "temp_c", "rh_pct", "wind_ms", "ghi_wm2", "pressure_hpa", "obs_backed")


with warnings.catch_warnings():   # a stable part of Dagster's API, still labelled beta
    warnings.simplefilter("ignore", dg.BetaWarning)
    _SITE_OF_RUN = dg.MultiToSingleDimensionPartitionMapping(partition_dimension_name="site")


def studies_root(twin: TwinResource) -> Path:
    """Where the study segments live: <artefact root of the KStore>/studies."""
    s = twin.settings()
    return s.artefact_root() / "studies"


def site_dir(twin: TwinResource, site: str) -> Path:
    return studies_root(twin) / "sites" / site


def registered_site(twin: TwinResource, site: str) -> dict:
    """The registry row of a site (KStore table study_site); KeyError naming it if absent."""
    df = twin.kstore().read_df("SELECT * FROM study_site WHERE site = ?", [site])
    if df.empty:
        raise KeyError(f"site {site!r} is not registered in the KStore (barntwin sweep --sites registers sites)")
    return df.iloc[0].to_dict()


# the study assets check their own partition in their step (check_specs): a separate check step
# would cost each partition run one more process under the multiprocess executor
SITE_CHECK = dg.AssetCheckSpec(
    "site_weather_complete", asset="site_weather", blocking=True,
    description="The site's 5-minute weather is a regular 300-s UTC grid and its daily weather has one "
                "row per day, none missing.")
RUN_CHECK = dg.AssetCheckSpec(
    "scenario_run_segment_sound", asset="scenario_run", blocking=True,
    description="The run's KPI row has comfort and safety within 0..100 % and energy not negative, and "
                "its day records number each day once.")


def site_check(w5: pd.DataFrame, daily: pd.DataFrame) -> dg.AssetCheckResult:
    """SITE_CHECK on a site's 5-minute and daily weather."""
    grid, md = grid_5min_ok(w5)
    days, md_days = daily_complete_ok(daily)
    return dg.AssetCheckResult(check_name=SITE_CHECK.name, passed=grid and days, metadata={**md, **md_days})


def run_check(row: dict, days: pd.DataFrame) -> dg.AssetCheckResult:
    """RUN_CHECK on a scenario run's KPI row and day records."""
    kpi_ok = (0 <= row["comfort_pct"] <= 100 and 0 <= row.get("safety_pct", 0) <= 100
              and row["energy_kwh_head_day"] >= 0)
    days_ok = len(days) > 0 and not days["day"].duplicated().any()
    return dg.AssetCheckResult(check_name=RUN_CHECK.name, passed=bool(kpi_ok and days_ok),
                               metadata={"day_records": len(days), "comfort_pct": round(float(row["comfort_pct"]), 2)})


@dg.asset(**_OPTS, partitions_def=site_partitions, kinds={"pandas", "parquet"}, check_specs=[SITE_CHECK],
          description="The weather chain (read, clean, sync, 5 min, daily, CCLL) of one study site.")
def site_weather(context: dg.AssetExecutionContext, twin: TwinResource) -> dg.MaterializeResult:
    site = context.partition_key
    reg = registered_site(twin, site)
    s = twin.settings()
    p = wp.ChainParams(site=Site(name=site, lat_deg=reg["lat_deg"], lon_deg=reg["lon_deg"],
                                 altitude_m=reg["altitude_m"], timezone=reg["timezone"]),
                       format=reg["format"], max_interp_gap_h=s.weather.max_interp_gap_h)
    start, end = (s.weather.start, s.weather.end) if site == "default" else (None, None)
    out = wp.chain([Path(x) for x in json.loads(reg["paths_json"])], p, s.ccll.n_contexts, s.ccll.features,
                   s.ccll.seed, start=start, end=end)
    d = site_dir(twin, site)
    d.mkdir(parents=True, exist_ok=True)
    w5 = out["weather_5min"][[c for c in W5_COLUMNS if c in out["weather_5min"].columns]]
    for name, df in (("weather_5min", w5), ("weather_daily", out["weather_daily"]),
                     ("ccll_daily", out["ccll_daily"].drop(columns=["vector_json"], errors="ignore"))):
        df.to_parquet(d / f"{name}.parquet", index=False)
    return dg.MaterializeResult(check_results=[site_check(w5, out["weather_daily"])], metadata={
        "dagster/row_count": len(w5), "days": len(out["weather_daily"]),
        "first_utc": str(w5["time_utc"].iloc[0]), "last_utc": str(w5["time_utc"].iloc[-1]),
        "path": dg.MetadataValue.path(str(d))})


@dg.asset(**_OPTS, partitions_def=study_partitions, kinds={"pandas", "parquet"}, check_specs=[RUN_CHECK],
          deps=[dg.AssetDep(site_weather, partition_mapping=_SITE_OF_RUN), "barn_spec"],
          description="One scenario run of a study on its site's weather: KPI row, day and step records.")
def scenario_run(context: dg.AssetExecutionContext, twin: TwinResource) -> dg.MaterializeResult:
    keys = context.partition_key.keys_by_dimension
    site, run = keys["site"], RunKey.parse(keys["run"])
    d = site_dir(twin, site)
    w5 = pd.read_parquet(d / "weather_5min.parquet")
    ccll = pd.read_parquet(d / "ccll_daily.parquet")
    s = twin.settings()
    base = episode_config(s)
    cfg = run.config(base)
    if (why := qlpv_barn_warning(s, cfg)) is not None:
        context.log.warning(why)
    ref = segments.read_or_write_reference(studies_root(twin), reference_key(cfg), code_version(),
                                           lambda: reference_for(cfg))
    rec = run_scenario(w5, ccll, run, base, sarg_ref=ref, spec=barn_spec(s))
    row = {**rec.row, "seed": run.seed, "start_date": run.start, "run_days": run.days, "warmup_days": run.warmup,
           "herd": run.herd, "config_hash": run_config_hash(s, cfg, d), "code_version": code_version(),
           "barn_sha256": content_sha256(barn_path(s))}
    path = segments.write_run(studies_root(twin) / "runs", site, run.key, row, rec.days, rec.steps)
    context.log.info(f"{site} {run.key}: comfort {row['comfort_pct']:.1f} %, "
                     f"{row['energy_kwh_head_day']:.3f} kWh/head-d, {row['wall_s']:.0f} s")
    return dg.MaterializeResult(check_results=[run_check(row, rec.days)], metadata={
        "dagster/row_count": len(rec.steps), "comfort_pct": round(float(row["comfort_pct"]), 2),
        "energy_kwh_head_day": round(float(row["energy_kwh_head_day"]), 4),
        "wall_s": round(float(row["wall_s"]), 1), "path": dg.MetadataValue.path(str(path))})


def sweep_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The study table in the KStore's sweep_result columns; every other KPI goes to extras_json."""
    cols = set(table_columns("sweep_result"))
    main = [c for c in table.columns if c in cols]
    extra = [c for c in table.columns if c not in cols]
    out = table[main].rename(columns={"run_days": "n_days"}).copy() if "run_days" in main else table[main].copy()
    out["extras_json"] = [json.dumps({k: (None if pd.isna(v) else v) for k, v in r.items()}, default=str)
                          for r in table[extra].to_dict("records")]
    return out.assign(created_at=datetime.now(UTC))


@dg.asset(**_OPTS, pool=KSTORE_POOL, kinds={"duckdb", "matplotlib"}, deps=[scenario_run],
          description="Every completed scenario run of every site, read through DuckDB: KStore table "
                      "sweep_result (one row per site x run) and the sweep summary figure.")
def sweep_result(context: dg.AssetExecutionContext, twin: TwinResource) -> dg.MaterializeResult:
    rows = segments.read_rows(studies_root(twin) / "runs")
    if rows.empty:
        raise ValueError("sweep_result: no completed scenario_run segment yet (barntwin sweep runs them)")
    table = study_table(rows, keep_run_columns=True)
    # matplotlib (~27 MB) is imported by the runs that draw only
    from models.evaluation.figures import sweep_summary

    fig = sweep_summary(table, studies_root(twin) / "sweep_summary.png")
    s = twin.settings()
    with twin.kstore().writer() as con:
        replace_table(con, "sweep_result", sweep_rows(table))
        record_lineage(con, "sweep_result", context.run.run_id, s.config_hash(),
                       inputs={"runs": len(table)}, row_count=len(table), details={"figure": str(fig)})
    return dg.MaterializeResult(metadata={
        "dagster/row_count": len(table), "sites": table["site"].nunique(), "scenarios": table["scenario"].nunique(),
        "seeds": table["seed"].nunique(), "figure": dg.MetadataValue.path(str(fig))})


@dg.asset_check(asset=sweep_result, blocking=True,
                description="The KStore table sweep_result holds one row per site and run, every run "
                            "with a positive horizon, comfort and safety within 0..100 % and energy "
                            "not negative.")
def sweep_result_one_row_per_run(twin: TwinResource) -> dg.AssetCheckResult:
    df = twin.kstore().read_df("SELECT site, run, n_days, comfort_pct, safety_pct, energy_kwh_head_day "
                               "FROM sweep_result")
    dup = int(df.duplicated(["site", "run"]).sum())
    bad = int(((df["n_days"] < 1) | ~df["comfort_pct"].between(0, 100) | ~df["safety_pct"].between(0, 100)
               | (df["energy_kwh_head_day"] < 0)).sum())
    return dg.AssetCheckResult(passed=len(df) > 0 and dup == 0 and bad == 0,
                               metadata={"rows": len(df), "duplicate_runs": dup, "rows_out_of_range": bad})


STUDY_CHECKS = [sweep_result_one_row_per_run]
