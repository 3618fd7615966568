"""Evaluation asset: B0-B3 and the B3 ablations on identical weather, with the report and figures."""

import base64
import json
from datetime import UTC, datetime

import dagster as dg
import pandas as pd

from assets._common import KSTORE_POOL, md_table
from assets.studies import scenario_run, studies_root
from models.evaluation.figures import make_figures
from models.evaluation.report import write_report
from models.evaluation.scenarios import parse_scenarios
from models.evaluation.study import evaluation_runs, study_table
from pipelines.resources import TwinResource
from pipelines.settings import episode_config
from warehouse import segments
from warehouse.kstore import append_rows
from warehouse.lineage import record_lineage
from warehouse.schema import table_columns


def kstore_rows(table: pd.DataFrame, run_id: str, n_days: int) -> pd.DataFrame:
    """The evaluation table in the KStore's columns; everything else goes to ``extras_json``."""
    cols = set(table_columns("evaluation"))
    main = [c for c in table.columns if c in cols]
    extra = [c for c in table.columns if c not in cols]
    out = table[main].copy()
    out["extras_json"] = [json.dumps({k: (None if pd.isna(v) else v) for k, v in r.items()}, default=str)
                          for r in table[extra].to_dict("records")]
    return out.assign(run_id=run_id, created_at=datetime.now(UTC), n_days=n_days)


def _img(path) -> str:
    return f"![{path.stem}](data:image/png;base64,{base64.b64encode(path.read_bytes()).decode()})"


@dg.asset(group_name="evaluation", pool=KSTORE_POOL, kinds={"matplotlib", "duckdb"},
          deps=[scenario_run])
def evaluation(context: dg.AssetExecutionContext, twin: TwinResource, weather_daily: pd.DataFrame,
               ccll_daily: pd.DataFrame, sarg_reference: pd.DataFrame) -> dg.Output[pd.DataFrame]:
    """Every scenario over the episode horizon (the default site's scenario_run partitions):
    comfort, violations, growth, energy, feed, switching; report and figures."""
    s = twin.settings()
    base = episode_config(s)
    names = parse_scenarios(s.evaluation.scenarios)
    runs = evaluation_runs(base, names)
    rows = segments.read_rows(studies_root(twin) / "runs", sites=["default"], runs=[r.key for r in runs])
    try:
        table = study_table(rows, runs)
    except ValueError as e:
        raise ValueError(f"evaluation: {e}; materialise scenario_run for site 'default' first "
                         f"(barntwin run does)") from None
    focus = s.evaluation.focus
    results = segments.read_results(studies_root(twin) / "runs", "default", [(r.scenario, r.key) for r in runs],
                                    {focus, "B0"})
    out_dir = s.artefact_root() / "evaluation"
    figures = make_figures(results, table, sarg_reference, out_dir / "figures", weather_daily=weather_daily,
                           ccll_daily=ccll_daily, focus=focus, n_head=base.n_head)
    report = write_report(table, figures, out_dir, focus=focus,
                          main_heading=f"Scenarios ({base.n_days} days from {base.start_date})")
    table.to_csv(out_dir / "evaluation.csv", index=False)
    with twin.kstore().writer() as con:
        append_rows(con, "evaluation", kstore_rows(table, context.run.run_id, base.n_days))
        record_lineage(con, "evaluation", context.run.run_id, s.config_hash(),
                       inputs={"scenarios": names, "n_days": base.n_days, "runs": [r.key for r in runs]},
                       row_count=len(table), details={"report": str(report)})
    key = [f for f in ("comfort_tracking", "switching_events", "growth_trajectory") if f in figures]
    return dg.Output(table, metadata={
        "scenarios": len(table),
        "report": dg.MetadataValue.path(str(report)),
        "table": md_table(table[[c for c in ("scenario", "comfort_pct", "violation_kh", "growth_accuracy_pct",
                                             "energy_kwh_head_day", "n_changes", "n_reversals", "safety_pct")
                                 if c in table.columns]], max_rows=20),
        "figures": dg.MetadataValue.md("\n\n".join(_img(figures[k]) for k in key)),
    })
