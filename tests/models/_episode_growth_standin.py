"""TEST-ONLY stand-ins: a tiny daily growth model and synthetic 5-min weather for episode tests.

The growth stand-in follows the GrowthModel protocol (models/guidance/growth_port.py) with
simple, independently known behaviour: potential ADG = 0.0048 BW (1 - BW/1000) kg/d (a
logistic curve with its maximum 1.2 kg/d at 500 kg), cut 5 % per K of daily mean indoor
temperature above UCT and 2 % per K below LCT; DMI = FCR(BW) x ADG_pot with FCR rising
linearly from 5.5 at 250 kg to 10 at 800 kg (physics sheet 7); HP from the CIGR 2002 beef
equation of mass and gain. It is never used by the product.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from models.climate.herd_load import cigr_total_heat_w


def standin_tnz(bw):
    bw = np.asarray(bw, float)
    return 5.0 - 10.0 * np.clip((bw - 200.0) / 300.0, 0, 1), 25.0 - np.maximum(0.0, bw - 300.0) / 200.0


class StandinGrowth:
    def __init__(self, n_head: int = 4, bw0_kg: float = 250.0, seed: int = 0, heat_cut: float = 0.05):
        self.n_head, self.bw0_kg, self.seed, self.heat_cut = n_head, bw0_kg, seed, heat_cut
        self.calls = 0

    def init(self):
        z = np.random.default_rng(self.seed).standard_normal(self.n_head)
        return {"bw": (self.bw0_kg * (1.0 + 0.03 * z)).tolist(), "day": 0}

    def entry_record(self, state):
        return {"bw_kg": float(np.mean(state["bw"]))}

    def step_day(self, state, iday):
        self.calls += 1
        bw = np.asarray(state["bw"], float)
        t = float(iday["t_mean_c"])
        lct, uct = standin_tnz(bw)
        adg_pot = 0.0048 * bw * (1.0 - bw / 1000.0)
        f = 1.0 - self.heat_cut * np.maximum(0.0, t - uct) - 0.02 * np.maximum(0.0, lct - t)
        adg = adg_pot * np.clip(f, -0.5, 1.0)   # strong heat stress: the animals lose weight
        fcr = 5.5 + 4.5 * np.clip((bw - 250.0) / 550.0, 0, 1)
        dmi = fcr * adg_pot
        hp = cigr_total_heat_w(bw, np.maximum(adg, 0.0))
        lim = np.where(t > uct, "heat_stress", np.where(t < lct, "cold_stress", "genotype"))
        new = bw + adg
        return ({"bw": new.tolist(), "day": state["day"] + 1},
                {"bw_kg": new, "adg_kg": adg, "dmi_kg": dmi, "fe": adg / dmi, "hp_total_w": hp,
                 "lct_c": lct, "uct_c": uct, "limiting": lim})

    def state_to_json(self, state):
        return {"bw": list(state["bw"]), "day": int(state["day"])}

    def state_from_json(self, d):
        return {"bw": list(d["bw"]), "day": int(d["day"])}


def synthetic_weather(start_date: str = "2016-01-10", n_days: int = 3, t_mean_c: float = 0.0,
                      amp_k: float = 6.0, rh_pct: float = 60.0, utc_offset_h: float = 3.5,
                      steps_per_day: int = 288) -> pd.DataFrame:
    """Weather from local midnight of start_date: diurnal sine (min 05:00, max 17:00 local)."""
    start = pd.Timestamp(start_date, tz="UTC") - pd.Timedelta(hours=utc_offset_h)
    n = n_days * steps_per_day + 24
    dt_s = 86400 // steps_per_day
    t = pd.date_range(start, periods=n, freq=f"{dt_s}s")
    h = (np.arange(n) * dt_s / 3600.0) % 24.0
    temp = t_mean_c - amp_k * np.cos(2 * np.pi * (h - 5.0) / 24.0)
    ghi = np.maximum(0.0, 700.0 * np.sin(np.pi * (h - 6.0) / 12.0))
    return pd.DataFrame({"time_utc": t, "temp_c": temp, "rh_pct": np.full(n, rh_pct),
                         "wind_ms": np.full(n, 2.0), "ghi_wm2": ghi, "pressure_hpa": np.full(n, 868.0),
                         "obs_backed": np.ones(n, bool)})
