"""How well a run's barn estimator knew the barn: its estimates against the plant's true factors
(the day rows' est_f_*, est_sd_f_* and plant_f_*; docs/metrics.md #7)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from models.climate.factors import FACTOR_NAMES


def estimation_columns(days: pd.DataFrame) -> dict:
    """est_in_2sd_pct_<factor>: % of the days with an estimate whose end-of-day estimate lies within
    2 standard deviations of the truth; est_in_2sd_min_pct: the smallest of them;
    est_fan_error_ratio: the fan-capacity error at the run's end over its nominal error (the
    estimate against the barn file's 1); fault_alarm_days: days with a fault alarm (NaN columns
    without an estimator)."""
    out: dict = {f"est_in_2sd_pct_{n}": math.nan for n in FACTOR_NAMES}
    out.update(est_in_2sd_min_pct=math.nan, est_fan_error_ratio=math.nan, fault_alarm_days=math.nan)
    if "est_f_fan_capacity" not in days or not np.isfinite(days["est_f_fan_capacity"].to_numpy(float)).any():
        return out
    ok = np.isfinite(days["est_f_fan_capacity"].to_numpy(float))
    for n in FACTOR_NAMES:
        est, sd, true = (days[c].to_numpy(float)[ok] for c in (f"est_f_{n}", f"est_sd_f_{n}", f"plant_f_{n}"))
        out[f"est_in_2sd_pct_{n}"] = 100.0 * float(np.mean(np.abs(est - true) <= 2.0 * sd))
    out["est_in_2sd_min_pct"] = min(out[f"est_in_2sd_pct_{n}"] for n in FACTOR_NAMES)
    f_end, f_true = float(days["est_f_fan_capacity"].to_numpy(float)[ok][-1]), float(days["plant_f_fan_capacity"].iloc[-1])
    nominal = abs(1.0 - f_true)
    out["est_fan_error_ratio"] = abs(f_end - f_true) / nominal if nominal > 0 else math.nan
    out["fault_alarm_days"] = int((days["fault_alarm_steps"].to_numpy(float) > 0).sum()) if "fault_alarm_steps" in days else 0
    return out
