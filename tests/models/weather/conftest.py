"""Shared fixtures for the weather reader/generator tests: paths to the real sample files."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
SHARED_WEATHER = (REPO / ".." / "shared" / "data" / "weather").resolve()
EMBEDDED = REPO / "data" / "weather"


def _need(p: Path) -> Path:
    if not p.exists():
        pytest.skip(f"sample file not available: {p}")
    return p


@pytest.fixture(scope="session")
def shared_weather() -> Path:
    return _need(SHARED_WEATHER)


@pytest.fixture(scope="session")
def embedded_dir() -> Path:
    return EMBEDDED


@pytest.fixture(scope="session")
def tidy_full_path(shared_weather) -> Path:
    return _need(shared_weather / "meteomanz" / "qazvin_40731_synop_3h_2000-2024.csv")


@pytest.fixture(scope="session")
def tidy_full(tidy_full_path):
    from models.weather.readers import read_meteomanz_synop
    return read_meteomanz_synop(tidy_full_path)


@pytest.fixture(scope="session")
def embedded_frame(embedded_dir):
    from models.weather.readers import read_meteomanz_synop
    return read_meteomanz_synop(embedded_dir / "qazvin_40731_synop_3h_2015-2024.csv.gz")
