"""Process pools whose workers end with their parent.

A ``concurrent.futures`` worker only notices that its parent died when it asks for the next task,
so a parent killed with SIGKILL leaves its workers (and the processes they started, e.g. a Dagster
run's step processes) running as orphans for as long as their task lasts. Each worker of
:func:`worker_pool` runs a daemon thread that polls its parent pid and, once the parent is gone,
kills the processes it started and then itself.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor

import psutil

#: how often a worker looks at its parent, s (an orphan lives at most about this long)
PARENT_POLL_S = 0.5


def kill_tree(pid: int, include_self: bool = True) -> None:
    """SIGKILL every descendant of ``pid`` (children first listed, recursively), then ``pid``."""
    try:
        proc = psutil.Process(pid)
        kids = proc.children(recursive=True)
    except psutil.NoSuchProcess:
        return
    for k in kids:
        try:
            k.kill()
        except psutil.NoSuchProcess:
            pass
    if include_self:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _watch_parent(parent_pid: int, poll_s: float) -> None:
    while os.getppid() == parent_pid:
        time.sleep(poll_s)
    kill_tree(os.getpid())


def _start_watch(parent_pid: int, poll_s: float) -> None:
    """Pool initializer: start the parent watch in the worker."""
    threading.Thread(target=_watch_parent, args=(parent_pid, poll_s), daemon=True,
                     name="parent-watch").start()


def worker_pool(max_workers: int, mp_context=None, poll_s: float = PARENT_POLL_S) -> ProcessPoolExecutor:
    """A ProcessPoolExecutor whose workers end (with what they started) when this process dies."""
    return ProcessPoolExecutor(max_workers=max_workers, mp_context=mp_context, initializer=_start_watch,
                               initargs=(os.getpid(), poll_s))
