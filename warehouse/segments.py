"""Parquet segments of study runs: one folder per (site, run) partition, read back through DuckDB.

Layout (Hive style, so DuckDB sees ``site`` and ``run`` as columns)::

    <root>/site=<site>/run=<run key>/{steps,days,row}.parquet

Each file is written to a temporary name and renamed into place; ``row.parquet`` is written last,
so a run is complete exactly when its row exists. Workers on other machines write their own
folders on a shared or object-store path; one process aggregates them.
"""

from __future__ import annotations

import os
from pathlib import Path

import duckdb
import pandas as pd

PARTS = ("steps", "days", "row")


def run_dir(root: Path, site: str, run: str) -> Path:
    """The folder of one run's segments."""
    return Path(root) / f"site={site}" / f"run={run}"


def _atomic_parquet(df: pd.DataFrame, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    df.to_parquet(tmp, index=False, compression="zstd")
    os.replace(tmp, path)


def write_run(root: Path, site: str, run: str, row: dict, days: pd.DataFrame, steps: pd.DataFrame) -> Path:
    """Write one run's steps, days and KPI row (row last); returns the folder."""
    d = run_dir(root, site, run)
    d.mkdir(parents=True, exist_ok=True)
    _atomic_parquet(steps.reset_index(drop=True), d / "steps.parquet")
    _atomic_parquet(days.reset_index(drop=True), d / "days.parquet")
    _atomic_parquet(pd.DataFrame([row]), d / "row.parquet")
    return d


def reference_path(root: Path, key: str, version: str) -> Path:
    """The study's shared SARG reference of a reference key (models.evaluation.runs.reference_key)
    under a code version."""
    return Path(root) / "sarg" / f"{version}-{key}.parquet"


def read_or_write_reference(root: Path, key: str, version: str, build) -> pd.DataFrame:
    """The shared SARG reference of ``key``: read when a run of the study wrote it, else
    ``build()`` and written (atomically: a run beside it reads a whole file or none)."""
    path = reference_path(root, key, version)
    if path.exists():
        return pd.read_parquet(path)
    ref = build()
    path.parent.mkdir(parents=True, exist_ok=True)
    _atomic_parquet(ref.reset_index(drop=True), path)
    return ref


def is_complete(root: Path, site: str, run: str) -> bool:
    """True when the run's row segment exists."""
    return (run_dir(root, site, run) / "row.parquet").exists()


def read_rows(root: Path, sites: list[str] | None = None, runs: list[str] | None = None) -> pd.DataFrame:
    """The KPI rows of every complete run under root (columns ``site`` and ``run`` added),
    optionally only those of the given sites and run keys; empty frame when there is none."""
    pattern = str(Path(root) / "site=*" / "run=*" / "row.parquet")
    if not any(Path(root).glob("site=*/run=*/row.parquet")):
        return pd.DataFrame()
    where, params = [], []
    if sites is not None:
        where.append(f"site IN ({', '.join('?' * len(sites))})")
        params += list(sites)
    if runs is not None:
        where.append(f"run IN ({', '.join('?' * len(runs))})")
        params += list(runs)
    sql = (f"SELECT * FROM read_parquet(?, hive_partitioning = true, union_by_name = true)"
           f"{' WHERE ' + ' AND '.join(where) if where else ''} ORDER BY site, run")
    con = duckdb.connect()
    try:
        return con.execute(sql, [pattern, *params]).df()
    finally:
        con.close()


def read_part(root: Path, site: str, run: str, part: str, columns: list[str] | None = None) -> pd.DataFrame:
    """One segment (steps, days or row) of one run, optionally only some columns."""
    if part not in PARTS:
        raise ValueError(f"segment part must be one of {PARTS}, got {part!r}")
    path = run_dir(root, site, run) / f"{part}.parquet"
    if not path.exists():
        raise FileNotFoundError(f"no {part} segment for site {site!r}, run {run!r} ({path})")
    cols = ", ".join(f'"{c}"' for c in columns) if columns else "*"
    con = duckdb.connect()
    try:
        return con.execute(f"SELECT {cols} FROM read_parquet(?)", [str(path)]).df()
    finally:
        con.close()


def read_results(root: Path, site: str, runs: list[tuple[str, str]], steps_for: set[str]) -> dict:
    """{scenario: (steps, days)} of the (scenario, run key) pairs of one site; the step records
    only for the scenarios in ``steps_for`` (an empty frame for the others)."""
    return {sc: (read_part(root, site, key, "steps") if sc in steps_for else pd.DataFrame(),
                 read_part(root, site, key, "days")) for sc, key in runs}
