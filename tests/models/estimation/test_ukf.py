"""The compiled UKF (models/estimation/ukf.py) against filterpy's UnscentedKalmanFilter, the
reference implementation, on the same barn model, sigma points and noise."""

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

from models.climate import factors as fac
from models.climate import kernel as kn
from models.climate.herd_load import HerdLoad, herd_prefactor_w
from models.climate.spec import load_barn_spec
from models.estimation import ukf
from models.estimation.estimator import _initial_z, _noise, estimator_params

SPEC = load_barn_spec("config/barn_default.yaml")
LO, HI = fac.FACTOR_RANGE


def _model():
    k0, aux = kn.spec_constants(SPEC), fac.nominal_aux(SPEC)
    load = HerdLoad(120, 450.0, 1.2)
    return k0, aux, float(herd_prefactor_w(load))


def _fx(k0, aux, pref, u, w):
    bufs = (np.empty(kn.N_K), np.empty(5), np.empty(4), np.empty(4), np.empty(kn.N_FLOWS))

    def fx(z, dt):
        out = np.empty(ukf.N_Z)
        ukf._propagate(np.asarray(z, float), u, w, k0, aux, pref, False, dt, LO, HI, *bufs, out)
        return out
    return fx


def test_the_compiled_filter_is_filterpys():
    k0, aux, pref = _model()
    Q, _, P0 = _noise(estimator_params(), 300.0)
    R = np.diag([0.3 ** 2, 2.0 ** 2, 50.0 ** 2])
    w = np.array([31.0, 25.0, 2.0, 650.0, 880.0])
    p_pa = w[4] * 100.0
    z = _initial_z(np.array([28.0, 45.0, 1500.0]), p_pa)
    ref = UnscentedKalmanFilter(ukf.N_Z, 3, 300.0, lambda zz: ukf.measure(np.asarray(zz, float), p_pa), None,
                                MerweScaledSigmaPoints(ukf.N_Z, alpha=1.0, beta=2.0, kappa=0.0))
    ref.x, ref.P, ref.Q, ref.R = z.copy(), P0.copy(), Q.copy(), R.copy()
    P = P0.copy()
    rng = np.random.default_rng(7)
    for i in range(12):
        u = np.array([0.4 + 0.05 * i, 0.0, 0.5 if i > 5 else 0.0, 0.6, 0.0])
        ref.fx = _fx(k0, aux, pref, u, w)
        ref.predict()
        z, P, Y = ukf.predict(z, P, Q, u, w, k0, aux, pref, False, 300.0, LO, HI)
        np.testing.assert_allclose(z, ref.x, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(P, ref.P, rtol=1e-7, atol=1e-10)
        y = np.array([28.5, 44.0, 1450.0]) + rng.normal(0, [0.3, 2.0, 50.0])
        ref.update(y)
        z, P, _nu, S = ukf.correct(z, P, Y, y, R, p_pa)
        np.testing.assert_allclose(z, ref.x, rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(P, ref.P, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(S, ref.S, rtol=1e-9)


def test_a_missing_reading_leaves_its_row_out():
    """Without a CO2 reading the update uses T and RH alone: the CO2 state moves only through its
    correlation with them, and its innovation is NaN."""
    k0, aux, pref = _model()
    Q, _, P0 = _noise(estimator_params(), 300.0)
    R = np.diag([0.09, 4.0, 2500.0])
    w = np.array([20.0, 40.0, 2.0, 300.0, 880.0])
    z = _initial_z(np.array([22.0, 50.0, 1200.0]), w[4] * 100.0)
    u = np.array([0.3, 0.0, 0.0, 0.5, 0.0])
    zp, P, Y = ukf.predict(z, P0, Q, u, w, k0, aux, pref, False, 300.0, LO, HI)
    _z1, P1, nu, _S = ukf.correct(zp, P, Y, np.array([22.5, 50.0, np.nan]), R, w[4] * 100.0)
    assert np.isnan(nu[2]) and np.isfinite(nu[:2]).all()
    assert P1[3, 3] <= P[3, 3] + 1e-9
    z2, _P2, nu2, _ = ukf.correct(zp, P, Y, np.full(3, np.nan), R, w[4] * 100.0)
    np.testing.assert_array_equal(z2, zp)
    assert np.isnan(nu2).all()


def test_an_unexcited_factor_grows_uncertain_within_its_cap():
    """Pads off: nothing tells the pad efficiency; its variance grows by the random walk and
    stops at the prior, and its estimate stays put."""
    k0, aux, pref = _model()
    p = estimator_params()
    Q, cap, P0 = _noise(p, 300.0)
    i = ukf.Z_F0 + fac.FACTOR_NAMES.index("pad_efficiency")
    P = P0.copy()
    P[i, i] = cap[i] - 20 * 288 * Q[i, i]      # 20 days of random walk below the cap
    z = _initial_z(np.array([10.0, 60.0, 2000.0]), 88000.0)
    w = np.array([5.0, 70.0, 2.0, 0.0, 880.0])
    u = np.array([0.2, 0.0, 0.0, 0.3, 0.0])
    grown = []
    for _ in range(288 * 40):
        z, P, _Y = ukf.predict(z, P, Q, u, w, k0, aux, pref, False, 300.0, LO, HI)
        P = ukf.bound_covariance(P, cap)
        grown.append(P[i, i])
    assert grown[288 * 10] > grown[0]            # it grows while below the cap
    assert abs(z[i] - 1.0) < 1e-9
    assert P[i, i] == np.float64(cap[i]) or abs(P[i, i] - cap[i]) < 1e-12
