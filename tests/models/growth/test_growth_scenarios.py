"""Original mode beyond the three published cases: housing schedules, the five diets, restricted
feeding, breeds. Expectations come from the spec's definitions (2.2, 7.2, 11.5, 13)."""
import numpy as np
import pytest

from models.growth.simulate import run_original
from models.growth.weather_input import day_of_year, housing_schedule


@pytest.fixture(scope="module")
def seasonal(fr_weather):
    return run_original(fr_weather, breed="charolais", diet=1, housing="seasonal-fr",
                        slaughter_kg=936.1493).daily


def test_seasonal_fr_schedule():
    h = housing_schedule("seasonal-fr", 800)
    doy = day_of_year(np.arange(1, 801))
    assert (h[(doy <= 84) | (doy >= 345)] == 0).all() and (h[(doy >= 85) & (doy <= 344)] == 1).all()
    assert day_of_year(365) == 365 and day_of_year(366) == 1


def test_seasonal_fr_activity_and_sky(seasonal, fr_weather):
    d = seasonal
    out = d.housing == 1
    assert (d.nephysact_kJd[out] > 0).all() and (d.nephysact_kJd[~out] == 0).all()
    # activity = 70 kJ per kg^0.75 EBW, maintenance = 311 (Charolais factor 1)
    np.testing.assert_allclose(d.nephysact_kJd[out] / d.nemaint_kJd[out], 70 / 311)
    # day-1 transform only on day 1 (Q6): outdoor temperatures from day 2 on, housed or not
    assert (d.tmin_C[1:].to_numpy() == fr_weather.mint_c[1:len(d)]).all()


def test_seasonal_vs_housed_differ_only_through_housing(seasonal, fr_weather):
    housed = run_original(fr_weather, diet=1, housing="stable", n_days=84).daily
    np.testing.assert_allclose(seasonal.bw_end_kg[:84], housed.bw_end_kg, rtol=1e-12)
    assert seasonal.bw_end_kg[100] != pytest.approx(
        run_original(fr_weather, diet=1, housing="stable", n_days=101).daily.bw_end_kg[100],
        rel=1e-9)


def test_diet5_restricted_offer_is_2_percent_of_bw(fr_weather):
    d = run_original(fr_weather, diet=5, housing="seasonal-fr", slaughter_kg=992.1554,
                     n_days=500).daily
    np.testing.assert_allclose(d.qoffer_kg, 0.02 * d.bw_start_kg, rtol=1e-12)
    assert (d.dmi_kg <= d.qoffer_kg + 1e-9).all()
    late = d.day > 200
    # restricted feeding: the feed on offer binds -> energy-deficiency flag on most later days
    assert d.lim_energy[late].mean() > 0.5
    free = run_original(fr_weather, diet=2, housing="seasonal-fr", n_days=500).daily
    assert d.bw_end_kg.iloc[-1] < free.bw_end_kg.iloc[-1]


def test_diet2_grass_by_day_of_life_not_housing(fr_weather):
    """Q23: diet 2 slot 2 is PASTURE1 (CP 115) on days 85-344 even when housed; HAY (CP 172)."""
    d = run_original(fr_weather, diet=2, housing="stable", n_days=400).daily.set_index("day")
    cp_slot2 = (d.cp_gkg * d.dmi_kg - 110 * d.feed1_kg) / d.feed2_kg
    assert cp_slot2[200] == pytest.approx(115, rel=1e-9)
    assert cp_slot2[60] == pytest.approx(172, rel=1e-9) and cp_slot2[380] == pytest.approx(172, rel=1e-9)


def test_diet3_slot2_is_hay_all_year(fr_weather):
    """Q22: diet 3's slot 2 ends as HAY (a later default overrides PASTURE1)."""
    d = run_original(fr_weather, diet=3, housing="outdoor", n_days=300).daily.set_index("day")
    cp2 = (d.cp_gkg * d.dmi_kg - 110 * d.feed1_kg) / d.feed2_kg
    assert cp2.loc[100:300].round(9).eq(172).all()


def test_diet4_barley_capped_and_grass_in_slot3(fr_weather):
    d = run_original(fr_weather, diet=4, housing="seasonal-fr", slaughter_kg=717.469).daily
    assert (d.feed1_kg <= 1.0 + 1e-12).all() and (d.feed2_kg == 0).all()
    assert (d.feed3_kg[d.day > 60] > 0).all()
    assert 400 < d.day.iloc[-1] < 700


def test_bxs_outdoor_runs_and_flags_are_consistent(fr_weather):
    d = run_original(fr_weather, breed="brahman_x_shorthorn", diet=1, housing="outdoor",
                     slaughter_kg=559.7907).daily
    assert np.isfinite(d.bw_end_kg).all() and d.bw_end_kg.iloc[-1] > 559.7907
    body = d.iloc[:-1]
    geno = ~(body.lim_heat.astype(bool) | body.lim_digestion.astype(bool)
             | body.lim_protein.astype(bool) | body.lim_energy.astype(bool))
    assert (body.lim_genotype.astype(bool) == geno).all()
    assert not (body.lim_protein.astype(bool) & body.lim_digestion.astype(bool)).any()


def test_starved_animal_dies_when_misc_fat_is_used_up(fr_weather):
    """Spec 10.4: the original marks the animal dead (beef = -1) once MF_BF < 0."""
    from models.growth.feeds import Diet
    starve = Diet("starve", ("HAYPOOR",) * 4, (0.3, 0.0, 0.0, 0.0), (1.0, 0.0, 1.0, 1.0))
    r = run_original(fr_weather, diet=starve, n_days=1500)
    assert r.summary["dead"] and r.summary["beef_kg"] == -1
    assert r.daily.miscfat_kg.iloc[-1] < 0 <= r.daily.miscfat_kg.iloc[-2]
    assert r.daily.day.iloc[-1] > 210          # milk carries the calf to weaning
