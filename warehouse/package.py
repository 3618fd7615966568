"""SETD-KStore package format: one zip file holding Parquet tables and JSON documents + a manifest.

The manifest (``manifest.json``) states the package schema version, the creation time, the
producing lineage, and the sha256 and size of every part. :func:`read_package` verifies all of it
before returning anything: a corrupted, truncated, tampered, incomplete or newer-schema package is
refused with :class:`PackageError`, never half-loaded. Nothing in a package executes on load
(Parquet and JSON only; no pickle).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import zipfile
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

PACKAGE_SCHEMA_VERSION = 1
MANIFEST = "manifest.json"
FORMAT = "barntwin-setd"


class PackageError(ValueError):
    """A package cannot be loaded; the message names the file and the failing part."""


@dataclass(frozen=True)
class Package:
    """A verified package: its tables (DataFrames), documents (plain data) and manifest."""

    tables: dict[str, pd.DataFrame]
    docs: dict[str, object]
    manifest: dict
    path: Path
    sha256: str


def _sha(b: bytes) -> str:
    return hashlib.sha256(b).hexdigest()


def write_package(path: Path | str, tables: dict[str, pd.DataFrame], docs: dict[str, object],
                  lineage: dict | None = None) -> dict:
    """Write the package atomically; returns the manifest (with the file's own sha256 added)."""
    path = Path(path)
    parts: dict[str, bytes] = {}
    for name, df in sorted(tables.items()):
        buf = io.BytesIO()
        pq.write_table(pa.Table.from_pandas(df, preserve_index=False), buf, compression="zstd")
        parts[f"tables/{name}.parquet"] = buf.getvalue()
    for name, obj in sorted(docs.items()):
        parts[f"docs/{name}.json"] = json.dumps(obj, sort_keys=True, indent=1, default=str).encode()
    manifest = {
        "format": FORMAT,
        "schema_version": PACKAGE_SCHEMA_VERSION,
        "created_at": datetime.now(UTC).isoformat(),
        "lineage": lineage or {},
        "parts": {k: {"sha256": _sha(v), "bytes": len(v)} for k, v in parts.items()},
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as z:
        z.writestr(MANIFEST, json.dumps(manifest, sort_keys=True, indent=1))
        for k, v in parts.items():
            z.writestr(k, v)
    os.replace(tmp, path)
    return {**manifest, "package_sha256": _sha(path.read_bytes()), "package_bytes": path.stat().st_size}


def read_package(path: Path | str) -> Package:
    """Verify and load a package, or raise :class:`PackageError` naming what is wrong."""
    path = Path(path)
    try:
        blob = path.read_bytes()
    except OSError as e:
        raise PackageError(f"{path}: cannot read package ({e.strerror})") from None
    try:
        z = zipfile.ZipFile(io.BytesIO(blob))
        names = set(z.namelist())
    except zipfile.BadZipFile as e:
        raise PackageError(f"{path}: not a barn-twin package or truncated ({e})") from None
    if MANIFEST not in names:
        raise PackageError(f"{path}: no {MANIFEST}; not a barn-twin package")
    try:
        manifest = json.loads(z.read(MANIFEST))
    except (zipfile.BadZipFile, ValueError, OSError) as e:
        raise PackageError(f"{path}: {MANIFEST} unreadable ({e})") from None
    if manifest.get("format") != FORMAT:
        raise PackageError(f"{path}: format {manifest.get('format')!r} is not {FORMAT!r}")
    version = manifest.get("schema_version")
    if not isinstance(version, int) or version > PACKAGE_SCHEMA_VERSION:
        raise PackageError(
            f"{path}: package schema version {version!r} is newer than this code's "
            f"{PACKAGE_SCHEMA_VERSION}; upgrade barn-twin to load it"
        )
    declared = manifest.get("parts", {})
    extra = names - set(declared) - {MANIFEST}
    missing = set(declared) - names
    if extra or missing:
        raise PackageError(f"{path}: parts do not match the manifest (missing {sorted(missing)}, extra {sorted(extra)})")
    raw: dict[str, bytes] = {}
    for name, spec in declared.items():
        try:
            data = z.read(name)
        except (zipfile.BadZipFile, OSError, EOFError) as e:
            raise PackageError(f"{path}: part {name} is corrupted ({e})") from None
        if len(data) != spec["bytes"] or _sha(data) != spec["sha256"]:
            raise PackageError(f"{path}: part {name} fails its sha256 check (tampered or corrupted)")
        raw[name] = data
    tables, docs = {}, {}
    for name, data in raw.items():
        stem = name.split("/", 1)[1].rsplit(".", 1)[0]
        if name.startswith("tables/"):
            tables[stem] = pq.read_table(io.BytesIO(data)).to_pandas()
        else:
            docs[stem] = json.loads(data)
    return Package(tables, docs, manifest, path, _sha(blob))
