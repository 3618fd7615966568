"""Phase rules P1..P5 on constructed reference trajectories with hand-computed boundaries."""

import numpy as np
import pandas as pd

from models.guidance.phases import ADAPT_DAYS, assign_phases, phase_boundaries


def _trajectory(n=400):
    """ADG: 0.5 -> 1.5 linear over days 0..99, plateau 1.5 on 100..199, 1.5 -> 0.5 over
    200..399. FE: 0.25 until day 199, then 0.25 -> 0.10 linear over 200..399."""
    t = np.arange(n)
    adg = np.where(t < 100, 0.5 + t / 99.0, np.where(t < 200, 1.5, 1.5 - (t - 200) / 199.0))
    fe = np.where(t < 200, 0.25, 0.25 - 0.15 * (t - 200) / 199.0)
    return adg, fe


def test_boundaries_of_constructed_trajectory_match_hand_values():
    # by hand (smoothing is exact on the linear pieces): A* = 1.5
    #   P2: first t >= 28 with 0.5 + t/99 >= 1.2      -> t > 69.3   -> 70
    #   P3: 0.5 + t/99 >= 1.425                        -> t > 91.575 -> 92
    #   P4: after the peak 1.5 - (t-200)/199 < 1.35   -> t > 229.85 -> 230 (FE <= 0.175 only at 300)
    #   P5: 1.5 - (t-200)/199 < 1.05                  -> t > 289.55 -> 290 (FE <= 0.125 only at 366)
    adg, fe = _trajectory()
    assert phase_boundaries(adg, fe) == {"P1": 0, "P2": 70, "P3": 92, "P4": 230, "P5": 290}


def test_milk_fed_calf_efficiency_does_not_move_the_boundaries():
    # a calf on milk eats little solid feed: ADG/DMI is huge and must not set F*
    adg, fe = _trajectory()
    fe = fe.copy()
    fe[:40] = np.linspace(3.0, 0.3, 40)
    assert phase_boundaries(adg, fe) == {"P1": 0, "P2": 70, "P3": 92, "P4": 230, "P5": 290}


def test_assign_phases_labels_contiguous_blocks_in_order():
    adg, fe = _trajectory()
    ref = pd.DataFrame({"day": np.arange(1, 401), "adg_ref_kg": adg, "fe_ref": fe})
    out = assign_phases(ref)
    counts = out["phase"].value_counts().to_dict()
    assert counts == {"P1": 70, "P2": 22, "P3": 138, "P4": 60, "P5": 110}
    codes = out["phase"].str[1].astype(int).to_numpy()
    assert np.all(np.diff(codes) >= 0)
    assert out["phase"].iloc[0] == "P1" and out["phase"].iloc[-1] == "P5"


def test_feed_efficiency_decline_alone_starts_p4_and_p5():
    # ADG never declines after its peak, but FE halves: P4 at FE <= 0.7 F*, P5 at FE <= 0.5 F*
    n = 300
    t = np.arange(n)
    adg = np.where(t < 50, 0.6 + 0.6 * t / 49.0, 1.2)
    fe = np.where(t < 100, 0.2, 0.2 - 0.11 * (t - 100) / 199.0)   # 0.2 -> 0.09 over 100..299
    b = phase_boundaries(adg, fe)
    # FE <= 0.14 -> (t-100) >= 108.55 -> 209 ; FE <= 0.10 -> (t-100) >= 180.9 -> 281
    assert b["P4"] == 209
    assert b["P5"] == 281


def test_short_horizon_has_no_late_phases_and_adaptation_holds_p1():
    # already at full gain from day 0: P1 still lasts the adaptation period
    adg = np.full(120, 1.3)
    fe = np.full(120, 0.2)
    b = phase_boundaries(adg, fe)
    assert b == {"P1": 0, "P2": ADAPT_DAYS, "P3": ADAPT_DAYS}


def test_missing_columns_are_refused_with_the_column_name():
    import pytest

    with pytest.raises(ValueError, match="fe_ref"):
        assign_phases(pd.DataFrame({"adg_ref_kg": [1.0]}))
