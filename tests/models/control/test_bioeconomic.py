"""The bio-economic objective: each EUR term against its definition, its signs, and the closed
loop on real Qazvin days against the source paper's objective and the barn's pad rules."""

from itertools import pairwise
from types import SimpleNamespace

import numpy as np
import pytest
from test_interlock_closed_loop import STEPS_PER_H, hot_day_cold_night

from models.climate.simulator import HerdLoad
from models.control.bioeconomic import GrowthPricer, growth_and_welfare_eur, water_eur
from models.control.command import I_COOL, I_HEAT, Guidance
from models.control.cost import Tariff, energy_cost
from models.control.factory import make_controller
from models.control.prices import SCENARIO_NAMES, price_scenario
from models.engine.run import run_closed_loop
from models.growth.response import growth_response

G = Guidance()
DT_S = 300.0


def _pred(t_c, rh_pct=50.0, air_ms=0.5, thi=60.0, n=3, h=12, water_l=0.0):
    full = lambda v: np.full((n, h), float(v))
    return SimpleNamespace(t_in_c=full(t_c), rh_pct=full(rh_pct), air_ms=full(air_ms), thi=full(thi),
                           water_l=full(water_l))


def test_pricer_equals_the_growth_response():
    """The weight slice and trilinear lookup equal the growth response's own interpolation."""
    rng = np.random.default_rng(1)
    t, rh, air = rng.uniform(-15, 42, 400), rng.uniform(10, 100, 400), rng.uniform(0.05, 3.0, 400)
    for bw in (180.0, 451.3, 640.0):
        fa, fd = GrowthPricer(bw).fractions(t, rh, air)
        ra, rd = growth_response(bw, t, rh, air)[:2]
        np.testing.assert_allclose(fa, ra, atol=1e-9)
        np.testing.assert_allclose(fd, rd, atol=1e-9)


@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_growth_term_is_the_margin_lost_against_thermoneutral_growth(scenario):
    """A thermoneutral horizon costs nothing; a hot one costs (p_lw ADG_tn + fixed)(1 - f_ADG)
    - p_feed DMI_tn (1 - f_DMI) per head-day, and heat stress never pays at any scenario's
    prices (gain falls faster than intake)."""
    pr, n_head, h = price_scenario(scenario), 120.0, 12
    pricer = GrowthPricer(G.herd_bw_kg)
    neutral, _ = growth_and_welfare_eur(_pred(18.0, h=h), pricer, G, pr, n_head, DT_S)
    np.testing.assert_allclose(neutral, 0.0, atol=1e-9)
    hot, _ = growth_and_welfare_eur(_pred(32.0, h=h), pricer, G, pr, n_head, DT_S)
    fa, fd = (float(v) for v in growth_response(G.herd_bw_kg, 32.0, 50.0, 0.5)[:2])
    per_head_day = ((pr.live_weight_eur_kg * G.adg_tn_kg_d + pr.fixed_eur_head_day) * (1 - fa)
                    - pr.feed_eur_kg_dm * G.dmi_tn_kg_d * (1 - fd))
    np.testing.assert_allclose(hot, n_head * per_head_day * h * DT_S / 86400.0, rtol=1e-9)
    assert per_head_day > 0.0


def test_cold_below_the_lower_critical_temperature_costs_feed():
    """Below the LCT the bull eats more to keep its gain: the cost is the extra feed."""
    pr = price_scenario("eu")
    cold, _ = growth_and_welfare_eur(_pred(-10.0), GrowthPricer(G.herd_bw_kg), G, pr, 1.0, DT_S)
    fa, fd = (float(v) for v in growth_response(G.herd_bw_kg, -10.0, 50.0, 0.5)[:2])
    assert fd > 1.0 and abs(fa - 1.0) < 0.02
    assert np.all(cold > 0.0)


def test_welfare_counts_head_hours_at_thi_72_and_the_thi_units_above_and_water_its_litres():
    """An hour at THI 73 is 1 + (73 - 72) = 2 welfare units a head; at 72 one; below none."""
    pr = price_scenario("eu")
    p = _pred(24.0, thi=73.0, h=12, water_l=10.0)
    p.thi[1, 6:] = 71.0   # candidate 1: half the horizon below 72
    p.thi[2, :] = 72.0    # candidate 2: at the threshold
    _, welfare = growth_and_welfare_eur(p, GrowthPricer(G.herd_bw_kg), G, pr, 120.0, DT_S)
    np.testing.assert_allclose(welfare, 120 * pr.welfare_eur_head_h * np.array([2.0, 1.0, 1.0]))
    np.testing.assert_allclose(water_eur(p, pr), 120.0 * pr.water_eur_m3 / 1000.0)


def test_energy_is_priced_by_kind_at_the_scenario_tariff():
    pr = price_scenario("subsidised")
    e = np.zeros((2, 12, 4))
    e[0, :, 0] = 1.0   # 12 kWh of fan electricity
    e[1, :, 1] = 1.0   # 12 kWh of heater fuel
    cost, _ = energy_cost(e, Tariff(pr.electricity_eur_kwh, pr.fuel_eur_kwh, 1.0, 23.0, 7.0), np.zeros(12))
    np.testing.assert_allclose(cost, [12 * pr.electricity_eur_kwh, 12 * pr.fuel_eur_kwh])


@pytest.fixture(scope="module")
def eur_runs(spec, load, weather_of):
    """B0 (the climate computer), B1 and the bio-economic MPC at EU prices, and the paper MPC,
    on the 1.5 real summer and winter days."""
    out = {}
    for season in ("summer", "winter"):
        W, hours = weather_of(season)
        for name, objective in (("b0", "bioeconomic"), ("b0-thermostat", "paper"), ("b1", "bioeconomic"),
                                ("mpc", "bioeconomic"), ("mpc-paper", "paper")):
            ctrl = make_controller(name.split("-paper")[0], spec, objective=objective)
            out[season, name] = run_closed_loop(ctrl, W, load, spec, G, hours_local=hours)
            out[season, name]["W"] = W
    return out


def test_bioeconomic_mpc_heats_less_than_the_paper_band_in_winter(spec, weather_of):
    """A half-stocked barn (60 calves of 150 kg) in the real January days: the paper's 10-20 degC band calls for
    heat; the EUR objective buys less heater fuel (their LCT, 5 degC here, is a limit, the band
    is not) and keeps T above the LCT."""
    from models.climate.simulator import HerdLoad

    W, hours = weather_of("winter")
    calves = HerdLoad(60, 150.0, 1.0)
    g = Guidance(herd_bw_kg=150.0, adg_tn_kg_d=1.0, dmi_tn_kg_d=4.0)
    r = {obj: run_closed_loop(make_controller("mpc", spec, objective=obj), W, calves, spec, g, hours_local=hours)
         for obj in ("bioeconomic", "paper")}
    fuel = {k: v["e_kwh"][:, I_HEAT].sum() for k, v in r.items()}
    assert fuel["paper"] > 0.0, fuel   # the band does call for heat on these days
    assert fuel["bioeconomic"] < 0.5 * fuel["paper"], fuel
    assert r["bioeconomic"]["t_in_c"].min() >= g.tnz_low_c - 1.0


def test_every_eur_controller_keeps_the_welfare_limits(eur_runs):
    for (season, name), r in eur_runs.items():
        assert r["co2_ppm"].max() <= 3000.0, (season, name)
        assert r["thi_in"].max() < 79.0, (season, name)


#: asks for heater and pad at once on every step: only the safety filter's interlock separates them
BOTH = "constant:vent=0.1,heat=0.5,cool=0.5,damper=0.37,light=1"


@pytest.mark.parametrize("name", ["mpc", BOTH])
def test_eur_controllers_heat_and_cool_on_the_swing_but_never_at_once(spec, name):
    """The hot-afternoon/cold-front trace of test_interlock_closed_loop.py with 20 calves of 80 kg
    and a 10 degC lower critical temperature (young calves: NRC (2001), Nutrient Requirements of
    Dairy Cattle, 7th ed., ch. 11, doi:10.17226/9825), so the EUR objective pays for heat at night:
    the bio-economic MPC, and a command asking for both that the barn's pad-rule filter must
    resolve, each heat and cool for at least an hour and never at once."""
    W, hours = hot_day_cold_night()
    g = Guidance(herd_bw_kg=80.0, adg_tn_kg_d=0.7, dmi_tn_kg_d=2.2, tnz_low_c=10.0)
    r = run_closed_loop(make_controller(name, spec, objective="bioeconomic"), W, HerdLoad(20, 80.0, 0.7), spec, g,
                        hours_local=hours)
    heating, cooling = r["u"][:, I_HEAT] > 0, r["u"][:, I_COOL] > 0
    assert heating.sum() >= STEPS_PER_H and cooling.sum() >= STEPS_PER_H, (heating.sum(), cooling.sum())
    assert not np.any(heating & cooling), np.flatnonzero(heating & cooling)[:10]


def _runs_of(on: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True."""
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    return list(zip(edges[::2], edges[1::2] - edges[::2]))


def test_pads_follow_the_barn_pad_rules(spec, eur_runs):
    """The barn file's pad actuator (config/barn_default.yaml ``actuators.cool``), for every
    controller the plant's actuators follow: never wet below its outdoor lockout temperature or
    wet-bulb depression; once on, at least its minimum run (unless the weather locks it out or a
    safety break lifts it); once off, its drying time before the next start (unless a safety
    break). Steps: whole 5-minute steps covering each time."""
    import math

    from models.climate.psychrometrics import humidity_ratio, wet_bulb_fast

    pad = spec.actuators.cool
    min_run, drying = math.ceil(pad.min_on_s / DT_S), math.ceil(pad.min_off_s / DT_S)
    assert min_run >= 2 and drying >= 6   # the barn file's 10 min run and 30 min drying
    for name in ("b0", "b0-thermostat", "b1", "mpc"):
        assert not np.any(eur_runs["winter", name]["u"][:, I_COOL] > 0), name
        r = eur_runs["summer", name]
        W, on = r["W"], r["u"][:, I_COOL] > 0
        assert on.any(), name   # the hot days do call for pads
        t_wb = wet_bulb_fast(W[:, 0], humidity_ratio(W[:, 0], W[:, 1], W[:, 4] * 100.0), W[:, 4] * 100.0)
        locked = (W[:, 0] < pad.lockout_t_out_c) | (W[:, 0] - t_wb < pad.lockout_depression_k)
        assert not np.any(on & locked), name
        brk = r["recorder"].columns()["safety_break"] > 0
        runs = _runs_of(on)
        for s0, n0 in runs:
            end = s0 + n0
            if n0 < min_run and end < len(on):
                assert locked[end] or brk[end], (name, s0, n0)
        for (s0, n0), (s, _) in pairwise(runs):
            assert s - (s0 + n0) >= drying or brk[s], (name, s0 + n0, s)


def test_climate_computer_switches_its_pad_less_than_the_thermostat(eur_runs):
    """B0's pad hysteresis (on 25, off 23 degC, minimum run and drying) against the staged
    thermostat's narrow band: fewer pad starts on the same summer days."""
    starts = {n: len(_runs_of(eur_runs["summer", n]["u"][:, I_COOL] > 0)) for n in ("b0", "b0-thermostat")}
    assert starts["b0"] < starts["b0-thermostat"], starts


def test_dearer_growth_buys_more_cooling(spec, load, weather_of):
    """A live-weight price ten times higher makes the bio-economic MPC spend more on cooling a
    hot day and keeps the herd cooler: fewer THI degree-hours above 72, the severity of the heat
    stress (a count of steps at THI >= 72 flips with the phase of the hysteresis band's held
    moves on a single day). The welfare shadow price is off in both runs, so that only the growth
    price differs (with it, the heat load's price alone already buys full cooling on this day)."""
    from dataclasses import replace

    from models.control.mpc_candidate import MPCParams

    W, hours = weather_of("summer", days=1.0)
    base = price_scenario("eu").model_copy(update={"welfare_eur_head_h": 0.0})
    res = {}
    for k, pr in (("eu", base), ("dear", base.model_copy(update={"live_weight_eur_kg": 10 * base.live_weight_eur_kg}))):
        ctrl = make_controller("mpc", spec, mpc_params=replace(MPCParams(), prices=pr))
        r = run_closed_loop(ctrl, W, load, spec, G, hours_local=hours)
        res[k] = (r["e_kwh"].sum(), float(np.maximum(r["thi_in"] - 72.0, 0.0).sum() * DT_S / 3600.0))
    assert res["dear"][0] > res["eu"][0], res
    assert res["dear"][1] < res["eu"][1], res


@pytest.mark.parametrize("compiled", [True, False])
def test_the_guidance_prices_take_over_the_controllers(spec, load, weather_of, compiled):
    """A guidance carrying a price scenario makes the decisions of an MPC built with that scenario
    (the day's prices travel in the guidance, to the edge too), and they differ from the
    controller's own prices."""
    from dataclasses import replace

    from models.control.mpc_candidate import MPCParams

    W, hours = weather_of("summer", days=1.0)
    W, hours = W[150:186], hours[150:186]   # a hot afternoon, 3 h
    base = price_scenario("eu")
    dear = base.model_copy(update={"electricity_eur_kwh": 50 * base.electricity_eur_kwh, "name": "dear"})

    def commands(params_prices, guidance):
        ctrl = make_controller("mpc", spec, mpc_params=replace(MPCParams(), prices=params_prices))
        ctrl.compiled = compiled
        return run_closed_loop(ctrl, W, load, spec, guidance, hours_local=hours)["u"]

    by_guidance = commands(base, G.with_(prices=dear))
    assert np.array_equal(by_guidance, commands(dear, G))
    assert not np.array_equal(by_guidance, commands(base, G))


def test_guidance_with_prices_round_trips_through_json():
    import json

    g = G.with_(prices=price_scenario("subsidised"), herd_bw_kg=380.0)
    back = Guidance.from_dict(json.loads(json.dumps(g.to_dict())))
    assert back == g and back.prices.electricity_eur_kwh == price_scenario("subsidised").electricity_eur_kwh
    assert Guidance.from_dict(G.to_dict()).prices is None
