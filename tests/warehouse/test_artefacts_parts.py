"""A partitioned artefact written one part at a time and read lazily holds the same table as one
written and read whole: the weather chain's 5-minute year partitions on the embedded record."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "models" / "weather"))
from _bits import assert_bits_equal
from _raw_meteomanz import normalized

from models.weather.clean import clean_weather
from models.weather.resample import to_5min_by_year
from models.weather.timeaxis import sync_time
from warehouse.artefacts import (
    StoredFrame,
    read_parquet,
    write_partitioned,
    write_partitioned_parts,
)


@pytest.fixture(scope="module")
def years() -> list[pd.DataFrame]:
    """The 5-minute frames of 2019-2020 of the embedded Qazvin record, one per UTC year, with
    the ``year`` column the weather_5min asset adds."""
    raw = normalized("2019-01-01")
    raw = raw[raw["time_utc"] < pd.Timestamp("2020-06-30", tz="UTC")].reset_index(drop=True)
    out = []
    for df in to_5min_by_year(sync_time(clean_weather(raw).clean), lat_deg=36.27, lon_deg=50.0):
        df["year"] = df["time_utc"].dt.year.astype("int32")
        out.append(df)
    return out


def test_parts_store_the_table_that_the_whole_frame_stores(years, tmp_path):
    whole = pd.concat(years, ignore_index=True)
    ref = read_parquet(write_partitioned(whole, tmp_path / "whole", by="year"))
    folder, summary = write_partitioned_parts(iter(years), tmp_path / "parts", by="year")
    assert summary["rows"] == len(whole) and summary["values"] == [2018, 2019, 2020]
    assert sorted(p.name for p in folder.iterdir()) == ["year=2018", "year=2019", "year=2020"]
    stored = StoredFrame(folder)
    assert len(stored) == len(whole)
    assert_bits_equal(stored.frame(), ref)
    assert_bits_equal(ref, whole)
    parts = list(stored.parts(columns=["time_utc", "temp_c", "fill"]))
    assert [len(p) for p in parts] == [len(y) for y in years]
    assert_bits_equal(pd.concat(parts, ignore_index=True), whole[["time_utc", "temp_c", "fill"]])
    assert_bits_equal(read_parquet(folder, columns=["obs_backed", "year"]), whole[["obs_backed", "year"]])


def test_a_part_with_two_or_a_repeated_partition_value_is_refused(years, tmp_path):
    two = pd.concat(years[:2], ignore_index=True)
    with pytest.raises(ValueError, match="one new value of 'year'"):
        write_partitioned_parts([two], tmp_path / "a", by="year")
    with pytest.raises(ValueError, match="one new value of 'year'"):
        write_partitioned_parts([years[1], years[1]], tmp_path / "b", by="year")
    assert list(tmp_path.iterdir()) == []   # nothing left behind, not even the half-written folder


def test_a_single_file_reads_whole_or_by_columns(tmp_path):
    from warehouse.artefacts import write_parquet

    df = pd.DataFrame({"date": pd.date_range("2020-01-01", periods=50, freq="D"), "x": np.linspace(-1, 1, 50),
                       "season": pd.Series(["DJF"] * 50, dtype="string")})
    path = write_parquet(df, tmp_path / "d.parquet")
    assert_bits_equal(StoredFrame(path).frame(), df)
    assert_bits_equal(next(StoredFrame(path).parts(columns=["x"])), df[["x"]])
    assert len(StoredFrame(path)) == 50
