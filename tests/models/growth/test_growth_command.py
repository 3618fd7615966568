"""`barntwin growth` (pipelines/commands/growth.py) through a throw-away typer app."""
from pathlib import Path

import pandas as pd
import pytest
import typer
from typer.testing import CliRunner

from pipelines.commands.growth import growth_command

REPO = Path(__file__).resolve().parents[3]
REF = REPO / ".." / "shared" / "data" / "ligaps" / "reference"
WEATHER = REPO / "data" / "ligaps" / "FRACHA19982012.csv"


@pytest.fixture(scope="module")
def app():
    a = typer.Typer()
    a.command("growth")(growth_command)
    a.command("noop")(lambda: None)
    return a


def test_original_mode_csv_has_reference_columns_and_summary(app, tmp_path):
    out = tmp_path / "a.csv"
    r = CliRunner().invoke(app, ["growth", "--weather", str(WEATHER), "--breed", "charolais",
                                 "--diet", "2", "--housing", "stable", "--mode", "original",
                                 "--slaughter-kg", "877.8683", "--out", str(out)])
    assert r.exit_code == 0, r.output
    ours = pd.read_csv(out)
    ref = pd.read_csv(REF / "b_charolais_diet2_grasshay_housed.csv")
    assert set(ref.columns) <= set(ours.columns)
    assert len(ours) == len(ref)
    pd.testing.assert_series_equal(ours.bw_end_kg, ref.bw_end_kg, rtol=1e-9)
    summ = pd.read_csv(tmp_path / "a_summary.csv").iloc[0]
    assert summ.endday == 563 and "endday=563" in r.output


def test_barn_mode_on_indoor_table(app, tmp_path):
    ind = tmp_path / "indoor.csv"
    pd.DataFrame({"t_mean_c": [15.0] * 20, "rh_pct": 60.0, "air_speed_ms": 0.5}).to_csv(ind, index=False)
    out = tmp_path / "b.csv"
    r = CliRunner().invoke(app, ["growth", "--weather", str(ind), "--breed", "holstein",
                                 "--mode", "barn", "--head", "4", "--out", str(out)])
    assert r.exit_code == 0, r.output
    d = pd.read_csv(out)
    assert len(d) == 20 and {"bw_end_kg", "hp_total_kw", "lct_mean_c", "lim_heat"} <= set(d.columns)


def test_boran_stops_with_a_clear_message(app, tmp_path):
    r = CliRunner().invoke(app, ["growth", "--weather", str(WEATHER), "--breed", "boran",
                                 "--out", str(tmp_path / "c.csv")])
    assert r.exit_code != 0 and "element 27" in r.output


def test_bad_weather_file_names_row_and_field(app, tmp_path):
    bad = tmp_path / "w.csv"
    bad.write_text("RAD,MINT,MAXT,VPR,WIND,RAIN,AHA,OCTA\n100,1,5,0.8,2,0,0.9,4\n100,x,5,0.8,2,0,0.9,4\n")
    r = CliRunner().invoke(app, ["growth", "--weather", str(bad), "--out", str(tmp_path / "o.csv")])
    assert r.exit_code != 0
    assert "row 2" in str(r.exception) + r.output and "MINT" in str(r.exception) + r.output
