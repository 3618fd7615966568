"""Shared fixtures: paths to the read-only shared data (tests only) and short-period configs."""

from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
SHARED = (REPO / ".." / "shared").resolve()


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    if not SHARED.exists():
        pytest.skip(f"shared data not found at {SHARED}")
    return SHARED


@pytest.fixture
def short_config(tmp_path) -> Path:
    """A config for a short real-weather period with its own KStore and artefacts under tmp_path."""
    cfg = yaml.safe_load((REPO / "config" / "default.yaml").read_text())
    cfg["weather"]["start"] = "2019-01-01"
    cfg["weather"]["end"] = "2019-12-31"
    cfg["episode"]["run"].update(n_days=2, start_date="2019-07-10")
    cfg["evaluation"] = {"scenarios": "B0,B3", "workers": 1}
    cfg["weather"]["inbox_dir"] = str(tmp_path / "inbox")
    cfg["storage"]["kstore_path"] = str(tmp_path / "kstore.duckdb")
    cfg["storage"]["artefact_dir"] = str(tmp_path / "artefacts")
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path
