"""The plant of the closed loop: the barn climate simulator under the herd load.

The plant's barn spec may differ from the one the controller's predictor uses (plant-model
mismatch); an optional power limit caps the actuators by time of day (grid events) before the
command reaches the barn.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from models.climate import simulator as sim
from models.climate.herd_load import HerdLoad
from models.climate.spec import BarnSpec


@dataclass(frozen=True)
class Plant:
    """The true barn, one step at a time.

    Parameters
    ----------
    spec : BarnSpec
        The barn that is simulated.
    dt_s : float
        Step length, s.
    power_limit : callable, optional
        ``power_limit(k, hour_local) -> (5,)`` the largest fraction of capacity each actuator may
        run at during step k (U_NAMES order); None: no limit.
    """

    spec: BarnSpec
    dt_s: float = 300.0
    power_limit: Callable[[int, float], np.ndarray] | None = None

    def initial_state(self, w0: np.ndarray, load: HerdLoad, u0: np.ndarray) -> np.ndarray:
        """The steady state under the first weather row, the herd and the start command, (4,)."""
        return np.asarray(sim.initial_state(w0, self.spec, load, np.asarray(u0, float)), float)

    def applied(self, u: np.ndarray, k: int, hour_local: float) -> np.ndarray:
        """The command the barn receives: ``u`` capped by the power limit of step k."""
        if self.power_limit is None:
            return u
        return np.minimum(u, self.power_limit(k, hour_local))

    def limits_ahead(self, k: int, hour_local: float, n: int, k_last: int | None = None) -> np.ndarray | None:
        """(n, 5) the power limit of steps k .. k+n-1 (the schedule of grid events, known in
        advance), steps past ``k_last`` (the last weather row) held at it as the forecast holds
        its last row; None without a power limit."""
        if self.power_limit is None:
            return None
        dh = self.dt_s / 3600.0
        last = k + n - 1 if k_last is None else k_last
        return np.array([self.power_limit(min(k + j, last), (hour_local + min(j, max(last - k, 0)) * dh) % 24.0)
                         for j in range(n)], float)

    def step(self, x: np.ndarray, u: np.ndarray, w: np.ndarray, load: HerdLoad):
        """x_next (4,) and the StepFlows of one step (simulator.step)."""
        return sim.step(x, u, w, load, self.spec, self.dt_s)

    def step_row(self, x: np.ndarray, u: np.ndarray, w: np.ndarray, load: HerdLoad):
        """x_next (4,) and the flows of one step as one (len(FLOW_NAMES),) row (simulator.step_row)."""
        return sim.step_row(x, u, w, load, self.spec, self.dt_s)
