"""Original mode reproduces the three published reference runs of LiGAPS-Beef on every day and
every column (shared/data/ligaps/reference, produced by the original R program)."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from models.growth.simulate import run_original

REF = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "ligaps" / "reference"

CASES = {
    "a_charolais_diet1_housed": {"diet": 1, "stable_transform": "day1", "slaughter_kg": 936.1493},
    "b_charolais_diet2_grasshay_housed": {"diet": 2, "stable_transform": "day1",
                                              "slaughter_kg": 877.8683},
    "a_charolais_diet1_housed_stablefix": {"diet": 1, "stable_transform": "every-day",
                                               "slaughter_kg": 936.1493},
}
RTOL = 1e-6
ATOL = 1e-9   # for quantities that are zero up to round-off (e.g. ME requirement 3.6e-15 vs 0)
DAY1_ARTEFACTS = {"heat_growth_MJd", "hp_total_MJd", "hp_total_Wm2"}   # spec Q25


@pytest.fixture(scope="module", params=list(CASES))
def case(request, fr_weather):
    name = request.param
    ref = pd.read_csv(REF / f"{name}.csv")
    summ = pd.read_csv(REF / f"{name}_summary.csv").iloc[0]
    res = run_original(fr_weather, breed="charolais", housing="stable", **CASES[name])
    return name, ref, summ, res


def test_same_number_of_days_and_slaughter_day(case):
    _, ref, summ, res = case
    assert len(res.daily) == len(ref)
    assert res.summary["endday"] == int(summ.endday)


def test_every_numeric_column_every_day(case):
    name, ref, _, res = case
    ours = res.daily
    bad = []
    for col in ref.columns:
        if col == "limiting":
            continue
        assert col in ours.columns, f"{name}: column {col} missing"
        a = ours[col].to_numpy(float)
        b = ref[col].to_numpy(float)
        both_nan = np.isnan(a) & np.isnan(b)
        ok = both_nan | (np.abs(a - b) <= RTOL * np.abs(b) + ATOL)
        if col in DAY1_ARTEFACTS:
            ok[0] = True
        if not ok.all():
            i = int(np.flatnonzero(~ok)[0])
            bad.append(f"{col}: day {i + 1} ours {a[i]!r} ref {b[i]!r} ({(~ok).sum()} days)")
    assert not bad, f"{name}:\n" + "\n".join(bad)


def test_flags_and_label_every_day(case):
    _, ref, _, res = case
    for col in ["lim_genotype", "lim_heat", "lim_cold", "lim_digestion", "lim_energy",
                "lim_protein", "reps", "passage_class"]:
        np.testing.assert_array_equal(res.daily[col].to_numpy(), ref[col].to_numpy(), err_msg=col)
    assert list(res.daily["limiting"]) == list(ref["limiting"])


def test_summary_matches(case):
    _, _, summ, res = case
    for k in ("bw_end", "beef_kg", "cum_dmi_kg", "fe_g_beef_per_kg_dm"):
        assert res.summary[k] == pytest.approx(float(summ[k]), rel=RTOL), k
