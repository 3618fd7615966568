"""The checkable numbers of growth-model-spec.md section 16 (and facts stated in sections 9.3, 13),
computed by original mode from the weather file alone."""
import numpy as np
import pytest

from models.growth.constants.breeds import MissingLibraryElement, library
from models.growth.potential import gompertz_params, potential_path
from models.growth.simulate import run_original
from models.growth.thermoregulation import heat_release_limits, lib_thermo_params


@pytest.fixture(scope="module")
def run_a(fr_weather):
    return run_original(fr_weather, diet=1, housing="stable", slaughter_kg=936.1493)


@pytest.fixture(scope="module")
def run_b(fr_weather):
    return run_original(fr_weather, diet=2, housing="stable", slaughter_kg=877.8683)


@pytest.fixture(scope="module")
def run_fix(fr_weather):
    return run_original(fr_weather, diet=1, housing="stable", stable_transform="every-day",
                        slaughter_kg=936.1493)


def test_n1_potential_bw_day365():
    pot = potential_path(gompertz_params(library("charolais")), 365)
    assert pot["tbw"][365] == pytest.approx(652.294, abs=5e-4)


def test_n3_initial_tissues_charolais_bull():
    pot = potential_path(gompertz_params(library("charolais")), 1)
    assert pot["cw"][0] == pytest.approx(24.05)
    assert pot["b"][0] == pytest.approx(6.01, abs=5e-3)
    assert pot["m"][0] == pytest.approx(15.69, abs=1e-2)
    assert pot["imf"][0] == pytest.approx(0.224, abs=5e-4)
    assert pot["nc"][0] == pytest.approx(19.24)


@pytest.mark.parametrize("inputs,hrmax,hrmin,area", [
    ({"bw": 629.0808, "tair": 9.5, "vpr": 0.713, "wind": 4.8, "rad": 2585, "rain": 0, "okta": 6.7026,
          "aha": 0.92479}, 327.97, 105.30, 5.5130),
    ({"bw": 391.5419, "tair": 27.0, "vpr": 1.888, "wind": 2.5, "rad": 20492, "rain": 0.4, "okta": 2.8679,
          "aha": 0.45341}, 158.64, 47.05, None),
])
def test_n2_n3_thermoregulation_unit_checks(inputs, hrmax, hrmin, area):
    lib = lib_thermo_params(library("charolais"))
    mx, mn, ex = heat_release_limits(inputs["bw"], inputs["tair"], inputs["vpr"], inputs["wind"],
                                     inputs["rad"], inputs["rain"], inputs["okta"], inputs["aha"],
                                     0, lib)
    assert mx == pytest.approx(hrmax, abs=0.05)   # inputs are rounded in the spec
    assert mn == pytest.approx(hrmin, abs=0.05)
    if area:
        assert ex["area_m2"] == pytest.approx(area, abs=5e-4)


def test_n4_to_n7_diet1_housed(run_a):
    d = run_a.daily.set_index("day")
    assert [round(d.bw_end_kg[k], 2) for k in (100, 200, 365)] == [179.62, 351.08, 630.62]
    s = run_a.summary
    assert s["endday"] == 615
    assert s["bw_end"] == pytest.approx(936.72, abs=5e-3)
    assert s["beef_kg"] == pytest.approx(495.20, abs=5e-3)
    assert s["cum_dmi_kg"] == pytest.approx(3655.0, abs=0.05)
    assert s["fe_g_beef_per_kg_dm"] == pytest.approx(135.49, abs=5e-3)
    assert d.adg_kg.mean() == pytest.approx(1.4449, abs=5e-5)
    assert d.dmi_kg.mean() == pytest.approx(5.943, abs=5e-4)
    assert d.dmi_kg[365] == pytest.approx(7.965, abs=5e-4)
    assert d.hp_total_MJd[365] == pytest.approx(74.53, abs=5e-3)
    assert d.hp_total_MJd.loc[2:615].mean() == pytest.approx(63.15, abs=5e-3)
    counts = {k: int(d[f"lim_{k}"].sum()) for k in ("genotype", "cold", "protein", "digestion",
                                                   "heat", "energy")}
    assert counts == {"genotype": 412, "cold": 270, "protein": 164, "digestion": 32, "heat": 6, "energy": 0}
    assert d.redmaint_MJd.eq(0).all()      # "0 in all these runs" (reference README)


def test_days_1_to_14_no_intake_capacity(run_a):
    d = run_a.daily.set_index("day")
    assert (d.dmi_kg.loc[1:14] == 0).all() and (d.fu_capacity.loc[1:14] == 0).all()
    assert d.dmi_kg[15] > 0


def test_n8_grass_hay_diet_housed(run_b):
    d = run_b.daily.set_index("day")
    s = run_b.summary
    assert s["endday"] == 563
    assert d.bw_end_kg[365] == pytest.approx(620.02, abs=5e-3)
    assert d.dmi_kg.mean() == pytest.approx(8.359, abs=5e-4)
    assert s["fe_g_beef_per_kg_dm"] == pytest.approx(96.33, abs=5e-3)
    assert int(d.lim_digestion.sum()) == 166 and int(d.lim_heat.sum()) == 63


def test_n12_indoor_climate_every_day(run_fix):
    d = run_fix.daily.set_index("day")
    s = run_fix.summary
    assert s["endday"] == 615
    assert s["bw_end"] == pytest.approx(936.25, abs=5e-3)
    assert s["fe_g_beef_per_kg_dm"] == pytest.approx(135.46, abs=5e-3)
    assert int(d.lim_heat.sum()) == 27 and int(d.lim_cold.sum()) == 154
    assert d.tavg_C[365] == pytest.approx(13.900, abs=5e-4)
    assert d.wind_ms[365] == pytest.approx(2.4) and d.rad_kJm2d[365] == 0
    assert d.hr_max_Wm2[365] == pytest.approx(234.17, abs=5e-3)
    assert d.hr_min_Wm2[365] == pytest.approx(86.84, abs=5e-3)


def test_bxs_seasonal_cold_drives_negative_growth_energy(fr_weather):
    """Spec 9.3 / Q28: in the B x S French run, cold stress made ENFG < 0 on 6 days between days
    395 and 409, and the protein reduction factor divided by zero there without failing."""
    r = run_original(fr_weather, breed="brahman_x_shorthorn", diet=1, housing="seasonal-fr",
                     slaughter_kg=579.8809)
    d = r.daily
    neg = d.day[d.ne_growth_avail_MJd < 0].to_list()
    assert len(neg) == 6 and min(neg) >= 395 and max(neg) <= 409
    assert np.isfinite(d.bw_end_kg).all()
    assert set(d.prot_redfact[d.ne_growth_avail_MJd < 0].round(12)) <= {0.0, 1.0}
    # spec 13: cold flag on 19-85 % of days, COLDX > 0 on 0-34 %
    assert 0.19 <= d.lim_cold.mean() <= 0.85 and (d.coldextra_MJd > 0).mean() <= 0.34


@pytest.mark.parametrize("breed", ["boran", "parda_de_montana", "hereford"])
def test_libraries_without_element_27_stop_like_the_original(fr_weather, breed):
    with pytest.raises(MissingLibraryElement, match="element 27"):
        run_original(fr_weather, breed=breed, diet=1, slaughter_kg=500)


def test_day_1_transform_only_on_day_1(run_a, fr_weather):
    """Q6: the housed file sees the stable transform on day 1 only."""
    d = run_a.daily
    assert d.tmin_C[0] == pytest.approx(0.8667 * fr_weather.mint_c[0] + 5.6667)
    assert d.tmin_C[1] == fr_weather.mint_c[1] and d.rad_kJm2d[1] == fr_weather.rad_kjm2d[1]
