"""Small helpers the thin assets share: lineage-recording KStore writes and metadata tables."""


import dagster as dg
import pandas as pd

from warehouse.artefacts import artefact_stem, record_check
from warehouse.kstore import replace_table
from warehouse.lineage import record_lineage

GROUP_WEATHER = "weather"
GROUP_CCLL = "ccll"
KSTORE_POOL = "kstore_writer"  # dagster.yaml limits every pool to 1: one KStore writer at a time


def store_table(context, twin, table: str, df: pd.DataFrame, inputs, details=None) -> None:
    """Replace a KStore table by ``df`` and append its lineage row, in one write window."""
    settings = twin.settings()
    with twin.kstore().writer() as con:
        replace_table(con, table, df)
        record_lineage(
            con,
            asset=context.asset_key.to_user_string(),
            run_id=context.run.run_id,
            config_hash=settings.config_hash(),
            inputs=inputs,
            row_count=len(df),
            details=details,
        )


def log_lineage(context, twin, inputs, row_count: int, details=None) -> None:
    """Record one lineage row for an asset that stores its value outside the KStore."""
    with twin.kstore().writer() as con:
        record_lineage(con, asset=context.asset_key.to_user_string(), run_id=context.run.run_id,
                       config_hash=twin.settings().config_hash(), inputs=inputs,
                       row_count=row_count, details=details)


def gate(context: dg.AssetCheckExecutionContext, twin, result: dg.AssetCheckResult) -> dg.AssetCheckResult:
    """Record a blocking check's result in the manifest of the artefact it checked and return it;
    a failure quarantines the artefact, so no later run reads it (warehouse.artefacts)."""
    spec = context.check_specs[0] if len(context.check_specs) == 1 else None
    key = result.asset_key or spec.asset_key
    name = result.check_name or spec.name
    plain = {k: getattr(v, "value", v) for k, v in (result.metadata or {}).items()}
    record_check(artefact_stem(twin.settings().artefact_root(), key.path), name, result.passed,
                 context.run.run_id, metadata=plain)
    return result


def md_table(df: pd.DataFrame, max_rows: int = 20) -> dg.MetadataValue:
    """A DataFrame preview as Markdown metadata for the Dagster UI."""
    return dg.MetadataValue.md(df.head(max_rows).to_markdown(index=False))
