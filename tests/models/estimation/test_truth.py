"""The plant's truth never reaches the estimator or the controller: only sensors, commands and
weather (the issue's decision; a test fails if plant_f_* or the true state gets to them)."""

import ast
from pathlib import Path

import numpy as np
import pytest

from models.control.mpc_candidate import CandidateMPC

REPO = Path(__file__).resolve().parents[3]
#: what carries the plant's truth: its factors, the mismatched barn, the plant itself
TRUTH = {"draw_mismatch", "mismatched_spec", "uncertainty_record", "Plant", "plant_factors"}


@pytest.mark.parametrize("package", ["models/estimation", "models/control"])
def test_no_estimator_or_controller_module_names_the_truth(package):
    used = set()
    for path in (REPO / package).glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Name | ast.alias):
                used.add(node.id if isinstance(node, ast.Name) else node.name.split(".")[-1])
            elif isinstance(node, ast.Attribute):
                used.add(node.attr)
            elif isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("plant_f_"):
                used.add(node.value)
    assert not (used & TRUTH), f"{package} names the plant's truth: {sorted(used & TRUTH)}"


def test_the_controller_sees_the_estimate_not_the_plant(monkeypatch, short_uncertain_episode):
    """Every observation the MPC decides on carries the estimate, no true values, and the state
    it plans from is the estimate's (not the plant's)."""
    seen = []
    decide = CandidateMPC.decide

    def spy(self, observation, guidance=None):
        seen.append(observation)
        return decide(self, observation, guidance)

    monkeypatch.setattr(CandidateMPC, "decide", spy)
    ep, st = short_uncertain_episode()
    assert ep.estimator is not None and ep.estimator.spec is ep.spec and ep.spec is not ep.plant_spec
    plan = ep.start_day(st, 1)
    ep.run_day(st, plan)
    assert len(seen) == ep.cfg.steps_per_day
    for obs in seen[1:]:
        assert "true" not in obs.extra
        est = obs.extra["estimate"]
        np.testing.assert_array_equal(obs.x, est.x)
    assert any(abs(o.x[1] - o.extra["reading"]["t_in_c"]) > 1e-9 for o in seen[1:])


@pytest.fixture
def short_uncertain_episode():
    """A 1-day 48-step B3 episode of 40 head in warm synthetic weather under the evaluation's
    uncertainty (plant mismatch, sensor bias and noise, forecast)."""
    import sys

    sys.path.insert(0, str(REPO / "tests" / "models"))
    from _episode_growth_standin import StandinGrowth, synthetic_weather

    from models.episode import EpisodeConfig
    from models.episode.loop import Episode

    def make():
        cfg = EpisodeConfig(n_days=1, n_head=40, start_date="2016-07-10", scenario="B3", steps_per_day=48,
                            n_vent_levels=3, n_heat_levels=2, n_cool_levels=1, horizon_steps=3,
                            seed=4).with_uncertainty("uncertain")
        ep = Episode(synthetic_weather("2016-07-10", 1, t_mean_c=28.0, steps_per_day=48), None, None, cfg,
                     growth=StandinGrowth(40))
        return ep, ep.initial_state()
    return make
