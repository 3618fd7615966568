"""models.gas.inventory against hand computations of the IPCC Tier 2 equations.

IPCC (2019), 2019 Refinement to the 2006 IPCC Guidelines for National Greenhouse Gas
Inventories, Vol. 4, ch. 10: eq. 10.21 (enteric CH4 = GE Ym/100 / 55.65 MJ/kg), Table 10.12
(Ym by diet), eq. 10.23 (manure CH4 = VS B0 0.67 MCF/100), eq. 10.24 (VS), Table 10.21 (EF3 of pit
storage below animal confinements 0.002), ch. 11 Table 11.3 (EF4 0.005 in dry climates).
IPCC (2006), Vol. 4, Table 10.17: MCF of liquid/slurry without a natural crust 17 % at <= 10 degC,
39 % at 19 degC, 80 % at >= 28 degC.
"""

import numpy as np
import pytest

from models.gas import inventory as inv

N2O_PER_N = 44.0 / 28.0


def test_enteric_ch4_feedlot_hand_computed():
    """GE 166 MJ/d at DE 73 %: feedlot Ym 4.0 % -> 166 x 0.040 / 55.65 kg CH4/d."""
    assert inv.enteric_ch4_kg_d(166.0, 73.0) == pytest.approx(166.0 * 0.040 / 55.65, rel=1e-12)


def test_enteric_ch4_per_year_is_in_the_ipcc_range():
    """A 166 MJ/d feedlot animal: 43.6 kg CH4/head/yr (eq. 10.21 per year), the order of the IPCC
    Tier 1 factors of other cattle (a few tens of kg/head/yr)."""
    per_year = inv.enteric_ch4_kg_d(166.0, 73.0) * 365.0
    assert per_year == pytest.approx(166.0 * 4.0 / 100.0 * 365.0 / 55.65, rel=1e-12)
    assert 30.0 < per_year < 70.0


@pytest.mark.parametrize(("de", "ym"), [(73.0, 4.0), (72.0, 4.0), (70.0, 6.3), (65.0, 6.3), (60.0, 7.0),
                                        (50.0, 7.0)])
def test_ym_steps_of_table_10_12(de, ym):
    assert inv.ym_pct(de) == ym


def test_ym_of_high_digestibility_grain_ration_is_4():
    assert inv.ym_pct(80.0) == 4.0


def test_ym_accepts_arrays_and_does_not_rise_with_digestibility():
    de = np.linspace(40.0, 90.0, 101)
    ym = inv.ym_pct(de)
    assert ym.shape == de.shape
    assert np.all(np.diff(ym) <= 0)
    np.testing.assert_allclose(inv.enteric_ch4_kg_d(np.full(3, 166.0), np.array([60.0, 70.0, 73.0])),
                               166.0 * np.array([7.0, 6.3, 4.0]) / 100.0 / 55.65, rtol=1e-12)


def test_volatile_solids_eq_10_24_hand_computed():
    """VS = (GE (1 - DE/100) + UE GE) (1 - ASH) / 18.45 with UE 0.04 and ASH 0.08 (cattle)."""
    ge, de = 166.0, 73.0
    expected = (166.0 * 0.27 + 0.04 * 166.0) * 0.92 / 18.45
    assert inv.volatile_solids_kg_d(ge, de) == pytest.approx(expected, rel=1e-12)
    # 2.57 kg VS/head/d: the order of the IPCC defaults for other cattle (2-3 kg/head/d)
    assert 2.0 < expected < 3.0
    # no ration (a calf on milk alone: GE 0, DE undefined): no volatile solids, no enteric CH4
    assert inv.volatile_solids_kg_d(0.0, float("nan")) == 0.0
    assert inv.enteric_ch4_kg_d(0.0, float("nan")) == 0.0
    np.testing.assert_array_equal(inv.volatile_solids_kg_d(np.array([0.0, ge]), np.array([np.nan, de])),
                                  [0.0, expected])


@pytest.mark.parametrize(("t_c", "mcf"), [(10.0, 17.0), (19.0, 39.0), (28.0, 80.0), (5.0, 17.0), (35.0, 80.0)])
def test_mcf_of_slurry_without_crust(t_c, mcf):
    assert inv.mcf_pit_pct(t_c) == pytest.approx(mcf)


def test_mcf_rises_with_temperature():
    t = np.linspace(10.0, 28.0, 181)
    assert np.all(np.diff(inv.mcf_pit_pct(t)) >= 0) and inv.mcf_pit_pct(20.0) > inv.mcf_pit_pct(15.0)


@pytest.mark.parametrize(("t_c", "mcf"), [(10.0, 0.17), (28.0, 0.80)])
def test_manure_ch4_eq_10_23_hand_computed(t_c, mcf):
    """2.57 kg VS/d x B0 0.18 m3/kg (other cattle) x 0.67 kg/m3 x MCF."""
    assert inv.manure_ch4_kg_d(2.57, t_c) == pytest.approx(2.57 * 0.18 * 0.67 * mcf, rel=1e-12)
    assert inv.manure_ch4_kg_d(2.57, t_c, b0_m3_kg=0.24) == pytest.approx(2.57 * 0.24 * 0.67 * mcf, rel=1e-12)


def test_direct_n2o_pit_storage():
    """EF3 of pit storage below animal confinements 0.002 kg N2O-N per kg N, x 44/28."""
    assert inv.direct_n2o_kg_d(15.2) == pytest.approx(15.2 * 0.002 * N2O_PER_N, rel=1e-3)


def test_indirect_n2o_dry_climate():
    """EF4 0.005 kg N2O-N per kg NH3-N volatilised in dry climates, x 44/28."""
    assert inv.indirect_n2o_kg(3.0) == pytest.approx(3.0 * 0.005 * N2O_PER_N, rel=1e-3)
