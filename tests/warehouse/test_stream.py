"""SS-KStore stream: a real process killed with SIGKILL resumes to a store identical to an
uninterrupted run (no duplicate, no missing rows, same numbers)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import duckdb
import pandas as pd
import pytest

from warehouse.kstore import KStore, KStoreError
from warehouse.query import run_readonly_sql

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
N_DAYS = 20


_STARTED: list[subprocess.Popen] = []


def _run(kstore: Path, sleep_s: float = 0.0, fault: str | None = None) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    if fault:
        env["BARNTWIN_KSTORE_FAULT"] = fault
    p = subprocess.Popen([sys.executable, str(HERE / "toy_episode.py"), str(kstore), str(N_DAYS), str(sleep_s)],
                         cwd=REPO, env=env, start_new_session=True)
    _STARTED.append(p)
    return p


@pytest.fixture(autouse=True)
def _reap_children():
    """Every toy episode this module started is killed with its process group, pass or fail."""
    yield
    while _STARTED:
        p = _STARTED.pop()
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    ref = tmp_path_factory.mktemp("ref") / "ref.duckdb"
    p = subprocess.Popen([sys.executable, str(HERE / "toy_episode.py"), str(ref), str(N_DAYS), "0"],
                         cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)}, start_new_session=True)
    try:
        assert p.wait(120) == 0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    return _final(ref)


def _days_done(kstore: Path) -> int:
    try:
        return int(run_readonly_sql(KStore(kstore), "SELECT coalesce(max(days_done), 0) AS d FROM episode_run")["d"].item())
    except (KStoreError, duckdb.Error):  # no snapshot yet
        return 0


def _final(kstore: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    ks = KStore(kstore)
    steps = run_readonly_sql(ks, "SELECT run_id, day, step, t_in_c FROM ss_step ORDER BY day, step")
    days = run_readonly_sql(ks, "SELECT run_id, day, x_end, t_mean FROM ss_day ORDER BY day")
    return steps, days


@pytest.mark.slow
def test_sigkill_then_resume_equals_uninterrupted_run(tmp_path, reference):
    ref_steps, ref_days = reference
    assert len(ref_steps) == 288 * N_DAYS and len(ref_days) == N_DAYS

    ks = tmp_path / "killed.duckdb"
    kills = 0
    for target in (4, 10):  # kill once past day 4, then (resumed) once past day 10
        proc = _run(ks, sleep_s=0.3)
        t0 = time.time()
        while time.time() - t0 < 120 and proc.poll() is None and _days_done(ks) < target:
            time.sleep(0.05)
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills += 1
        proc.wait(30)
    assert kills == 2
    # mid-way state is consistent: only whole committed days are visible
    mid = run_readonly_sql(KStore(ks), "SELECT count(*) AS n, count(DISTINCT day) AS d FROM ss_step")
    assert mid["n"].item() == 288 * mid["d"].item() and mid["d"].item() < N_DAYS
    assert _run(ks).wait(120) == 0
    steps, days = _final(ks)
    pd.testing.assert_frame_equal(steps, ref_steps)
    pd.testing.assert_frame_equal(days, ref_days)
    status = run_readonly_sql(KStore(ks), "SELECT status, days_done FROM episode_run")
    assert status.iloc[0].tolist() == ["finished", N_DAYS]


# the toy episode's write windows: 1 = open, 2.. = one flush per 3 days; window 3 is the flush of
# days 4-6, so each kill lands inside a flush that has written its segments but not committed
@pytest.mark.parametrize("fault", ["in_transaction:3", "checkpoint:3", "snapshot_copy:3"])
def test_kill_inside_a_flush_then_resume_equals_uninterrupted_run(tmp_path, reference, fault):
    ref_steps, ref_days = reference
    ks = tmp_path / "killed.duckdb"
    assert _run(ks, fault=fault).wait(120) == -signal.SIGKILL  # died at the fault point
    live = duckdb.connect(str(ks), read_only=True)  # committed = in the live file (WAL replayed)
    committed = live.execute("SELECT days_done FROM episode_run").fetchone()[0]
    live.close()
    assert committed == (3 if fault.startswith("in_transaction") else 6)
    assert _days_done(ks) == 3  # the snapshot is the last one published before the kill
    assert _run(ks).wait(120) == 0
    steps, days = _final(ks)
    pd.testing.assert_frame_equal(steps, ref_steps)
    pd.testing.assert_frame_equal(days, ref_days)


def test_out_of_order_day_refused(tmp_path):
    from warehouse.stream import EpisodeStream

    s = EpisodeStream(KStore(tmp_path / "k.duckdb"), "r", "toy", "h", 0, n_days=5)
    s.open()
    with pytest.raises(ValueError, match="day 2 out of order"):
        s.add_day(2, pd.DataFrame({"step": [0]}), {}, checkpoint=dict)


def test_other_config_cannot_resume_same_run(tmp_path):
    from warehouse.stream import EpisodeStream

    k = KStore(tmp_path / "k.duckdb")
    EpisodeStream(k, "r", "toy", "aaa", 0, n_days=5).open()
    with pytest.raises(RuntimeError, match="exists .* with config aaa"):
        EpisodeStream(k, "r", "toy", "bbb", 0, n_days=5).open()
    con = duckdb.connect(str(k.snapshot_path), read_only=True)
    assert con.execute("SELECT count(*) FROM episode_run").fetchone()[0] == 1


def _status(k: KStore) -> list:
    con = duckdb.connect(str(k.snapshot_path), read_only=True)
    try:
        return list(con.execute("SELECT status, days_done FROM episode_run").fetchone())
    finally:
        con.close()


def _stream_days(k: KStore, n_days: int, upto: int) -> "object":
    from warehouse.stream import EpisodeStream

    s = EpisodeStream(k, "r", "toy", "h", 0, n_days=n_days, flush_days=1)
    r = s.open()
    for day in range(r.days_done + 1, upto + 1):
        s.add_day(day, pd.DataFrame({"step": [0]}), {"x": float(day)}, checkpoint=dict)
    return s


def test_status_finished_stays_finished_when_repeated(tmp_path):
    k = KStore(tmp_path / "k.duckdb")
    _stream_days(k, n_days=3, upto=3)
    assert _status(k) == ["finished", 3]
    _stream_days(k, n_days=3, upto=3)  # the same run again: nothing to do, still finished
    assert _status(k) == ["finished", 3]


def test_status_running_then_failed_then_resumed(tmp_path):
    k = KStore(tmp_path / "k.duckdb")
    s = _stream_days(k, n_days=4, upto=2)
    assert _status(k) == ["running", 2]
    s.mark_failed()
    assert _status(k) == ["failed", 2]
    _stream_days(k, n_days=4, upto=4)  # a rerun resumes after day 2 and finishes
    assert _status(k) == ["finished", 4]
