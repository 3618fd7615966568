"""The read-only query path, layer by layer: the statement check (DuckDB's own parser and parse
tree) and the connection (read-only snapshot, no file access, locked configuration)."""

import duckdb
import pandas as pd
import pytest

from warehouse.kstore import KStore, replace_table
from warehouse.query import (
    QueryError,
    QueryLimitError,
    WriteRefusedError,
    check_read_only,
    iter_query_chunks,
    open_readonly,
    run_readonly_sql,
)


@pytest.fixture
def kstore(tmp_path) -> KStore:
    ks = KStore(tmp_path / "k.duckdb")
    with ks.writer() as con:
        replace_table(con, "weather_daily", pd.DataFrame(
            {"date": pd.date_range("2020-01-01", periods=4, freq="D").date, "tmean_c": [1.0, 2.0, 3.0, 4.0]}))
    return ks


@pytest.mark.parametrize("query", [
    "EXPLAIN ANALYZE COPY (SELECT 'x' AS x) TO 'k.duckdb' (FORMAT csv)",
    "EXPLAIN ANALYZE DELETE FROM weather_daily",
    "EXPLAIN ANALYZE SELECT 1",
    "explain analyse select 1",
    "EXPLAIN /* c */ ANALYZE SELECT 1",
    "EXPLAIN (ANALYZE) SELECT 1",
    "EXPLAIN (FORMAT json, ANALYZE) SELECT 1",
    "EXPLAIN COPY weather_daily TO 'x.csv'",
    "EXPLAIN DELETE FROM weather_daily",
    "COPY weather_daily TO 'x.csv'",
    "COPY (SELECT 1) TO 'x.csv'",
    "WITH x AS (DELETE FROM weather_daily RETURNING *) SELECT * FROM x",
    "WITH x AS (UPDATE weather_daily SET tmean_c = 0 RETURNING *) SELECT * FROM x",
    "WITH x AS (INSERT INTO weather_daily (date) VALUES ('2020-02-01') RETURNING *) SELECT * FROM x",
    "WITH a AS (SELECT 1), b AS (DELETE FROM weather_daily RETURNING *) SELECT * FROM a",
    "SELECT * FROM query('SELECT 1')",
    "SELECT 1; DELETE FROM weather_daily",
    "ATTACH 'other.duckdb' AS o",
    "SET enable_external_access = true",
    "PRAGMA version",
    "CALL pragma_version()",
    "INSTALL httpfs",
    "LOAD httpfs",
    "EXPORT DATABASE 'out'",
    "CHECKPOINT",
])
def test_statement_check_refuses(query):
    with pytest.raises(WriteRefusedError, match="refused"):
        check_read_only(query)


@pytest.mark.parametrize("query", [
    "SELECT 1", "FROM weather_daily", "WITH a AS (SELECT 1) SELECT * FROM a", "VALUES (1), (2)",
    "SELECT 1 UNION ALL SELECT 2", "DESCRIBE weather_daily", "SHOW TABLES", "SUMMARIZE weather_daily",
    "WITH RECURSIVE r(n) AS (SELECT 1 UNION ALL SELECT n + 1 FROM r WHERE n < 3) SELECT * FROM r",
    "SELECT * FROM weather_daily WHERE date IN (SELECT max(date) FROM weather_daily)",
    "EXPLAIN SELECT * FROM weather_daily", "EXPLAIN (FORMAT json) SELECT 1",
])
def test_statement_check_allows_plain_select_trees(kstore, query):
    assert check_read_only(query)
    run_readonly_sql(kstore, query)


def test_unparseable_sql_is_a_query_error():
    with pytest.raises(QueryError, match="does not parse"):
        check_read_only("SELEC 1")
    with pytest.raises(QueryError, match="no SQL"):
        check_read_only("  ;  ")


@pytest.mark.parametrize("query", [
    "EXPLAIN ANALYZE DELETE FROM weather_daily",
    "EXPLAIN ANALYZE UPDATE weather_daily SET tmean_c = 0",
    "EXPLAIN ANALYZE COPY (SELECT 'x' AS x) TO 'x.csv' (FORMAT csv)",
    "WITH x AS (DELETE FROM weather_daily RETURNING *) SELECT * FROM x",
    "COPY weather_daily TO 'x.csv'",
    "SELECT * FROM read_csv('/etc/passwd')",
    "SELECT * FROM read_text('/etc/passwd')",
    "SELECT * FROM glob('/root/*')",
    "SET enable_external_access = true",
    "SET memory_limit = '100GB'",
    "ATTACH ':memory:' AS m",
    "LOAD httpfs",
])
def test_the_connection_alone_stops_what_the_check_would_refuse(kstore, query, tmp_path):
    """Second layer: the statements run on the connection directly, without the check."""
    before = kstore.path.read_bytes(), kstore.snapshot_path.read_bytes()
    con = open_readonly(kstore)
    try:
        with pytest.raises(duckdb.Error):
            con.execute(query.replace("x.csv", str(tmp_path / "x.csv"))).fetchall()
    finally:
        con.close()
    assert (kstore.path.read_bytes(), kstore.snapshot_path.read_bytes()) == before
    assert not (tmp_path / "x.csv").exists()


def test_result_comes_in_chunks_and_stops_at_the_row_limit(kstore):
    chunks = iter_query_chunks(kstore, "SELECT * FROM range(250000)", max_rows=200_000, chunk_vectors=10)
    sizes = []
    with pytest.raises(QueryLimitError, match="more than 200,000 rows"):
        for c in chunks:
            sizes.append(len(c))
    assert max(sizes) <= 10 * 2048 and sum(sizes) == 200_000
    assert len(run_readonly_sql(kstore, "SELECT * FROM range(200000)", max_rows=200_000)) == 200_000


def test_empty_result_keeps_its_columns(kstore):
    out = run_readonly_sql(kstore, "SELECT date, tmean_c FROM weather_daily WHERE tmean_c > 99")
    assert list(out.columns) == ["date", "tmean_c"] and len(out) == 0


def test_bad_memory_limit_is_a_query_error(kstore):
    with pytest.raises(QueryError, match="memory-limit"):
        run_readonly_sql(kstore, "SELECT 1", memory_limit="10XB")


def test_stream_segments_readable_and_nothing_beside_them(tmp_path):
    """The ss_* views read the KStore's own Parquet segments; the same opening grants no other
    file, not even through '..' out of the segment folder."""
    import numpy as np

    from warehouse.stream import EpisodeStream, stream_dir

    ks = KStore(tmp_path / "k.duckdb")
    stream = EpisodeStream(ks, run_id="r1", scenario="toy", config_hash="c", seed=0, n_days=2, flush_days=1)
    stream.open()
    for day in (1, 2):
        stream.add_day(day, pd.DataFrame({"step": np.arange(288), "t_in_c": np.full(288, float(day))}),
                       {"x_end": float(day), "t_mean": float(day)}, checkpoint=lambda d=day: {"x": d})
    out = run_readonly_sql(ks, "SELECT day, count(*) AS n, avg(t_in_c) AS t FROM ss_step GROUP BY day ORDER BY day")
    assert out["n"].tolist() == [288, 288] and out["t"].tolist() == [1.0, 2.0]
    seg = stream_dir(ks)
    (tmp_path / "secret.csv").write_text("a\n42\n")
    for q in (f"SELECT * FROM read_csv('{seg}/../secret.csv')", f"SELECT * FROM read_text('{seg}/../k.duckdb')",
              f"SELECT * FROM glob('{seg}/../*')"):
        with pytest.raises(WriteRefusedError, match="refused"):
            run_readonly_sql(ks, q)
