"""`barntwin evaluate` command function on the embedded weather: one day, B0 only."""


import matplotlib.image as mpimg
import pandas as pd
import pytest

from models.evaluation.table import TABLE_COLUMNS
from pipelines.commands.evaluate import evaluate_command


@pytest.mark.slow
def test_evaluate_command_writes_csv_report_and_figures(tmp_path, capsys):
    tab = evaluate_command(days=1, out=tmp_path, scenarios="B0", workers=1)
    csv = pd.read_csv(tmp_path / "evaluation.csv")
    assert list(csv.columns[: len(TABLE_COLUMNS)]) == list(TABLE_COLUMNS)
    assert csv["scenario"].tolist() == ["B0"] == tab["scenario"].tolist()
    assert (tmp_path / "report.md").stat().st_size > 0
    pngs = sorted((tmp_path / "figures").glob("*.png"))
    assert len(pngs) == 8
    assert mpimg.imread(pngs[0]).shape[:2] == (600, 1000)
    out = capsys.readouterr().out
    assert "Beside the source paper's figures (B0)" in out
    assert "92.61" in out and "2484" in out and "comfort %" in out


def test_unknown_scenario_or_window_is_a_clear_error(tmp_path):
    import typer

    with pytest.raises(typer.BadParameter, match="unknown scenario"):
        evaluate_command(days=1, out=tmp_path, scenarios="B7")
    with pytest.raises(typer.BadParameter, match="unknown 'hot'"):
        evaluate_command(days=1, out=tmp_path, window="hot")
