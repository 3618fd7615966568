"""Test helper: the raw Qazvin SYNOP file in the normalized contract, WITHOUT any cleaning.

Used by the clean/resample/daily tests so they test against the raw file: ``raw_table`` is the
tidy CSV as plain pandas reads it (for independent counts), ``normalized`` is the project's reader
output (raw errors pass through it unchanged).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pandas as pd

SHARED = Path(__file__).resolve().parents[3] / ".." / "shared"
MM = SHARED / "data" / "weather" / "meteomanz"
SYNOP = MM / "qazvin_40731_synop_3h_2000-2024.csv"
DAILY = MM / "qazvin_40731_daily_2000-2024.csv"


@lru_cache(maxsize=1)
def raw_table() -> pd.DataFrame:
    """The tidy CSV as pandas reads it (for independent counts)."""
    return pd.read_csv(SYNOP)


@lru_cache(maxsize=1)
def normalized_raw() -> pd.DataFrame:
    """Raw file in the normalized contract, through the project's reader (no cleaning)."""
    from models.weather.readers import read_meteomanz_synop

    return read_meteomanz_synop(SYNOP)


def normalized(start: str | None = None) -> pd.DataFrame:
    df = normalized_raw()
    if start is not None:
        df = df[df["time_utc"] >= pd.Timestamp(start, tz="UTC")].reset_index(drop=True)
    return df.copy()


@lru_cache(maxsize=1)
def station_daily() -> pd.DataFrame:
    return pd.read_csv(DAILY, parse_dates=["date"])


@lru_cache(maxsize=2)
def pipeline_5min(start: str = "2015-01-01"):
    """(synced frame, 5-min frame) of raw -> clean -> sync -> 5 min on the real record (cached)."""
    from models.weather.clean import clean_weather
    from models.weather.resample import to_5min
    from models.weather.timeaxis import sync_time

    s = sync_time(clean_weather(normalized(start)).clean)
    return s, to_5min(s)


@lru_cache(maxsize=2)
def pipeline_daily(start: str = "2015-01-01") -> pd.DataFrame:
    """raw -> clean -> sync -> 5 min -> daily on the real record from ``start`` (cached)."""
    from models.weather.daily import aggregate_daily

    return aggregate_daily(pipeline_5min(start)[1])
