"""Helpers the benches share to measure another revision beside the current tree."""

from __future__ import annotations

import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def git(*args: str) -> str:
    """The stripped stdout of a git command in the repository."""
    return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=True).stdout.strip()


def revision_tree(rev: str, tmp: str, name: str) -> Path:
    """The files of a revision in a scratch folder ``tmp/name`` (its numba cache starts empty)."""
    d = Path(tmp) / name
    d.mkdir()
    arch = subprocess.run(["git", "archive", rev], cwd=REPO, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(d)], input=arch, check=True)
    return d
