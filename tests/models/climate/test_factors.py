"""The factor scaling of the kernel constants (models/climate/factors.py) against the plant's
barn built from a scaled BarnSpec (models/engine/uncertainty.mismatched_spec): two independent
routes to the same barn."""

import numpy as np
import pytest

from models.climate import factors as fac
from models.climate import kernel as kn
from models.climate import simulator as sim
from models.climate.herd_load import HerdLoad
from models.climate.spec import load_barn_spec
from models.engine.plant import Plant
from models.engine.uncertainty import mismatched_spec

SPEC = load_barn_spec("config/barn_default.yaml")


@pytest.mark.parametrize("f", [
    {"fan_capacity": 0.82, "envelope_ua": 1.15, "pad_efficiency": 0.92, "thermal_mass": 0.85},
    {"fan_capacity": 1.3, "envelope_ua": 0.6, "pad_efficiency": 1.4, "thermal_mass": 1.2},
    {"fan_capacity": 0.5},
])
def test_scaled_constants_equal_the_scaled_barn(f):
    direct = fac.scaled_constants(SPEC, f)
    via_spec = kn.spec_constants(mismatched_spec(SPEC, f))
    np.testing.assert_allclose(direct, via_spec, rtol=1e-12, atol=0.0)


def test_the_unit_factors_are_the_barn_file():
    np.testing.assert_allclose(fac.scaled_constants(SPEC, {}), kn.spec_constants(SPEC), rtol=1e-14, atol=0.0)


def test_an_unmodelled_heat_warms_the_barn_by_it_over_the_heat_loss_coefficient():
    """At steady state a constant extra heat q raises T_in by q / (UA + G_vent) (the air and
    structure in series with ground: a little less): 10 kW on the heat loss of a closed winter
    barn gives well above a degree, and the flow carries it."""
    w = np.array([0.0, 80.0, 2.0, 0.0, 880.0])
    u = np.array([0.1, 0.0, 0.0, 0.2, 0.0])
    load = HerdLoad(120, 400.0, 1.2)
    x = sim.initial_state(w, SPEC, load, u)
    k = fac.scaled_constants(SPEC, {}, q_dist_w=10_000.0)
    x_d = x.copy()
    for _ in range(2000):
        x, fl0 = sim.step_row(x, u, w, load, SPEC)
        x_d, fl = sim.step_row(x_d, u, w, load, SPEC, constants=k)
    g = fl0[sim.FLOW_NAMES.index("q_env_w")], fl0[sim.FLOW_NAMES.index("q_vent_w")]
    assert fl[sim.FLOW_NAMES.index("q_dist_w")] == 10_000.0
    assert fl0[sim.FLOW_NAMES.index("q_dist_w")] == 0.0
    ua_vent = SPEC.ua_env_w_k + 0.1 * SPEC.fans.capacity_m3h / 3600.0 * 1.2 * 1006.0
    assert 0.5 * 10_000.0 / ua_vent < x_d[0] - x[0] < 10_000.0 / SPEC.ua_env_w_k
    assert all(np.isfinite(g))


def test_the_plant_herd_factor_scales_the_herd_co2():
    """CO2 above outdoor at steady state is production over ventilation: a herd 1.2x as
    productive raises it by 1.2x (same ventilation)."""
    w = np.array([10.0, 60.0, 2.0, 0.0, 880.0])
    u = np.array([0.3, 0.0, 0.0, 0.5, 0.0])
    load = HerdLoad(120, 400.0, 1.2)
    c_out = SPEC.air.co2_outdoor_ppm
    base, more = Plant(SPEC), Plant(SPEC, herd_factor=1.2)
    x0, x1 = base.initial_state(w, load, u), more.initial_state(w, load, u)
    for _ in range(500):
        x0, _ = base.step_row(x0, u, w, load)
        x1, _ = more.step_row(x1, u, w, load)
    assert (x1[3] - c_out) / (x0[3] - c_out) == pytest.approx(1.2, rel=0.03)
