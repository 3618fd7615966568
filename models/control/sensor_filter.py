"""First-order filter of the indoor readings a climate computer acts on (temperature, RH, CO2).

A barn climate computer averages its sensors before it acts, so that it does not answer each
reading's noise (docs/actuators.md "The climate computer"). The filter is exact for readings held
over each step: y_k = y_{k-1} + (1 - exp(-dt / tau)) (x_k - y_{k-1}).
"""

from __future__ import annotations

import math

import numpy as np

from models.climate import psychrometrics as psy
from models.control.command import Observation

#: the filtered fields of an observation
FIELDS: tuple[str, ...] = ("t_in_c", "rh_in_pct", "co2_ppm")


class SensorFilter:
    """Filters an observation's indoor readings with time constant ``tau_s`` (0: no filter).

    Run state: ``y_`` (the filtered values, NaN before the first reading).
    """

    def __init__(self, tau_s: float = 600.0, dt_s: float = 300.0) -> None:
        if tau_s < 0 or dt_s <= 0:
            raise ValueError("SensorFilter: tau_s must be >= 0 and dt_s > 0")
        self.tau_s, self.dt_s = float(tau_s), float(dt_s)
        self.alpha = 1.0 if tau_s == 0 else 1.0 - math.exp(-self.dt_s / self.tau_s)
        self.reset()

    def reset(self) -> None:
        self.y_ = [math.nan] * len(FIELDS)

    def get_state(self) -> dict:
        return {"y": list(self.y_)}

    def set_state(self, state: dict) -> None:
        self.y_ = [float(v) for v in state.get("y", [math.nan] * len(FIELDS))]

    def __call__(self, obs: Observation) -> Observation:
        """The observation with its indoor readings (and the state's temperature, humidity ratio
        and CO2, and the THI) replaced by their filtered values, so every reader sees the
        filtered barn. A missing reading (NaN) leaves its filtered value as it was."""
        x = np.asarray(obs.x, float)
        raw = (obs.t_in_c if math.isfinite(obs.t_in_c) else float(x[0]), obs.rh_in_pct,
               obs.co2_ppm if math.isfinite(obs.co2_ppm) else float(x[3]))
        for i, v in enumerate(raw):
            if math.isfinite(v):
                y = self.y_[i]
                self.y_[i] = v if not math.isfinite(y) else y + self.alpha * (v - y)
        t, rh, co2 = self.y_
        xf = x.copy()
        xf[0], xf[3] = t, co2
        thi = obs.thi_in
        if math.isfinite(rh):
            xf[2] = float(psy.humidity_ratio(t, rh, float(np.asarray(obs.w)[4]) * 100.0))
            thi = float(psy.thi_nrc(t, rh))
        return obs.with_(x=xf, t_in_c=t, rh_in_pct=rh, co2_ppm=co2, thi_in=thi)
