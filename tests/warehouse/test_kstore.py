"""KStore: transactional writes, published snapshot, read-only query path, schema versioning."""

import fcntl
import multiprocessing as mp
import time
from pathlib import Path

import duckdb
import pandas as pd
import pytest

from warehouse.kstore import KStore, KStoreError, append_rows, replace_table
from warehouse.query import WriteRefusedError, check_read_only, run_readonly_sql
from warehouse.schema import SCHEMA_VERSION, SchemaVersionError


def _daily(n, start="2020-01-01"):
    return pd.DataFrame({"date": pd.date_range(start, periods=n, freq="D").date, "tmean_c": range(n)})


def test_write_then_query_snapshot(tmp_path):
    ks = KStore(tmp_path / "k.duckdb")
    with ks.writer() as con:
        replace_table(con, "weather_daily", _daily(5))
    out = run_readonly_sql(ks, "SELECT count(*) AS n, sum(tmean_c) AS s FROM weather_daily")
    assert out["n"].item() == 5 and out["s"].item() == 0 + 1 + 2 + 3 + 4


def test_failed_write_leaves_store_as_it_was(tmp_path):
    ks = KStore(tmp_path / "k.duckdb")
    with ks.writer() as con:
        replace_table(con, "weather_daily", _daily(3))
    with pytest.raises(RuntimeError, match="boom"), ks.writer() as con:
        replace_table(con, "weather_daily", _daily(10, "2021-01-01"))
        raise RuntimeError("boom")
    live = duckdb.connect(str(ks.path), read_only=True)
    assert live.execute("SELECT count(*) FROM weather_daily").fetchone()[0] == 3
    live.close()
    assert ks.read_df("SELECT min(date) AS d FROM weather_daily")["d"].astype(str).item() == "2020-01-01"


def test_unknown_column_refused_with_table_name(tmp_path):
    ks = KStore(tmp_path / "k.duckdb")
    with pytest.raises(KStoreError, match="weather_daily.*bogus"), ks.writer() as con:
        append_rows(con, "weather_daily", _daily(2).assign(bogus=1))


@pytest.mark.parametrize(
    "query",
    [
        "INSERT INTO weather_daily (date) VALUES ('2020-01-01')",
        "DELETE FROM weather_daily",
        "DROP TABLE weather_daily",
        "CREATE TABLE x (a INT)",
        "COPY weather_daily TO 'out.csv'",
        "ATTACH 'other.duckdb' AS o",
        "SELECT 1; DELETE FROM weather_daily",
        "UPDATE weather_daily SET tmean_c = 0",
    ],
)
def test_write_statements_refused(query):
    with pytest.raises(WriteRefusedError, match="refused"):
        check_read_only(query)


@pytest.mark.parametrize("query", ["SELECT 1", "WITH a AS (SELECT 1) SELECT * FROM a", "SHOW TABLES",
                                   "DESCRIBE weather_daily", "SUMMARIZE weather_daily", "FROM lineage"])
def test_read_statements_allowed(tmp_path, query):
    ks = KStore(tmp_path / "k.duckdb")
    with ks.writer() as con:
        replace_table(con, "weather_daily", _daily(2))
    run_readonly_sql(ks, query)


def test_query_before_any_run_names_the_file(tmp_path):
    with pytest.raises(KStoreError, match="k.duckdb.*barntwin run"):
        run_readonly_sql(KStore(tmp_path / "k.duckdb"), "SELECT 1")


def test_newer_schema_refused(tmp_path):
    p = tmp_path / "k.duckdb"
    con = duckdb.connect(str(p))
    con.execute("CREATE TABLE kstore_meta (key VARCHAR PRIMARY KEY, value VARCHAR)")
    con.execute("INSERT INTO kstore_meta VALUES ('schema_version', ?)", [str(SCHEMA_VERSION + 1)])
    con.close()
    with pytest.raises(SchemaVersionError, match="newer"), KStore(p).writer():
        pass


def _hold_writer(path, started, release):
    """Open a write window, change the table, and hold the window until the test releases it."""
    ks = KStore(path)
    with ks.writer() as con:
        replace_table(con, "weather_daily", _daily(7, "2022-01-01"))
        started.set()
        if not release.wait(120):
            raise TimeoutError("never released")


def _second_writer(path, entered):
    with KStore(path).writer() as con:
        entered.set()
        append_rows(con, "weather_daily", _daily(1, "2030-01-01"))


def _waits_on_a_lock(pid: int) -> bool:
    """True when ``pid`` is queued on a file lock (a '->' waiter line of /proc/locks)."""
    lines = Path("/proc/locks").read_text().splitlines()
    return any("->" in ln and f" {pid} " in f" {ln} " for ln in lines)


def test_reader_never_blocked_by_running_writer(tmp_path):
    """A query during another process's open write window sees the last published state, and a
    second writer waits for the window to close (handshakes, no fixed time window)."""
    p = tmp_path / "k.duckdb"
    ks = KStore(p)
    with ks.writer() as con:
        replace_table(con, "weather_daily", _daily(3))
    ctx = mp.get_context("spawn")
    started, release, entered = ctx.Event(), ctx.Event(), ctx.Event()
    holder = ctx.Process(target=_hold_writer, args=(p, started, release))
    second = ctx.Process(target=_second_writer, args=(p, entered))
    holder.start()
    try:
        assert started.wait(120)
        # the live file is locked by the writer process; the snapshot is not
        with pytest.raises(duckdb.IOException):
            duckdb.connect(str(p), read_only=True)
        assert run_readonly_sql(ks, "SELECT count(*) AS n FROM weather_daily")["n"].item() == 3
        with open(ks.path.with_name(ks.path.name + ".lock"), "w") as fh, pytest.raises(BlockingIOError):
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)  # the window holds the exclusive lock
        second.start()
        # the second writer ends up queued on the lock (a waiter in /proc/locks), never inside
        while not _waits_on_a_lock(second.pid) and second.is_alive():
            time.sleep(0.02)
        assert second.is_alive() and not entered.is_set()
        release.set()
        assert entered.wait(120)
    finally:
        release.set()
        holder.join(120)
        if second.pid is not None:
            second.join(120)
        for proc in (holder, second):
            if proc.is_alive():
                proc.kill()
    assert holder.exitcode == 0 and second.exitcode == 0
    assert run_readonly_sql(ks, "SELECT count(*) AS n FROM weather_daily")["n"].item() == 8


def test_an_older_file_gains_the_new_columns_and_keeps_its_rows(tmp_path):
    """A KStore written before the evaluation table grew: its rows stay, the new columns read NULL."""
    import duckdb

    from warehouse.schema import ensure_schema, table_columns

    path = tmp_path / "old.duckdb"
    old_cols = table_columns("evaluation")[: table_columns("evaluation").index("extras_json") + 1]
    with duckdb.connect(str(path)) as con:
        con.execute(f"CREATE TABLE evaluation ({', '.join(c + ' VARCHAR' for c in old_cols)})")
        con.execute("INSERT INTO evaluation (run_id, scenario) VALUES ('r1', 'B0')")
    with duckdb.connect(str(path)) as con:
        ensure_schema(con)
        cols = [r[0] for r in con.execute("DESCRIBE evaluation").fetchall()]
        assert cols == table_columns("evaluation")
        assert con.execute("SELECT run_id, scenario, price_scenario FROM evaluation").fetchall() == [("r1", "B0", None)]
    assert table_columns("episode_checkpoint")[-1] != "day)"   # a table constraint is no column
