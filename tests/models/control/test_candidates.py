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


_SPECIAL = [0.0, -0.0, 1.0, np.nan, np.inf, -np.inf, 0.2, 0.25, 0.5, 1e-17, 0.999999, 0.005, 0.015, -0.3, 1.4]
_CONFIGS = [CandidateConfig(), CandidateConfig.with_levels(3, 3, 3), CandidateConfig(quantum=0.0),
            CandidateConfig.with_levels(7, 1, 2, min_dwell_steps=(0, 0, 0, 3, 0)),
            CandidateConfig(ramp_up=(0.0,) * 5, ramp_down=(1.0,) * 5, damper_min=0.0)]


def _bits(a):
    return np.ascontiguousarray(a, float).view(np.uint64)


def test_compiled_lattice_equals_the_numpy_lattice_bit_for_bit():
    """build_candidates (compiled) against build_candidates_array, its numpy reference: random
    commands with NaN, infinities, signed zeros, bounds and quantum ties, frozen actuators, priors
    and light levels; every value the same bit pattern (the MPC's decisions depend on them)."""
    from models.control.candidates import build_candidates_array

    rng = np.random.default_rng(7)
    for cfg in _CONFIGS:
        for t in range(1500):
            u = rng.uniform(-0.2, 1.2, 5)
            pick = rng.random(5) < 0.35
            u[pick] = rng.choice(_SPECIAL, pick.sum())
            ssc = rng.integers(0, 5, 5) if t % 5 else None
            shift = None
            if t % 3:
                shift = np.zeros(5)
                shift[:2] = rng.choice([0.0, -0.0, 0.04, -0.1, 0.1, 0.013, 0.005], 2)
            light = (None, 0.0, 1.0, 0.7)[t % 4]
            got = build_candidates(u, cfg, ssc, shift, light)
            want = build_candidates_array(u, cfg, ssc, shift, light)
            assert got.shape == want.shape == (cfg.n_candidates, 5)
            np.testing.assert_array_equal(_bits(got), _bits(want))


def test_compiled_memory_update_equals_the_numpy_rule():
    """ActuatorMemory.update (compiled) against the rule written in numpy here: |du| > eps
    restarts the count and takes sign(du), otherwise the count goes on and the direction stays
    (NaN and changes at exactly eps included)."""
    rng = np.random.default_rng(11)
    for _ in range(3000):
        m = ActuatorMemory()
        ssc0, dir0 = rng.integers(0, 10, 5).astype(np.int64), rng.choice([-1.0, 0.0, 1.0], 5)
        m.steps_since_change, m.last_dir = ssc0.copy(), dir0.copy()
        u_old, u_new = rng.uniform(0, 1, 5), rng.uniform(0, 1, 5)
        same = rng.random(5) < 0.5
        u_new[same] = u_old[same] + rng.choice([0.0, 0.01, -0.01, 0.0100001, np.nan, 1e-3], same.sum())
        m.update(u_old, u_new)
        du = u_new - u_old
        moved = np.abs(du) > 0.01
        np.testing.assert_array_equal(m.steps_since_change, np.where(moved, 0, ssc0 + 1))
        assert m.steps_since_change.dtype == np.int64
        np.testing.assert_array_equal(_bits(m.last_dir), _bits(np.where(moved, np.sign(du), dir0)))
