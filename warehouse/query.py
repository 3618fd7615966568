"""Read-only SQL on the KStore snapshot for users (``barntwin sql``) and other processes.

Only SELECT-like statements pass (SELECT, WITH, DESCRIBE, SHOW, SUMMARIZE, EXPLAIN); anything that
could write, attach or copy is refused before it runs, and the connection itself is read-only.
"""

from __future__ import annotations

import duckdb
import pandas as pd

from warehouse.kstore import KStore

_ALLOWED = {duckdb.StatementType.SELECT, duckdb.StatementType.EXPLAIN}


class WriteRefusedError(PermissionError):
    """A statement that could change data was sent to the read-only query path."""


def check_read_only(query: str) -> None:
    """Raise :class:`WriteRefusedError` unless every statement in ``query`` only reads."""
    try:
        statements = duckdb.extract_statements(query)
    except duckdb.Error as e:
        raise ValueError(f"SQL does not parse: {e}") from None
    if not statements:
        raise ValueError("no SQL statement given")
    for st in statements:
        if st.type not in _ALLOWED:
            kind = st.type.name
            raise WriteRefusedError(
                f"refused: {kind} statements are not allowed on the read-only KStore "
                f"(only SELECT/WITH/DESCRIBE/SHOW/SUMMARIZE/EXPLAIN): {st.query.strip()[:80]!r}"
            )


def run_readonly_sql(kstore: KStore, query: str) -> pd.DataFrame:
    """Check and run ``query`` on the published snapshot; returns the last statement's result."""
    check_read_only(query)
    con = kstore.reader()
    try:
        result = None
        for st in duckdb.extract_statements(query):
            result = con.execute(st.query)
        return result.df() if result is not None else pd.DataFrame()
    finally:
        con.close()
