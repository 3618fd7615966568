"""The learners' reward under the EUR objective: the day's realised bio-economic cost per head,
checked against hand arithmetic at the eu prices of config/prices.yaml."""

import numpy as np
import pytest

from models.control.bioeconomic import realised_cost_eur_head
from models.control.prices import price_scenario

SPD, DT = 288, 300.0
HOURS = np.arange(SPD) * DT / 3600.0
EU = price_scenario("eu")


def _cost(herd, fan=0.0, fuel=0.0, cool=0.0, light=0.0, water=0.0, thi=60.0, prices=EU, n_head=120):
    e = np.tile([fan, fuel, cool, light], (SPD, 1))
    return realised_cost_eur_head(e, HOURS, np.full(SPD, water), np.full(SPD, thi), herd, prices, n_head, DT)


TN = {"adg_kg": 1.3, "dmi_kg": 8.0, "adg_tn_kg_d": 1.3, "dmi_tn_kg_d": 8.0}


def test_a_thermoneutral_day_without_energy_costs_nothing():
    assert _cost(TN) == 0.0


def test_energy_and_water_at_the_tariff_per_head():
    # 0.1 kWh of fan electricity and 0.2 kWh of fuel per step, 1 l of pad water per step
    got = _cost(TN, fan=0.1, fuel=0.2, water=1.0)
    want = SPD * (0.1 * EU.electricity_eur_kwh + 0.2 * EU.fuel_eur_kwh + 1.0 * EU.water_eur_m3 / 1000.0) / 120
    assert got == pytest.approx(want, rel=1e-12)


def test_half_the_thermoneutral_gain_loses_half_the_days_gain_value_and_fixed_cost_less_the_feed_saved():
    herd = {**TN, "adg_kg": 0.65, "dmi_kg": 7.0}
    want = (EU.live_weight_eur_kg * 1.3 + EU.fixed_eur_head_day) * 0.5 - EU.feed_eur_kg_dm * 1.0
    assert _cost(herd) == pytest.approx(want, rel=1e-12)


def test_every_hour_at_thi_72_or_above_costs_the_welfare_price():
    assert _cost(TN, thi=72.0) == pytest.approx(24.0 * EU.welfare_eur_head_h, rel=1e-12)
    assert _cost(TN, thi=71.99) == 0.0
    # and every THI unit above 72 another welfare price per hour: 24 h at 74.5 = 24 x 3.5
    assert _cost(TN, thi=74.5) == pytest.approx(24.0 * 3.5 * EU.welfare_eur_head_h, rel=1e-12)


def test_no_growth_term_without_a_thermoneutral_gain():
    assert _cost({**TN, "adg_tn_kg_d": 0.0, "adg_kg": -0.2}) == 0.0


def test_subsidised_energy_costs_less_than_eu_energy():
    sub = price_scenario("subsidised")
    assert _cost(TN, fan=0.1, prices=sub) < _cost(TN, fan=0.1)
