"""Coupling verification of an episode, as pure functions that can fail.

Source: section "Verification of Model Coupling" of Amiri (2026), "A Trans-Domain Digital Twin for
Bio-Aware Control of Climate and Energy in Cattle Fattening Barns Using Single-Episode Optimizer
Learning", arXiv preprint, code archive doi:10.5281/zenodo.21877123 (temporal rates compatible,
data ordering preserved, climate and growth units consistent, guidance returned to MPC). Each check
takes the step frame (``ss_step``) and the day frame (``ss_day``) of one run and returns ``(passed,
details)``; details is JSON-able and names the first offending rows.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd

STEPS_PER_DAY = 288
#: tolerance for "equal" floats that went through Parquet (exact in practice)
RTOL = 1e-9
#: guidance fields the daily learners (RL bias, tuner) never touch, so that what the day record
#: says was produced must reach the steps of the next day unchanged
PASSED_THROUGH = ("t_low_c", "t_high_c", "lambda_comfort", "lambda_vent_heat", "beta_bio", "thi_max")
#: the step columns the checks read (the day frame is read whole)
STEP_COLUMNS = ("day", "step", "time_utc", "hp_load_w_head", "guidance_day", *PASSED_THROUGH)


def _first(mask: np.ndarray, frame: pd.DataFrame, cols: list[str], n: int = 5) -> list[dict]:
    idx = np.flatnonzero(mask)[:n]
    return [{c: _py(frame.iloc[i][c]) for c in cols} for i in idx]


def _py(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, pd.Timestamp):
        return v.isoformat()
    return v


def check_steps_per_day(steps: pd.DataFrame, days: pd.DataFrame,
                        steps_per_day: int = STEPS_PER_DAY) -> tuple[bool, dict]:
    """Every day of the day frame has exactly ``steps_per_day`` step rows, and no step row
    belongs to a day that has no day row."""
    cnt = steps.groupby("day").size()
    d = pd.Index(days["day"].astype("int64"))
    per = cnt.reindex(d, fill_value=0)
    bad = per[per != steps_per_day]
    orphan = sorted(set(cnt.index.astype(int)) - set(d.astype(int)))
    ok = bad.empty and not orphan
    return ok, {"n_days": len(d), "n_steps": len(steps),
                "bad_days": {int(k): int(v) for k, v in bad.head(10).items()},
                "orphan_step_days": orphan[:10]}


def check_one_growth_update_per_day(steps: pd.DataFrame, days: pd.DataFrame) -> tuple[bool, dict]:
    """One day row per day, days consecutive from the first, each with growth_updates == 1."""
    dd = days["day"].astype("int64").to_numpy()
    dup = pd.Series(dd).duplicated().to_numpy()
    gaps = np.flatnonzero(np.diff(np.sort(dd)) != 1)
    gu = days["growth_updates"].to_numpy() if "growth_updates" in days else np.full(len(days), -1)
    bad = gu != 1
    ok = not dup.any() and gaps.size == 0 and not bad.any()
    return ok, {"duplicate_days": dd[dup][:10].tolist(), "gaps_after_days": np.sort(dd)[gaps][:10].tolist(),
                "bad_growth_update_days": _first(bad, days, ["day"])}


def check_time_ordered(steps: pd.DataFrame, days: pd.DataFrame,
                       dt_s: float = 300.0) -> tuple[bool, dict]:
    """time_utc strictly increasing in (day, step) order, exactly dt_s apart, and day non-decreasing."""
    s = steps.sort_values(["day", "step"], kind="stable") if "step" in steps else steps
    t = pd.to_datetime(s["time_utc"], utc=True).dt.tz_localize(None).to_numpy().astype("datetime64[ns]")
    dt = np.diff(t).astype("timedelta64[ns]").astype(np.int64) / 1e9
    bad = np.flatnonzero(dt != dt_s)
    # the stored order must already be the time order (append-only stream)
    t_raw = pd.to_datetime(steps["time_utc"], utc=True).dt.tz_localize(None).to_numpy().astype("datetime64[ns]")
    unordered = int(np.sum(np.diff(t_raw).astype(np.int64) <= 0))
    ok = bad.size == 0 and unordered == 0
    det = {"n_steps": len(s), "not_dt_apart": int(bad.size), "non_increasing_in_stored_order": unordered}
    if bad.size:
        det["first_bad"] = _first(np.isin(np.arange(len(s)), bad + 1), s.reset_index(drop=True),
                                  [c for c in ("day", "step", "time_utc") if c in s])
    return ok, det


def expected_load_w_head(days: pd.DataFrame) -> pd.Series:
    """The herd heat (W/head) each day's climate should use, by day: the growth output of the day
    before; an empty pen (``heads_present`` 0) none; a batch's first day after the episode's
    (``heads_bought`` > 0) its entry load, CIGR (2002) heat at the load's weight and the entry
    gain (models.episode.loop.entry_rec). A frame without the batch columns: the day before."""
    from models.climate.herd_load import cigr_total_heat_w
    from models.episode.loop import ENTRY_ADG_KG

    d = days.set_index(days["day"].astype("int64")).sort_index()
    out = d["hp_w_head"].shift(1)
    if "heads_present" in d and "heads_bought" in d:
        entry = (d["heads_bought"] > 0) & (d["heads_present"] > 0)
        out = out.where(~entry, cigr_total_heat_w(d["bw_load_kg"].to_numpy(float), ENTRY_ADG_KG))
        out = out.where(d["heads_present"] > 0, 0.0)
    return out


def check_herd_load_lag(steps: pd.DataFrame, days: pd.DataFrame) -> tuple[bool, dict]:
    """The herd heat production the climate used on day d (W/head) equals the growth output of
    day d-1, for every day after the first (units: both W per head; source of the load); an empty
    pen's day none and a new batch's first day its entry load (expected_load_w_head)."""
    used = steps.groupby("day")["hp_load_w_head"].agg(["min", "max"])
    if (used["max"] - used["min"]).abs().max() > 0:
        varying = used.index[(used["max"] != used["min"])].tolist()[:10]
        return False, {"load_varies_within_day": varying}
    want = expected_load_w_head(days)
    d = used.index.intersection(want.index)
    d = d[d > want.index.min()]
    a = used.loc[d, "min"].to_numpy()
    b = want.reindex(d).to_numpy()
    missing = d[~np.isfinite(b)]
    bad = ~np.isclose(a, b, rtol=RTOL, atol=0.0)
    ok = not bad.any()
    return ok, {"days_checked": len(d), "missing_previous_day": missing[:10].tolist(),
                "mismatch": [{"day": int(x), "used_w_head": float(u), "expected_w_head": float(g)}
                             for x, u, g in zip(d[bad][:5], a[bad][:5], b[bad][:5])]}


def check_guidance_version(steps: pd.DataFrame, days: pd.DataFrame) -> tuple[bool, dict]:
    """Every step row points to the guidance in force: guidance_day == day - 1."""
    bad = (steps["guidance_day"].astype("int64") != steps["day"].astype("int64") - 1).to_numpy()
    return (not bad.any()), {"n_bad": int(bad.sum()),
                             "first_bad": _first(bad, steps, ["day", "step", "guidance_day"])}


def check_guidance_reaches_mpc(steps: pd.DataFrame, days: pd.DataFrame,
                               fields: tuple[str, ...] = PASSED_THROUGH) -> tuple[bool, dict]:
    """The guidance produced at the end of day d (day record) is the guidance in force in every
    step of day d+1 (step record), field by field."""
    dd = days.set_index(days["day"].astype("int64"))
    fields = tuple(f for f in fields if f in steps.columns and f in dd.columns)
    if not fields:
        return False, {"error": "no guidance fields in both frames"}
    s = steps[["day", *fields]].copy()
    s["gday"] = s["day"].astype("int64") - 1
    s = s[s["gday"].isin(dd.index)]
    prod = dd.loc[s["gday"].to_numpy(), list(fields)].to_numpy(float)
    got = s[list(fields)].to_numpy(float)
    bad = ~np.isclose(got, prod, rtol=RTOL, atol=1e-12)
    rows = bad.any(axis=1)
    det = {"steps_checked": len(s), "fields": list(fields), "n_bad_steps": int(rows.sum())}
    if rows.any():
        i = int(np.flatnonzero(rows)[0])
        j = int(np.flatnonzero(bad[i])[0])
        det["first_bad"] = {"day": int(s["day"].iloc[i]), "field": fields[j],
                            "in_force": float(got[i, j]), "produced_day_before": float(prod[i, j])}
    if len(s) == 0:
        det["note"] = "single day: no day-before guidance to compare"
    return (not rows.any()), det


ALL_CHECKS: dict[str, Callable[[pd.DataFrame, pd.DataFrame], tuple[bool, dict]]] = {
    "steps_per_day": check_steps_per_day,
    "one_growth_update_per_day": check_one_growth_update_per_day,
    "time_ordered": check_time_ordered,
    "herd_load_lag": check_herd_load_lag,
    "guidance_version": check_guidance_version,
    "guidance_reaches_mpc": check_guidance_reaches_mpc,
}


def run_all(steps: pd.DataFrame, days: pd.DataFrame) -> dict[str, tuple[bool, dict]]:
    return {k: f(steps, days) for k, f in ALL_CHECKS.items()}
