"""`barntwin evaluate --seeds`: one row per scenario and seed, and a summary whose spread is the
standard deviation of those rows."""

import numpy as np
import pandas as pd
import pytest

from pipelines.commands.evaluate import evaluate_command
from tests.configs import write_short_config


@pytest.mark.slow
def test_seeds_give_a_row_each_and_the_summary_is_their_mean_and_sd(tmp_path):
    cfg = write_short_config(tmp_path)
    out = tmp_path / "out"
    evaluate_command(days=1, out=out, scenarios="B0", workers=1, prices="eu", seeds="0,1", grid="none,shed=12-16",
                     config=cfg, executor="in_process")
    allrows = pd.read_csv(out / "evaluation.csv")
    # the grid scenario on the July day: 4 h without grid power, its margin against the same seed's
    ev = allrows[allrows["grid"] == "shed=12-16"].set_index("seed")
    rows = allrows[allrows["grid"] == "none"].reset_index(drop=True)
    assert sorted(ev.index) == [0, 1] and (ev["event_h"] == 4.0).all()
    assert np.allclose(ev["margin_vs_no_grid"], ev["margin_per_head_day"] - rows.set_index("seed")["margin_per_head_day"])
    assert rows["event_h"].isna().all()
    assert sorted(zip(rows["scenario"], rows["seed"], strict=True)) == [("B0", 0), ("B0", 1)]
    assert set(rows["uncertainty"]) == {"uncertain"} and set(rows["forecast"]) == {"persistence_climatology"}
    # each seed draws its own plant: the factors differ, and so does the barn's energy
    f = rows.set_index("seed")[[c for c in rows.columns if c.startswith("plant_f_")]]
    assert f.shape[1] == 5 and not np.allclose(f.loc[0], f.loc[1])   # fans, envelope, pads, mass, herd
    assert rows["energy_kwh_head_day"].nunique() == 2
    summ = pd.read_csv(out / "evaluation_summary.csv")
    one = summ[(summ["scenario"] == "B0") & (summ["price_scenario"] == "eu") & (summ["grid"] == "none")]
    assert len(one) == 1 and int(one["n"].iloc[0]) == 2
    for k in ("margin_per_head_day", "comfort_pct", "energy_kwh_head_day", "welfare_thi72_h"):
        x = rows[k].to_numpy(float)
        assert one[f"{k}_mean"].iloc[0] == pytest.approx(np.mean(x), rel=1e-12, abs=1e-12)
        assert one[f"{k}_sd"].iloc[0] == pytest.approx(np.std(x, ddof=1), rel=1e-9, abs=1e-12)
    report = (out / "report.md").read_text()
    assert "## Spread over seeds" in report and "## Grid events" in report
