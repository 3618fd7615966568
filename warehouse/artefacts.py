"""File formats of the intermediate artefacts between assets: Parquet for tables, JSON for plain
data, and the manifest beside each artefact (who wrote it, its sha256, its blocking checks).

Nothing here writes or loads a pickle. Writes go to a temporary name and are renamed into place,
so a failed write never leaves a half-written artefact behind the name of a good one. An artefact
whose blocking check fails is moved to quarantine, so no later step reads it.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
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


# ---- manifests: what each stored artefact is, who wrote it, and whether its checks passed ---------

MANIFEST_SUFFIX = ".manifest.json"


class ArtefactRefused(RuntimeError):
    """A stored artefact may not be read: it failed a blocking check (and was quarantined), its
    blocking checks have not passed, or its bytes differ from its manifest."""


def artefact_stem(root: Path, key_path: list[str] | tuple[str, ...]) -> Path:
    """Where an asset's artefact lives under an artefact root: ``<root>/<key parts joined by __>``."""
    return root / "__".join(key_path)


def manifest_path(stem: Path) -> Path:
    """``<stem>.manifest.json`` beside the artefact ``stem`` (.parquet, .json or a folder)."""
    return stem.with_name(stem.name + MANIFEST_SUFFIX)


def stored_path(stem: Path) -> Path | None:
    """The stored file or folder of ``stem`` (Parquet file, partitioned folder or JSON), or None."""
    for cand in (stem.with_suffix(".parquet"), stem, stem.with_suffix(".json")):
        if cand.exists() and not cand.name.endswith(MANIFEST_SUFFIX):
            return cand
    return None


def content_sha256(path: Path) -> str:
    """sha256 of a file, or of a folder's files (relative names and bytes, in name order)."""
    h = hashlib.sha256()
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for f in files:
        if path.is_dir():
            h.update(str(f.relative_to(path)).encode())
        with open(f, "rb") as fh:
            for chunk in iter(lambda: fh.read(1 << 20), b""):
                h.update(chunk)
    return h.hexdigest()


@contextmanager
def _locked(stem: Path) -> Iterator[None]:
    """Serialise read-modify-write of one manifest (checks of one asset may run side by side)."""
    stem.parent.mkdir(parents=True, exist_ok=True)
    with open(stem.with_name(stem.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


def read_manifest(stem: Path) -> dict | None:
    p = manifest_path(stem)
    return read_json(p) if p.exists() else None


def write_manifest(stem: Path, stored: Path, asset: str, run_id: str, blocking_checks: list[str]) -> dict:
    """Describe a freshly written artefact; its ``blocking_checks`` must pass before a later
    step reads it."""
    man = {"asset": asset, "run_id": run_id, "path": stored.name, "sha256": content_sha256(stored),
           "written_at": datetime.now(UTC).isoformat(), "status": "written",
           "blocking_checks": sorted(blocking_checks), "checks": {}}
    with _locked(stem):
        write_json(man, manifest_path(stem))
    return man


def record_check(stem: Path, check: str, passed: bool, run_id: str, metadata: dict | None = None) -> dict:
    """Record one check's outcome in the artefact's manifest; a failure moves the artefact into
    ``<root>/quarantine/<asset>-<run id>/`` and leaves a manifest saying so at its place."""
    with _locked(stem):
        man = read_manifest(stem)
        if man is None or man.get("status") == "quarantined":
            return man or {}
        man["checks"][check] = {"passed": bool(passed), "run_id": run_id,
                                "metadata": metadata or {}, "at": datetime.now(UTC).isoformat()}
        if passed:
            write_json(man, manifest_path(stem))
            return man
        return _quarantine(stem, man, f"check {check} failed in run {run_id}")


def _quarantine(stem: Path, man: dict, reason: str) -> dict:
    dest = stem.parent / "quarantine" / f"{stem.name}-{man['run_id']}"
    dest.mkdir(parents=True, exist_ok=True)
    stored = stored_path(stem)
    if stored is not None:
        os.replace(stored, dest / stored.name)
    write_json({**man, "status": "quarantined"}, dest / (stem.name + MANIFEST_SUFFIX))
    tomb = {**man, "status": "quarantined", "reason": reason, "quarantined_to": str(dest)}
    write_json(tomb, manifest_path(stem))
    return tomb


def admit(stem: Path, run_id: str, may_read_unchecked: bool = False) -> tuple[Path, dict]:
    """The stored path and manifest of an artefact a step of run ``run_id`` may read;
    ArtefactRefused otherwise: quarantined, content changed since it was written, or blocking
    checks not all passed, unless the reader is in the run that wrote it (Dagster runs a blocking
    check before any step downstream of it) or is one of its checks (``may_read_unchecked``)."""
    man = read_manifest(stem)
    if man is None:
        raise FileNotFoundError(f"no stored value under {stem} (no manifest); materialise it first")
    name = man.get("asset", stem.name)
    if man.get("status") == "quarantined":
        raise ArtefactRefused(f"artefact {name} of run {man['run_id']} was quarantined ({man['reason']}; "
                              f"kept in {man['quarantined_to']}); materialise {name} again")
    failed = sorted(c for c, r in man["checks"].items() if not r["passed"])
    pending = sorted(c for c in man["blocking_checks"] if not man["checks"].get(c, {}).get("passed"))
    if failed or (pending and man["run_id"] != run_id and not may_read_unchecked):
        raise ArtefactRefused(f"artefact {name} of run {man['run_id']}: blocking checks {failed or pending} "
                              f"{'failed' if failed else 'have not passed'}; materialise {name} with its checks")
    stored = stem.parent / man["path"]
    if not stored.exists() or content_sha256(stored) != man["sha256"]:
        raise ArtefactRefused(f"artefact {name} under {stored} differs from its manifest (written by run "
                              f"{man['run_id']}); materialise {name} again")
    return stored, man
