"""The barn the episode learned travels in the package to the edge, which goes on learning it from
the barn's readings; its filter is part of the edge state (exact restart)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _episode_growth_standin import StandinGrowth, synthetic_weather
from _mini_episode import N_HEAD, SMALL_MPC, daily_of_weather, synthetic_daily
from _trace import run_closed_loop, weather

from models.climate.spec import default_barn
from models.edge.package_content import build_setd_parts
from models.edge.policy import EdgeHerd, EdgePolicy, PackageMismatch
from models.edge.runtime import EdgeController
from models.edge.state import EdgeState
from models.episode import EpisodeConfig, run_episode
from models.guidance.ccll import assign_contexts, fit_contexts
from models.guidance.sarg import sarg_reference

START = "2016-01-10"


@pytest.fixture(scope="module")
def parts():
    """A 2-day B3 episode under the evaluation's uncertainty (so the MPC learns its barn),
    packaged."""
    cfg = EpisodeConfig(n_days=2, n_head=N_HEAD, start_date=START, scenario="B3", seed=5, keep_steps=True,
                        **SMALL_MPC).with_uncertainty("uncertain")
    w = synthetic_weather(START, 2, t_mean_c=4.0)
    model = fit_contexts(synthetic_daily(), n_contexts=12, seed=0)
    ref = sarg_reference(StandinGrowth(N_HEAD), 60)
    cks = {}
    res = run_episode(w, assign_contexts(model, daily_of_weather(w)), ref, cfg, growth=StandinGrowth(N_HEAD),
                      on_day=lambda day, s, d, ck: cks.__setitem__(day, json.loads(json.dumps(ck()))))
    return build_setd_parts(res.steps, res.days, model.to_dict(), ref, cks[2], cfg.model_dump(mode="json"),
                            default_barn().model_dump(mode="json"), {"run_id": "estimator"}), res.days


def test_the_package_carries_the_learned_barn_with_its_uncertainty(parts):
    (_, docs), days = parts
    est = docs["estimator"]
    last = days.iloc[-1]
    for name in ("fan_capacity", "envelope_ua", "pad_efficiency", "thermal_mass", "herd"):
        assert est["factors"][name] == pytest.approx(last[f"est_f_{name}"], abs=1e-12)
        # the state is the prior of the next reading: one step's random walk wider than the day's
        assert last[f"est_sd_f_{name}"] <= est["sd"][name] <= 1.01 * last[f"est_sd_f_{name}"]
    assert docs["setd"]["content_version"] == 2


def test_the_edge_starts_from_the_package_and_goes_on_learning(parts):
    (tables, docs), _ = parts
    ctrl = EdgeController(EdgePolicy.from_parts(tables, docs), EdgeHerd(n_head=N_HEAD, mean_weight_kg=252.0))
    z0 = np.asarray(docs["estimator"]["state"]["z"], float)
    np.testing.assert_array_equal(ctrl.estimator.z_, z0)
    df = run_closed_loop(ctrl, weather("2016-02-01T20:30:00Z", 48, 4.0), n_head=N_HEAD, bw_kg=252.0)
    assert len(df) == 48 and not df["fallback"].any()
    st = ctrl.state()
    assert st.estimator is not None and not np.array_equal(np.asarray(st.estimator["z"]), z0)
    # the filter is in the state: a controller resumed from it continues exactly
    twin = EdgeController(EdgePolicy.from_parts(tables, docs), EdgeHerd(n_head=N_HEAD, mean_weight_kg=252.0),
                          state=EdgeState.from_dict(json.loads(json.dumps(st.to_dict()))))
    np.testing.assert_array_equal(twin.estimator.z_, np.asarray(st.estimator["z"]))
    np.testing.assert_array_equal(twin.estimator.P_, np.asarray(st.estimator["P"]))


def test_a_package_with_a_malformed_estimator_is_refused(parts):
    (tables, docs), _ = parts
    bad = json.loads(json.dumps(docs))
    bad["estimator"]["state"]["P"] = [[1.0]]
    with pytest.raises(PackageMismatch, match="estimator"):
        EdgePolicy.from_parts(tables, bad)
