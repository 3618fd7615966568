"""Reads of one stored episode: its step and day records, its final checkpoint, the weather
lineage of the run that made it."""

from __future__ import annotations

import json
from collections.abc import Sequence

import pandas as pd

from warehouse.kstore import KStore


def episode_frames(kstore: KStore, run_id: str,
                   step_columns: Sequence[str] | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(ss_step, ss_day) rows of episode ``run_id``, in day and time order; of the steps only
    those of ``step_columns`` that the records have when given (a 1000-day episode has 288,000
    step rows of 66 columns, ~150 MB as a DataFrame)."""
    cols = "*"
    if step_columns is not None:
        have = set(kstore.read_df("SELECT * FROM ss_step LIMIT 0").columns)
        cols = ", ".join(f'"{c}"' for c in dict.fromkeys(step_columns) if c in have)
    steps = kstore.read_df(f"SELECT {cols} FROM ss_step WHERE run_id = ? ORDER BY day, time_utc", [run_id])
    days = kstore.read_df("SELECT * FROM ss_day WHERE run_id = ? ORDER BY day", [run_id])
    return steps, days


def final_checkpoint(kstore: KStore, run_id: str) -> dict:
    """The checkpoint after the last committed day of episode ``run_id``; ValueError if none."""
    ck = kstore.read_df(
        """SELECT c.state_json FROM episode_checkpoint c JOIN episode_run r USING (run_id)
           WHERE run_id = ? AND c.day = r.days_done""", [run_id])
    if ck.empty:
        raise ValueError(f"episode {run_id}: no final checkpoint in the KStore; run single_episode first")
    return json.loads(ck["state_json"].iloc[0])


def weather_inputs(kstore: KStore) -> list:
    """The input files (path, bytes, sha256) of the latest raw_weather materialisation; [] if none."""
    rows = kstore.read_df("SELECT inputs_json FROM lineage WHERE asset = 'raw_weather' "
                          "ORDER BY materialized_at DESC LIMIT 1")
    return json.loads(rows["inputs_json"].iloc[0]) if len(rows) else []
