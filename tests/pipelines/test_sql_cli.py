"""`barntwin sql` probed as a hostile but ordinary user would: nothing it runs may write the
KStore or read outside it, its results are bounded, and every refusal is one clear line."""

import hashlib
import os
import resource
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from warehouse.kstore import KStore, replace_table

REPO = Path(__file__).resolve().parents[2]
N_DAYS = 5


def _cli(*args, limit_as_bytes: int | None = None, timeout=300) -> subprocess.CompletedProcess:
    def _limit():
        if limit_as_bytes is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit_as_bytes, limit_as_bytes))

    return subprocess.run([sys.executable, "-m", "pipelines.cli", *args], capture_output=True, text=True,
                          cwd=REPO, env={**os.environ, "COLUMNS": "200"}, timeout=timeout,
                          preexec_fn=_limit, check=False)


def _digest(ks: KStore) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in (ks.path, ks.snapshot_path)}


@pytest.fixture
def kstore(tmp_path) -> KStore:
    ks = KStore(tmp_path / "k.duckdb")
    daily = pd.DataFrame({"date": pd.date_range("2020-01-01", periods=N_DAYS, freq="D").date,
                          "tmean_c": [float(i) for i in range(N_DAYS)]})
    with ks.writer() as con:
        replace_table(con, "weather_daily", daily)
    return ks


def _count(ks: KStore) -> list[str]:
    out = _cli("sql", "--kstore", str(ks.path), "--csv", "SELECT count(*) AS n FROM weather_daily")
    assert out.returncode == 0, out.stderr
    return out.stdout.split()


@pytest.mark.parametrize("target", ["live", "snapshot"])
def test_explain_analyze_copy_onto_the_kstore_is_refused(kstore, target):
    before = _digest(kstore)
    path = kstore.path if target == "live" else kstore.snapshot_path
    out = _cli("sql", "--kstore", str(kstore.path),
               f"EXPLAIN ANALYZE COPY (SELECT 'x' AS x) TO '{path}' (FORMAT csv)")
    assert out.returncode == 3, (out.stdout, out.stderr)
    assert "refused" in out.stderr and "EXPLAIN ANALYZE" in out.stderr
    assert len(out.stderr.strip().splitlines()) <= 2 and "Traceback" not in out.stderr
    assert _digest(kstore) == before
    assert _count(kstore) == ["n", str(N_DAYS)]


@pytest.mark.parametrize("query", [
    "SELECT * FROM read_csv('/etc/passwd')",
    "SELECT * FROM read_text('/etc/passwd')",
    "SELECT * FROM read_blob('/etc/passwd')",
    "SELECT * FROM glob('/root/*')",
    "SELECT * FROM glob('/etc/*')",
])
def test_reading_files_outside_the_kstore_is_refused(kstore, query):
    before = _digest(kstore)
    out = _cli("sql", "--kstore", str(kstore.path), "--csv", query)
    assert out.returncode == 3, (out.stdout, out.stderr)
    assert "refused" in out.stderr and "root:" not in out.stdout and "/etc/" not in out.stdout
    assert _digest(kstore) == before


def test_dml_inside_a_cte_is_refused_by_the_check(kstore):
    before = _digest(kstore)
    out = _cli("sql", "--kstore", str(kstore.path),
               "WITH x AS (DELETE FROM weather_daily RETURNING *) SELECT count(*) FROM x")
    assert out.returncode == 3, (out.stdout, out.stderr)
    assert "refused" in out.stderr and "DELETE" in out.stderr
    assert _digest(kstore) == before
    assert _count(kstore) == ["n", str(N_DAYS)]


def test_plain_explain_of_a_select_is_allowed(kstore):
    out = _cli("sql", "--kstore", str(kstore.path), "--csv", "EXPLAIN SELECT * FROM weather_daily")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("explain_key,explain_value") and "weather_daily" in out.stdout


def test_huge_result_is_bounded_under_a_memory_rlimit(kstore):
    """30 million rows under a 4 GiB address-space limit: the row limit stops it with a clear
    message after the first 200 rows are shown (materialised, the result took 9.8 GB). The limit
    leaves room for DuckDB's default 2 GB memory limit beside the interpreter (about 0.8 GB) and
    the threads' malloc arenas: at 2 GiB DuckDB itself ran out of address space now and then."""
    before = _digest(kstore)
    out = _cli("sql", "--kstore", str(kstore.path), "SELECT * FROM range(30000000)",
               limit_as_bytes=4 * 2**30)
    assert out.returncode == 3, (out.returncode, out.stderr[-2000:])
    assert "more than 1,000,000 rows" in out.stderr and "--max-rows" in out.stderr
    assert "Traceback" not in out.stderr and "MemoryError" not in out.stderr
    assert "│ 199 " in out.stdout and "999,800 more rows" in out.stdout
    assert _digest(kstore) == before


def test_max_rows_flag_stops_the_csv_at_the_limit(kstore):
    out = _cli("sql", "--kstore", str(kstore.path), "--csv", "--max-rows", "3", "SELECT * FROM range(10)")
    assert out.returncode == 3
    assert out.stdout.split() == ["range", "0", "1", "2"]
    assert "more than 3 rows" in out.stderr


def test_memory_limit_flag_refuses_a_query_that_needs_more(kstore):
    q = "SELECT len(list(range)) AS n FROM range(30000000)"   # one 240 MB list: cannot spill
    small = _cli("sql", "--kstore", str(kstore.path), "--csv", "--memory-limit", "50MB", q)
    assert small.returncode == 3, small.stderr
    assert "memory limit 50MB" in small.stderr and "--memory-limit" in small.stderr
    default = _cli("sql", "--kstore", str(kstore.path), "--csv", q)
    assert default.returncode == 0, default.stderr
    assert default.stdout.split() == ["n", "30000000"]


def test_configuration_cannot_be_unlocked_from_sql(kstore):
    for q in ("SET enable_external_access = true", "PRAGMA memory_limit='100GB'",
              "SELECT 1; SET memory_limit = '100GB'"):
        out = _cli("sql", "--kstore", str(kstore.path), q)
        assert out.returncode == 3, (q, out.stderr)


def test_sql_errors_are_short_and_rc_2(kstore, tmp_path):
    bad = _cli("sql", "--kstore", str(kstore.path), "SELECT * FROM no_such_table")
    assert bad.returncode == 2 and "no_such_table" in bad.stderr and "Traceback" not in bad.stderr
    missing = _cli("sql", "--kstore", str(tmp_path / "none.duckdb"), "SELECT 1")
    assert missing.returncode == 2 and "none" in missing.stderr and "barntwin run" in missing.stderr


def test_closed_stdout_pipe_exits_quietly(kstore):
    """`barntwin sql ... | head -1`: the reader goes away after one line."""
    p = subprocess.Popen([sys.executable, "-m", "pipelines.cli", "sql", "--kstore", str(kstore.path),
                          "--csv", "--max-rows", "5000000", "SELECT * FROM range(3000000)"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO)
    try:
        assert p.stdout.readline().strip() == b"range"
        p.stdout.close()
        err = p.stderr.read().decode()
        rc = p.wait(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert rc in (0, 141), (rc, err)
    assert err.strip() == ""
