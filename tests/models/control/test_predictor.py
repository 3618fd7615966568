"""Predictor adapter: same numbers as the climate API, QLPV and simulator both usable, vent need."""

import numpy as np

from models.control.command import Command, Guidance, Observation
from models.control.mpc_candidate import CandidateMPC
from models.control.predictor import ClimatePredictor


def _setup(spec, load, t_out=30.0):
    from models.climate import simulator as sim
    w = np.array([t_out, 30.0, 2.0, 600.0, 868.6])
    u0 = np.array([0.5, 0.0, 0.0, 0.55, 1.0])
    return sim, w, u0, sim.steady_state(u0, w, load, spec)


def test_prediction_matches_simulator_rollout_and_derived(spec, load):
    sim, w, _u0, x = _setup(spec, load)
    W = np.tile(w, (12, 1))
    U = np.random.default_rng(1).random((7, 12, 5))
    p = ClimatePredictor(spec).rollout(x, U, W, load)
    X, fl = sim.rollout(x, U, W, load, spec)
    d = sim.derived(X[:, 1:], W, spec)
    assert np.allclose(p.t_in_c, X[:, 1:, 0]) and np.allclose(p.co2_ppm, X[:, 1:, 3])
    assert np.allclose(p.rh_pct, d["rh_in_pct"]) and np.allclose(p.thi, d["thi_in"])
    assert np.allclose(p.energy_kwh[..., 0], fl.e_fan_kwh) and np.allclose(p.energy_kwh[..., 1], fl.fuel_kwh)


def test_decide_works_with_simulator_and_qlpv_predictors(spec, load):
    """Hot afternoon, barn above band: both predictors make the MPC add ventilation/cooling."""
    _sim, w, _u0, x = _setup(spec, load, t_out=33.0)
    prev = Command.from_array(np.array([0.3, 0.0, 0.0, 0.37, 1.0]))
    obs = Observation(0.0, x, w, np.tile(w, (12, 1)), prev, load=load, t_in_c=float(x[0]),
                      co2_ppm=float(x[3]), hour_local=15.0)
    for kind in ("mechanistic", "qlpv"):
        m = CandidateMPC(ClimatePredictor(spec, kind))
        c = m.decide(obs, Guidance())
        assert c.u_vent + c.u_cool > prev.u_vent + prev.u_cool, kind
        assert c.is_valid()


def test_vent_need_grows_when_co2_is_above_target(spec, load):
    _sim, w, _u0, x = _setup(spec, load, t_out=0.0)
    pr = ClimatePredictor(spec)
    prev = Command(0.2, 0, 0, 0.28, 0)
    lo = Observation(0.0, x, w, np.tile(w, (12, 1)), prev, load=load, co2_ppm=1500.0)
    hi = Observation(0.0, x, w, np.tile(w, (12, 1)), prev, load=load, co2_ppm=2920.0)
    n_lo, n_hi = pr.vent_need(lo), pr.vent_need(hi)
    assert 0.1 <= n_lo < 0.3
    # steady-state balance: 0.2 x (2920 - 420) / (2500 - 420) = 0.240
    assert np.isclose(n_hi, max(n_lo, 0.2 * 2500 / 2080), rtol=1e-6)


def test_the_qlpv_predictor_plans_from_the_estimate_under_uncertainty(spec):
    """B3 with the QLPV surrogate under the evaluation's uncertainty: the barn estimator runs (its
    factors are recorded) and the MPC plans from the estimated state on the surrogate's own barn,
    which takes no calibrated kernel constants (the mechanistic predictor does)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from _episode_growth_standin import synthetic_weather

    from models.episode import EpisodeConfig, run_episode
    from models.episode.config import uncertainty_fields
    from models.growth.barn_mode import DEFAULT_DIET_PROGRAM

    cfg = EpisodeConfig(n_days=2, growth={"diet_program": DEFAULT_DIET_PROGRAM}, start_date="2016-07-10", scenario="B3", qlpv_predictor=True,
                        n_vent_levels=3, n_heat_levels=2, n_cool_levels=2, horizon_steps=3,
                        **uncertainty_fields("uncertain"))
    assert cfg.use_estimator
    res = run_episode(synthetic_weather(cfg.start_date, cfg.n_days), None, None, cfg)
    assert len(res.days) == 2
    assert np.isfinite(res.days["est_f_fan_capacity"]).all()
    assert not ClimatePredictor(spec, "qlpv").calibrates and ClimatePredictor(spec).calibrates
