"""The estimator of a closed loop with every step's estimate kept (the simulate trace)."""

from __future__ import annotations

import math

import pandas as pd

from models.climate.factors import FACTOR_NAMES


class TracedEstimator:
    """A barn estimator whose every corrected estimate is kept (``records``, one per step)."""

    def __init__(self, estimator) -> None:
        self.estimator = estimator
        self.records: list[dict] = []

    def correct(self, obs):
        out = self.estimator.correct(obs)
        est = out.extra.get("estimate")
        self.records.append(est.as_record() | {"est_valid": est.valid} if est is not None else {})
        return out

    def predict(self, u, w, load) -> None:
        self.estimator.predict(u, w, load)

    def frame(self) -> pd.DataFrame:
        """One row per step: est_f_*, est_sd_f_*, est_q_dist_w, the sensor offsets, fault_alarm,
        fault_reason (NaN and no alarm before the first estimate)."""
        empty = {f"est_{p}f_{n}": math.nan for p in ("", "sd_") for n in FACTOR_NAMES}
        empty.update(fault_alarm=0, fault_reason="", est_valid=False)
        return pd.DataFrame([r or empty for r in self.records])
