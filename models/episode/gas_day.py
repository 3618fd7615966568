"""The gas layer's day in the episode: the reservoirs' drivers at the start of a day, their update
from the growth model's herd and the plant's gas flows at its end, and the day row's gas fields."""

from __future__ import annotations

import math

import numpy as np

from models.climate.constants import M_CO2_KG_MOL
from models.climate.gas_air import GAS_FLOW_NAMES
from models.gas import reservoirs as rv
from models.gas.constants import (
    CH4_OUTDOOR_PPM,
    GWP100_CH4,
    GWP100_N2O,
    N2O_OUTDOOR_PPM,
    N2O_PER_N,
    NH3_OUTDOOR_PPM,
    NH3_PER_N,
)
from models.gas.inventory import EF4_DRY, enteric_ch4_kg_d

#: the gas layer's state at the start of an episode: outdoor air, a clean floor
START_GAS = (NH3_OUTDOOR_PPM, CH4_OUTDOOR_PPM, N2O_OUTDOOR_PPM, 0.0)
#: the day row's gas fields
GAS_DAY_FIELDS = ("nh3_ppm_mean", "nh3_ppm_max", "ch4_ppm_mean", "n2o_ppm_mean", "nh3_kg", "ch4_kg",
                  "ch4_enteric_kg", "n2o_kg", "n2o_indirect_kg", "co2_manure_kg", "n_intake_kg", "n_retained_kg",
                  "n_excreted_kg", "tan_excreted_kg", "pit_tan_kg", "floor_tan_kg", "n_balance_error_frac",
                  "gas_co2e_kg")


class EpisodeGas:
    """The reservoirs of one episode's barn and what the growth model's last day excreted.

    Parameters
    ----------
    spec : BarnSpec
        The barn (its ``gas`` section and geometry).
    """

    def __init__(self, spec) -> None:
        self.spec, self.gas = spec, spec.gas
        self.reservoirs_ = rv.Reservoirs()
        self.excretion_ = rv.NO_EXCRETION
        self.t_manure_c_ = 15.0
        self._booked = rv.NO_EXCRETION   # the excretion the day's N accounts book

    def drivers(self, occupied: bool = True) -> rv.GasDrivers:
        """The drivers of the day starting now; an empty pen (``occupied`` False) has no herd
        sources: yesterday's excretion goes straight into the pit."""
        self._booked = self.excretion_
        if not occupied and self.excretion_.n_head > 0:
            self.reservoirs_ = rv.into_pit(self.reservoirs_, self.excretion_)
            self.excretion_ = rv.NO_EXCRETION
        return rv.day_drivers(self.reservoirs_, self.excretion_, self.gas, self.spec, self.t_manure_c_)

    def end_day(self, herd: dict, flows: np.ndarray, plant, buf_gas: dict, day: int, drivers: rv.GasDrivers) -> dict:
        """Advance the reservoirs over the day with the excretion its drivers carried and the
        plant's summed gas ``flows`` (a cleaning day empties the floor), keep the herd's excretion
        of the day (``herd``, the growth model's summary) for tomorrow's drivers; the day row's gas
        fields. ``buf_gas``: the day's step columns nh3_ppm, ch4_ppm, n2o_ppm, t_struct_c."""
        used = self.excretion_   # the excretion the day's drivers carried (the growth model's day before)
        exc = rv.excretion_from_herd(herd)
        f = dict(zip(GAS_FLOW_NAMES, (float(v) for v in flows), strict=True))
        every = self.gas.cleaning_interval_d
        cleaning = herd.get("event") == "cleaning" or (every > 0 and day % every == 0)
        g = plant.gas
        self.reservoirs_, floor = rv.end_of_day(self.reservoirs_, used, f, self.gas, float(g[3]), cleaning)
        if floor != g[3]:
            plant.set_gas(np.array([g[0], g[1], g[2], floor]))
        self.excretion_ = exc
        self.t_manure_c_ = float(np.mean(buf_gas["t_struct_c"]))
        bal = rv.n_balance(self.reservoirs_, floor)
        booked = self._booked
        nh3_n = f["nh3_floor_kg_n"] + f["nh3_pit_kg_n"]
        ent = float(enteric_ch4_kg_d(used.ge_mj, used.de_pct)) if used.n_head > 0 else 0.0
        n2o_ind = nh3_n * EF4_DRY * N2O_PER_N
        return {"nh3_ppm_mean": float(np.mean(buf_gas["nh3_ppm"])), "nh3_ppm_max": float(np.max(buf_gas["nh3_ppm"])),
                "ch4_ppm_mean": float(np.mean(buf_gas["ch4_ppm"])), "n2o_ppm_mean": float(np.mean(buf_gas["n2o_ppm"])),
                "nh3_kg": nh3_n * NH3_PER_N, "ch4_kg": f["ch4_kg"], "ch4_enteric_kg": ent, "n2o_kg": f["n2o_kg"],
                "n2o_indirect_kg": n2o_ind, "co2_manure_kg": drivers.co2_manure_mol_s * 86400.0 * M_CO2_KG_MOL,
                "n_intake_kg": booked.n_intake_kg, "n_retained_kg": booked.n_retained_kg,
                "n_excreted_kg": booked.n_excreted_kg, "tan_excreted_kg": booked.n_urine_kg,
                "pit_tan_kg": self.reservoirs_.pit_tan_kg, "floor_tan_kg": floor,
                "n_balance_error_frac": bal["n_balance_error_frac"],
                "gas_co2e_kg": f["ch4_kg"] * GWP100_CH4 + (f["n2o_kg"] + n2o_ind) * GWP100_N2O}

    def get_state(self) -> dict:
        return {"reservoirs": self.reservoirs_.to_dict(), "excretion": dict(vars(self.excretion_)),
                "t_manure_c": self.t_manure_c_}

    def set_state(self, d: dict) -> None:
        self.reservoirs_ = rv.Reservoirs.from_dict(d["reservoirs"])
        self.excretion_ = rv.Excretion(**{k: float(v) for k, v in d["excretion"].items()})
        self.t_manure_c_ = float(d["t_manure_c"])


NO_GAS_DAY = dict.fromkeys(GAS_DAY_FIELDS, math.nan)
