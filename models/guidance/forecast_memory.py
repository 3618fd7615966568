"""CCLL forecast memory: what each climate context does to the forecast the MPC is given.

For every CCLL context the memory keeps the mean error e(j) = truth(k + j) - forecast_k(j) of the
outdoor temperature and relative humidity at each lead j, learned from the days already lived
(hindsight only: a day's samples are taken once the day is over, at decisions whose whole
horizon lies inside it). The corrected forecast of a day in context c is the base forecast plus
c's mean error, once c has been seen on ``min_days`` days (the model-output-statistics idea of
correcting a forecast by its past error in the same weather type: Glahn & Lowry 1972, "The use of
model output statistics (MOS) in objective weather forecasting", Journal of Applied Meteorology
11(8): 1203-1211, doi:10.1175/1520-0450(1972)011<1203:TUOMOS>2.0.CO;2).
"""

from __future__ import annotations

import numpy as np

#: the forecast columns corrected (outdoor T degC, RH %: the first two) and their physical bounds
COLUMNS = slice(0, 2)
_LO, _HI = np.array([-60.0, 0.0]), np.array([60.0, 100.0])


class ForecastMemory:
    """A forecast callable ``f(W, k, H) -> (H, 5)``: ``base`` corrected by the current context's
    mean past error.

    Parameters
    ----------
    base : callable
        The forecast corrected (e.g. persistence plus climatology).
    lead_steps : int
        Leads learned, steps (longer horizons hold the last lead's error).
    sample_every : int
        Decision steps between the samples of a day, steps.
    min_days : int
        Days a context must have been seen before its correction applies.
    hour_bins : int
        The error is also keyed by the hour of day of the forecast's issue, in this many bins
        (1: by context and lead only).
    steps_per_day : int
        Steps of a day (for the hour of a step), steps.
    enabled : bool
        False: the base forecast unchanged, nothing learned (ablation).

    Learned state (``sum_``, ``days_``: per context the summed errors (lead, 2) and the days
    seen) is plain data: :meth:`to_dict` / :meth:`from_dict`.
    """

    def __init__(self, base, lead_steps: int, sample_every: int = 12, min_days: int = 3,
                 hour_bins: int = 1, steps_per_day: int = 288, enabled: bool = True) -> None:
        if min(lead_steps, sample_every, min_days, hour_bins, steps_per_day) < 1:
            raise ValueError("ForecastMemory: lead_steps, sample_every, min_days, hour_bins and steps_per_day "
                             "must be >= 1")
        self.base, self.lead_steps, self.sample_every = base, int(lead_steps), int(sample_every)
        self.min_days, self.hour_bins, self.steps_per_day = int(min_days), int(hour_bins), int(steps_per_day)
        self.enabled = bool(enabled)
        self.name = f"{getattr(base, 'name', 'forecast')}+ccll"
        self.reset()

    def reset(self) -> None:
        """Forget everything learned."""
        self.sum_: dict[str, np.ndarray] = {}
        self.count_: dict[str, int] = {}
        self.days_: dict[str, int] = {}
        self.context = ""
        self._rows: dict[tuple[str, int], np.ndarray | None] = {}   # (cell, horizon) -> correction

    def key(self, context: str, k: int) -> str:
        """The memory cell of a forecast issued at step k on a day of ``context``."""
        if self.hour_bins == 1:
            return context
        return f"{context}|{(k % self.steps_per_day) * self.hour_bins // self.steps_per_day}"

    def mean_error(self, cell: str) -> np.ndarray | None:
        """(lead_steps, 2) mean error (truth - forecast) of T (K) and RH (%) in a cell (see
        :meth:`key`); None before its context has been seen on min_days days."""
        if self.days_.get(cell, 0) < self.min_days:
            return None
        return self.sum_[cell] / self.count_[cell]

    def _correction(self, cell: str, horizon: int) -> np.ndarray | None:
        """(horizon - 1, 2) mean errors of leads 1..horizon-1 (past lead_steps the last), cached
        until the memory learns again (the loop asks every step)."""
        key = (cell, horizon)
        if key not in self._rows:
            err = self.mean_error(cell)
            self._rows[key] = None if err is None else err[np.minimum(np.arange(1, horizon), self.lead_steps - 1)]
        return self._rows[key]

    def __call__(self, weather: np.ndarray, k: int, horizon: int) -> np.ndarray:
        out = self.base(weather, k, horizon)
        corr = self._correction(self.key(self.context, k), horizon) if self.enabled else None
        if corr is None:
            return out
        out = out.copy()
        block = out[1:, COLUMNS]   # row 0 is measured
        np.clip(block + corr, _LO, _HI, out=block)
        return out

    def learn_day(self, weather: np.ndarray, k0: int, steps: int, context: str) -> None:
        """Add the errors of the day's samples (decisions at k0, k0 + sample_every, ... whose
        lead_steps rows end inside the day) to ``context``."""
        if not self.enabled or not context:
            return
        L = self.lead_steps
        ks = range(k0, k0 + steps - L + 1, self.sample_every)
        if not len(ks):
            return
        W = np.asarray(weather, float)
        cells = set()
        for k in ks:
            c = self.key(context, k)
            self.sum_[c] = self.sum_.get(c, 0.0) + (W[k:k + L][:, COLUMNS] - self.base(W, k, L)[:, COLUMNS])
            self.count_[c] = self.count_.get(c, 0) + 1
            cells.add(c)
        for c in cells:
            self.days_[c] = self.days_.get(c, 0) + 1
        self._rows.clear()

    def to_dict(self) -> dict:
        return {"kind": "ccll.forecast_memory", "version": 1, "lead_steps": self.lead_steps,
                "sample_every": self.sample_every, "min_days": self.min_days, "enabled": self.enabled,
                "sum": {c: v.tolist() for c, v in self.sum_.items()}, "count": dict(self.count_),
                "days": dict(self.days_)}

    def set_state(self, d: dict) -> None:
        """Restore the learned state of :meth:`to_dict` (the base forecast stays)."""
        if d.get("kind") != "ccll.forecast_memory":
            raise ValueError(f"ForecastMemory: unknown state kind {d.get('kind')!r}")
        self.sum_ = {c: np.asarray(v, float) for c, v in d["sum"].items()}
        self.count_ = {c: int(v) for c, v in d["count"].items()}
        self.days_ = {c: int(v) for c, v in d["days"].items()}
        self._rows.clear()
