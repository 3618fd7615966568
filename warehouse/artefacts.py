"""File formats of the intermediate artefacts between assets: Parquet for tables, JSON for plain data.

Nothing here writes or loads a pickle. Writes go to a temporary name and are renamed into place,
so a failed write never leaves a half-written artefact behind the name of a good one.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq


def write_parquet(df: pd.DataFrame, path: Path) -> Path:
    """One Parquet file (zstd), written atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False), tmp, compression="zstd")
    os.replace(tmp, path)
    return path


def write_partitioned(df: pd.DataFrame, folder: Path, by: str) -> Path:
    """A Hive-partitioned Parquet dataset (``folder/by=value/part-0.parquet``), swapped in whole."""
    tmp = folder.with_name(folder.name + f".tmp{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    ds.write_dataset(
        pa.Table.from_pandas(df, preserve_index=False),
        tmp,
        format="parquet",
        partitioning=ds.partitioning(pa.schema([(by, pa.int32())]), flavor="hive"),
        basename_template="part-{i}.parquet",
        file_options=ds.ParquetFileFormat().make_write_options(compression="zstd"),
        preserve_order=True,  # threaded writes otherwise shuffle row batches within a partition
    )
    old = folder.with_name(folder.name + f".old{os.getpid()}")
    if folder.exists():
        os.replace(folder, old)
    os.replace(tmp, folder)
    if old.exists():
        shutil.rmtree(old)
    return folder


def read_parquet(path: Path) -> pd.DataFrame:
    """A Parquet file or Hive-partitioned dataset as a DataFrame (partition column restored)."""
    if path.is_dir():
        # fragments in path order (year=2015 < year=2016 ...), rows in file order
        dataset = ds.dataset(path, format="parquet", partitioning="hive")
        frags = sorted(dataset.get_fragments(), key=lambda f: f.path)
        tables = [f.to_table(schema=dataset.schema, use_threads=False) for f in frags]
        return pa.concat_tables(tables).to_pandas()
    return pq.read_table(path).to_pandas()


def write_json(obj: Any, path: Path) -> Path:
    """Plain data as pretty JSON, atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1, sort_keys=True, default=str), encoding="utf-8")
    os.replace(tmp, path)
    return path


def read_json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))
