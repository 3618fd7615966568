"""SETD package format: round trip, and refusal of corrupted, truncated, tampered or newer packages."""

import json
import zipfile

import pandas as pd
import pytest

from warehouse.package import (
    MANIFEST,
    PACKAGE_SCHEMA_VERSION,
    PackageError,
    read_package,
    write_package,
)


@pytest.fixture
def pkg(tmp_path):
    p = tmp_path / "p.setd"
    tables = {"policy": pd.DataFrame({"context_id": ["C00", "C01"], "vent_bias": [0.1, -0.2]})}
    docs = {"ccll_model": {"features": ["tmean_c"], "centroids": [[1.0], [2.0]]}}
    write_package(p, tables, docs, lineage={"run_id": "r1"})
    return p, tables, docs


def test_round_trip(pkg):
    p, tables, docs = pkg
    out = read_package(p)
    pd.testing.assert_frame_equal(out.tables["policy"], tables["policy"])
    assert out.docs == docs and out.manifest["lineage"] == {"run_id": "r1"}


def test_flipped_byte_refused(pkg):
    p, *_ = pkg
    b = bytearray(p.read_bytes())
    i = b.find(b"C01")
    b[i] ^= 0xFF
    p.write_bytes(bytes(b))
    with pytest.raises(PackageError):
        read_package(p)


def test_truncated_refused(pkg):
    p, *_ = pkg
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    with pytest.raises(PackageError, match="truncated|corrupted"):
        read_package(p)


def _rewrite(p, change):
    with zipfile.ZipFile(p) as z:
        parts = {n: z.read(n) for n in z.namelist()}
    change(parts)
    with zipfile.ZipFile(p, "w") as z:
        for n, v in parts.items():
            z.writestr(n, v)


def test_tampered_part_refused(pkg):
    p, *_ = pkg
    _rewrite(p, lambda parts: parts.__setitem__("docs/ccll_model.json", b'{"features": ["evil"]}'))
    with pytest.raises(PackageError, match="docs/ccll_model.json fails its sha256"):
        read_package(p)


def test_extra_part_refused(pkg):
    p, *_ = pkg
    _rewrite(p, lambda parts: parts.__setitem__("docs/extra.json", b"{}"))
    with pytest.raises(PackageError, match="extra"):
        read_package(p)


def test_newer_schema_refused(pkg):
    p, *_ = pkg

    def bump(parts):
        m = json.loads(parts[MANIFEST])
        m["schema_version"] = PACKAGE_SCHEMA_VERSION + 1
        parts[MANIFEST] = json.dumps(m).encode()

    _rewrite(p, bump)
    with pytest.raises(PackageError, match="newer"):
        read_package(p)


def test_not_a_package(tmp_path):
    f = tmp_path / "x.setd"
    f.write_text("hello")
    with pytest.raises(PackageError, match="not a barn-twin package"):
        read_package(f)


def test_partitioned_artefact_keeps_row_order(tmp_path):
    """Regression: threaded dataset writes shuffled 5-min rows inside a year partition."""
    import numpy as np

    from warehouse.artefacts import read_parquet, write_partitioned

    t = pd.date_range("2015-01-01", "2017-12-31 23:55", freq="5min", tz="UTC")
    df = pd.DataFrame({"time_utc": t, "x": np.arange(len(t), dtype=float)})
    df["year"] = df["time_utc"].dt.year.astype("int32")
    back = read_parquet(write_partitioned(df, tmp_path / "w5", by="year"))
    assert back["time_utc"].is_monotonic_increasing and len(back) == len(df)
    assert (back["x"].to_numpy() == df["x"].to_numpy()).all()
