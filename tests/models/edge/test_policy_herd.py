"""The herd on the barn, from the package's reference where it covers the herd and from the
herd's own weight where it does not (a package trained on calves must not describe a herd of
350 kg by its last 100 kg calf)."""

import numpy as np
import pandas as pd
import pytest

from models.climate.spec import default_barn
from models.edge.policy import REF_MATCH_FRAC, EdgeHerd, EdgePolicy
from models.episode.config import EpisodeConfig
from models.guidance.sarg import fallback_tnz

DAYS = np.arange(1, 61)


@pytest.fixture(scope="module")
def policy():
    """A package policy whose reference is 60 days of calves, 42 -> 102 kg at 1.0 kg/d."""
    bw = 42.0 + 1.0 * (DAYS - 1)
    ref = pd.DataFrame({"day": DAYS, "bw_ref_kg": bw, "adg_ref_kg": 1.0, "hp_ref_w_head": 300.0,
                        "lct_ref_c": 5.0, "uct_ref_c": 30.0, "phase": "P1"})
    return EdgePolicy(EpisodeConfig(n_days=3, scenario="B3"), default_barn(), sarg_ref=ref)


def test_a_herd_heavier_than_the_reference_is_described_by_its_own_weight(policy):
    herd = EdgeHerd(mean_weight_kg=350.0, weight_date="2018-07-10", entry_adg_kg=1.2)
    rec = policy.herd_day(herd, "2018-07-13", "2018-07-10")
    assert rec["bw_kg"] == pytest.approx(350.0 + 3 * 1.2)
    assert (rec["lct_c"], rec["uct_c"]) == pytest.approx(fallback_tnz(rec["bw_kg"]))
    assert rec["phase"] == "" and rec["beyond_reference"] and rec["adg_kg"] == 1.2


def test_a_herd_the_reference_covers_is_the_reference_day(policy):
    herd = EdgeHerd(mean_weight_kg=80.0, weight_date="2018-07-10")
    rec = policy.herd_day(herd, "2018-07-12", "2018-07-10")
    assert abs(rec["bw_kg"] - 82.0) <= REF_MATCH_FRAC * 80.0     # weighed 80 kg, two days on
    assert (rec["uct_c"], rec["phase"], rec["beyond_reference"]) == (30.0, "P1", False)


def test_an_entry_dated_herd_past_the_reference_grows_on_from_its_last_day(policy):
    herd = EdgeHerd(entry_date="2018-01-01")
    rec = policy.herd_day(herd, "2018-03-11", "2018-01-01")        # fattening day 70
    assert rec["fattening_day"] == 70 and rec["bw_kg"] == pytest.approx(101.0 + 1.0 * 10)
    assert rec["beyond_reference"] and rec["phase"] == ""
