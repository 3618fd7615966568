from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
SHARED = REPO / ".." / "shared"
REF = SHARED / "data" / "ligaps" / "reference"
WEATHER = REPO / "data" / "ligaps" / "FRACHA19982012.csv"


@pytest.fixture(scope="session")
def fr_weather():
    from models.growth.weather_input import read_original_weather
    return read_original_weather(WEATHER)
