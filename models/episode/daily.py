"""The daily pieces of the episode: the indoor-day aggregate x_bar_d and Gamma_{d+1} by scenario."""

from __future__ import annotations

import math

import numpy as np

from models.climate import psychrometrics as psy
from models.control.command import Guidance
from models.control.prices import price_scenario
from models.engine.day import THI_HEAT
from models.episode.config import EpisodeConfig
from models.episode.records import IDX
from models.growth.response import growth_response
from models.guidance.sarg import FEED_GAIN_DEFAULT, guidance_for_day


def day_aggregate(buf: np.ndarray, w_day: np.ndarray, p_pa: np.ndarray) -> dict:
    """The daily indoor climate vector x_bar_d, the daily aggregation A(D_d) of the source paper
    (Amiri 2026, arXiv preprint, doi:10.5281/zenodo.21877123): mean/min/max temperature (degC),
    mean RH (%) and vapour pressure (kPa), mean air speed (m/s), THI, CO2 (ppm), energy (kWh).

    Parameters
    ----------
    buf : ndarray, shape (steps, n_columns)
        The day's step records, columns as in ``models.episode.records.IDX``.
    w_day : ndarray, shape (steps, 5)
        The day's outdoor weather rows (t_out_c, rh_out_pct, wind_ms, ghi_wm2, pressure_hpa).
    p_pa : ndarray, shape (steps,)
        Air pressure per step, Pa.

    Returns
    -------
    dict
        Named daily values with the units in their names (``_c``, ``_pct``, ``_kpa``, ``_kwh``).
    """
    t = buf[:, IDX["t_in_c"]]
    pv = psy.pv_from_humidity_ratio(buf[:, IDX["w_in_kgkg"]], p_pa)
    e = {k: float(np.sum(buf[:, IDX[k]])) for k in
         ("e_fan_kwh", "e_heat_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh", "water_l")}
    return dict(
        t_in_mean_c=float(t.mean()), t_in_min_c=float(t.min()), t_in_max_c=float(t.max()),
        rh_in_mean_pct=float(buf[:, IDX["rh_in_pct"]].mean()), vp_in_kpa=float(pv.mean() / 1000.0),
        air_speed_mean_ms=float(buf[:, IDX["air_speed_ms"]].mean()),
        thi_in_mean=float(buf[:, IDX["thi_in"]].mean()), thi_in_max=float(buf[:, IDX["thi_in"]].max()),
        co2_mean_ppm=float(buf[:, IDX["co2_ppm"]].mean()), co2_max_ppm=float(buf[:, IDX["co2_ppm"]].max()),
        t_out_mean_c=float(w_day[:, 0].mean()), t_out_min_c=float(w_day[:, 0].min()),
        t_out_max_c=float(w_day[:, 0].max()), pressure_kpa=float(p_pa.mean() / 1000.0),
        heat_frac=float(np.mean(buf[:, IDX["thi_in"]] > THI_HEAT)),
        cold_frac=float(np.mean(t < buf[:, IDX["tnz_low_c"]])),
        energy_kwh=e["e_fan_kwh"] + e["fuel_kwh"] + e["e_cool_kwh"] + e["e_light_kwh"], **e,
    )


def phase_of(ref: dict, day: int) -> str:
    r = ref.get(day)
    return str(r.get("phase", "")) if r is not None else ""


def make_guidance(cfg: EpisodeConfig, rec: dict, feat: dict | None, phase: str, agg: dict,
                   prior: dict | None) -> Guidance:
    """Gamma for the next day by scenario: B0/B1 the fixed default band; B2 the growth-driven
    rules without reference, phase or priors; B3 the full SARG rules with CCLL priors. Every
    day's guidance carries the episode's price scenario, feed at the phase ration in force at
    the herd's weight."""
    base = Guidance(prices=price_scenario(cfg.prices).at_weight(float(rec.get("bw_kg", math.nan))))
    if not cfg.guidance_from_growth:
        return base
    if not cfg.use_sarg:
        feat = None if feat is None else {**feat, "hp_ratio": math.nan, "fe_ratio": math.nan,
                                          "adg_ratio": math.nan}
    return guidance_for_day(rec, feat, phase or None, agg, prior if cfg.use_ccll else None, base=base)


#: below this fraction of thermoneutral growth a day says little about the thermoneutral rate
MIN_INFORMATIVE_FRAC = 0.3


def thermoneutral_rates(rec: dict, buf: np.ndarray, prev: dict) -> tuple[float, float]:
    """The herd's thermoneutral gain and intake (kg/d per head), from the day's growth record
    divided by the growth response's mean fractions over the day's steps (models/growth/
    response.py at the day's body weight); the previous estimate where the day was too
    stressed (or the gain not positive) to tell."""
    fa, fd = growth_response(rec["bw_kg"], buf[:, IDX["t_in_c"]], np.minimum(buf[:, IDX["rh_in_pct"]], 100.0),
                             buf[:, IDX["air_speed_ms"]])[:2]
    fa, fd = float(np.mean(fa)), float(np.mean(fd))
    adg_prev = float(prev.get("adg_tn_kg_d", rec["adg_kg"] if rec["adg_kg"] > 0 else 1.0))
    dmi_prev = float(prev.get("dmi_tn_kg_d", FEED_GAIN_DEFAULT * adg_prev))
    adg = rec["adg_kg"] / fa if fa > MIN_INFORMATIVE_FRAC and rec["adg_kg"] > 0 else adg_prev
    dmi = rec["dmi_kg"] / fd if fd > MIN_INFORMATIVE_FRAC and rec["dmi_kg"] > 0 else dmi_prev
    return adg, dmi
