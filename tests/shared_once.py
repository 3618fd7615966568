"""TEST-ONLY: a value built once per test run and shared by every pytest-xdist worker.

The first worker that asks builds it under a file lock and pickles it into the run's shared
temporary folder (the parent of the workers' basetemps, set by ``tests/conftest.py``); the other
workers load the pickle. Without xdist (or outside pytest) the value is simply built.
Only for deterministic builders: every worker would have built the same value.
"""

from __future__ import annotations

import os
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from filelock import FileLock

T = TypeVar("T")
#: folder shared by the workers of one run (exported by tests/conftest.py under xdist)
ENV = "BARNTWIN_TESTS_SHARED_DIR"


def shared_once(key: str, build: Callable[[], T]) -> T:
    """``build()``, computed by one worker of this run and loaded from its pickle by the others."""
    root = os.environ.get(ENV)
    if not root:
        return build()
    path = Path(root) / f"{key}.pickle"
    with FileLock(str(path) + ".lock"):
        if path.exists():
            return pickle.loads(path.read_bytes())
        value = build()
        tmp = path.with_suffix(".tmp")
        tmp.write_bytes(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))
        tmp.replace(path)
        return value
