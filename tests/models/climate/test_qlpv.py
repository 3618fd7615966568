"""QLPV surrogate: stored as data, same rollout contract, and its error bounds vs the mechanistic model.

The bounds were set after measuring the shipped model on held-out weather (see
data/climate/qlpv_default.json) with a margin of about 2x; here the errors are recomputed on a
fresh, differently seeded draw and must stay below them.
"""

import hashlib
import json

import numpy as np
import pytest

from models.climate import qlpv
from models.climate.simulator import HerdLoad, initial_state
from models.climate.spec import default_barn_path


@pytest.fixture(scope="module")
def model():
    return qlpv.default_model()


@pytest.fixture(scope="module")
def errors(model, spec, qazvin_W_heldout):
    data = qlpv.simulate_dataset(spec, qazvin_W_heldout, seed=777, n_windows=8)
    return qlpv.prediction_errors(model, spec, data)


def test_coefficients_are_plain_arrays_with_provenance(model):
    path = qlpv.default_model_path()
    with np.load(path, allow_pickle=False) as z:  # would raise if anything were pickled
        assert z["theta"].shape == (qlpv.N_CELLS, qlpv.N_FEAT, 4)
        assert np.all(np.isfinite(z["theta"]))
    meta = json.loads(path.with_suffix(".json").read_text())
    for key in ("weather", "train_period_utc", "seed", "barn_spec_sha256", "errors_vs_mechanistic_test"):
        assert key in meta


def test_shipped_model_was_identified_for_the_current_default_barn(model):
    sha = hashlib.sha256(default_barn_path().read_bytes()).hexdigest()
    assert model.meta["barn_spec_sha256"] == sha, "config/barn_default.yaml changed: run data/climate/build_qlpv.py"


def test_one_step_and_one_hour_errors_overall(errors):
    a = errors["all"]
    assert a["n_1h"] > 500
    assert a["rmse_1step_t_in_k"] < 0.08
    assert a["rmse_1h_t_in_k"] < 0.25
    assert a["p95_1h_t_in_k"] < 0.3
    assert a["rmse_1h_w_gkg"] < 0.4
    assert a["rmse_1h_co2_ppm"] < 80.0
    assert a["rmse_1step_co2_ppm"] < 20.0


def test_one_hour_error_bound_in_every_rho_cell(errors):
    cells = {k: v for k, v in errors.items() if k not in ("all", "envelope") and v["n_1h"] >= 20}
    assert len(cells) >= 12
    for label, v in cells.items():
        assert v["p95_1h_t_in_k"] < 0.8, label
        assert v["rmse_1step_t_in_k"] < 0.15, label


def test_same_rollout_contract_as_mechanistic(model, spec):
    load = HerdLoad(120, 450.0, 1.3)
    rng = np.random.default_rng(0)
    U = rng.random((16, 12, 5))
    W = np.tile([31.0, 25.0, 2.0, 600.0, 866.0], (12, 1))
    x0 = initial_state(W[0], spec, load, U[0, 0])
    X, flows = qlpv.rollout(x0, U, W, load, spec)
    assert X.shape == (16, 13, 4)
    # energy and water are state-independent: identical to the mechanistic rollout's
    from models.climate.simulator import rollout as mech_rollout

    _, mflows = mech_rollout(x0, U, W, load, spec)
    for name in ("e_fan_kwh", "e_heat_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh", "water_l"):
        assert getattr(flows, name).shape == (16, 12)
        assert np.allclose(getattr(flows, name), getattr(mflows, name), rtol=1e-12, atol=1e-12), name
    assert np.isnan(flows.q_herd_w).all()
    assert np.allclose(X[:, 0], x0)
    X2, _ = model.rollout(x0, U, np.broadcast_to(W, (16, 12, 5)), load, spec)
    assert np.allclose(X, X2, atol=1e-9)
    with pytest.raises(ValueError, match="dt_s"):
        model.rollout(x0, U, W, load, spec, dt_s=60.0)


def test_qlpv_follows_the_mechanistic_response_to_ventilation(model, spec):
    """Direction check: more ventilation on a hot afternoon cools the barn and lowers CO2 in both."""
    from models.climate.simulator import rollout

    load = HerdLoad(120, 550.0, 1.2)
    W = np.tile([30.0, 25.0, 2.0, 700.0, 866.0], (12, 1))
    U = np.zeros((2, 12, 5))
    U[:, :, 3] = 1.0
    U[0, :, 0], U[1, :, 0] = 0.3, 1.0
    x0 = initial_state(W[0], spec, load, U[0, 0])
    Xm, _ = rollout(x0, U, W, load, spec)
    Xq, _ = model.rollout(x0, U, W, load, spec)
    for X in (Xm, Xq):
        assert X[1, -1, 0] < X[0, -1, 0] and X[1, -1, 3] < X[0, -1, 3]
    assert np.abs(Xq[:, -1, 0] - Xm[:, -1, 0]).max() < 0.5


def test_one_hour_errors_inside_the_operating_envelope(errors):
    """Start states with T_in <= 40 degC and CO2 <= 5000 ppm (the random excitation also seals hot
    barns with the heater on; those states are reported under 'all')."""
    e = errors["envelope"]
    assert e["n_1h"] > 500
    assert e["rmse_1h_t_in_k"] < 0.12
    assert e["max_1h_t_in_k"] < 1.2
    assert e["rmse_1h_co2_ppm"] < 60.0
    assert e["rmse_1h_w_gkg"] < 0.3


def test_transition_matrices_are_not_unstable_inside_each_cell(model):
    """Spectral radius of I + A(rho) over each cell's own outdoor-temperature band, nu in 0..1 and
    its herd-load range: the mechanistic model is strictly stable (slowest mode, the structure node,
    ~0.99 per 5 min); the fit may sit marginally above 1 when the fans are off (few samples), which
    over a 1-2 h MPC horizon is harmless (1.005^24 = 1.13) but rules out long free-running use."""
    na = qlpv.N_SCHED * 4
    edges = (-20.0, *qlpv.T_OUT_EDGES_C, 42.0)
    q_band = {0: (0.3, 0.55), 1: (0.5, 0.9), 2: (0.7, 1.15), 3: (0.85, 1.4)}  # 100 kW, per mass band
    worst = 0.0
    for c in range(qlpv.N_CELLS):
        it, im = divmod(c, len(qlpv.MASS_EDGES_KG) + 1)
        A = model.theta[c, :na, :].reshape(4, qlpv.N_SCHED, 4)
        for nu in np.linspace(0, 1, 6):
            for qh in np.linspace(*q_band[im], 3):
                for t_o in np.linspace(edges[it], edges[it + 1], 3):
                    s = np.array([1.0, nu, nu * nu, qh, t_o / 10.0])
                    m = np.eye(4) + np.einsum("m,imj->ij", s, A)
                    worst = max(worst, float(np.abs(np.linalg.eigvals(m)).max()))
    assert worst < 1.005


def test_compiled_shared_path_equals_the_general_numpy_path(model, spec, qazvin_W_heldout):
    """Weather shared by all candidates takes the compiled loop; the same weather repeated per
    candidate takes the general numpy path (per-candidate coefficient gather): same states."""
    rng = np.random.default_rng(11)
    n, h = 30, 12
    W = qazvin_W_heldout[2000:2000 + h]
    U = rng.uniform(0, 1, (n, h, 5))
    load = HerdLoad(120, 420.0, 1.2, None, 1.05)
    x0 = initial_state(W[0], spec, load, U[0, 0])
    X_shared, _ = model.rollout(x0, U, W, load, spec)
    X_general, _ = model.rollout(x0, U, np.repeat(W[None], n, axis=0), load, spec)
    np.testing.assert_allclose(X_shared, X_general, rtol=1e-10, atol=1e-12)
