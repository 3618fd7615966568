"""Candidate set: ramp limits, minimum dwell, hold row, bounds."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from models.control.candidates import ActuatorMemory, CandidateConfig, build_candidates
from models.control.command import I_COOL, I_HEAT, I_VENT

unit = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(unit, min_size=5, max_size=5), st.lists(st.floats(-1, 1), min_size=5, max_size=5))
def test_every_candidate_respects_ramp_limits_and_bounds(u_prev, shift):
    cfg = CandidateConfig()
    u_prev = np.array(u_prev)
    U = build_candidates(u_prev, cfg, prior_shift=np.array(shift))
    du = U - u_prev
    assert np.all(U >= 0.0) and np.all(U <= 1.0)
    for a in (I_VENT, I_HEAT, I_COOL):
        assert np.all(du[:, a] <= cfg.ramp_up[a] + 1e-12)
        assert np.all(-du[:, a] <= cfg.ramp_down[a] + 1e-12)


def test_hold_is_row_zero_and_lattice_spans_both_directions():
    cfg = CandidateConfig()
    u_prev = np.array([0.5, 0.5, 0.0, 0.55, 1.0])
    U = build_candidates(u_prev, cfg)
    assert np.array_equal(U[0], u_prev)
    assert U.shape == (cfg.n_candidates, 5)
    assert U[:, I_VENT].max() > 0.5 and U[:, I_VENT].min() < 0.5
    assert U[:, I_HEAT].max() > 0.5 and U[:, I_HEAT].min() < 0.5
    assert U[:, I_COOL].min() == 0.0  # cannot go below zero


def test_actuator_inside_min_dwell_is_frozen():
    cfg = CandidateConfig(min_dwell_steps=(3, 3, 3, 0, 0))
    mem = ActuatorMemory()
    u0 = np.array([0.3, 0.0, 0.0, 0.4, 0.0])
    u1 = u0.copy(); u1[I_VENT] = 0.5
    mem.update(u0, u1)  # vent just changed
    U = build_candidates(u1, cfg, steps_since_change=mem.steps_since_change)
    assert np.all(U[:, I_VENT] == 0.5)
    assert U[:, I_HEAT].max() > 0.0  # heat not frozen
    for _ in range(3):
        mem.update(u1, u1)
    U = build_candidates(u1, cfg, steps_since_change=mem.steps_since_change)
    assert len(np.unique(U[:, I_VENT])) > 1


def test_memory_tracks_direction_of_last_change():
    mem = ActuatorMemory()
    mem.update(np.zeros(5), np.array([0.2, 0, 0, 0, 0]))
    mem.update(np.array([0.2, 0, 0, 0, 0]), np.array([0.2, 0, 0, 0, 0]))
    assert mem.last_dir[I_VENT] == 1.0 and mem.steps_since_change[I_VENT] == 1


def test_with_levels_gives_requested_lattice_size():
    assert CandidateConfig.with_levels(3, 3, 3).n_candidates == 28
    assert CandidateConfig.with_levels(4, 4, 4).n_candidates == 65
