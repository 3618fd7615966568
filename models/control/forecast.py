"""Weather over the MPC horizon: perfect, persistence, persistence plus diurnal climatology, or
noisy with a seed.

Forecast information is part of the comparison protocol: every controller gets the same kind
(perfect, then noisy with a fixed seed, as in the forecast-uncertainty scenarios of BOPTEST:
Blum et al. 2021, J. Build. Perform. Simul. 14(5):586-610, doi:10.1080/19401493.2021.1986574). W rows are horizon steps, columns DISTURBANCES
("t_out_c","rh_out_pct","wind_ms","ghi_wm2","pressure_hpa"); row 0 is the current step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from models.control.npy_scalar import clip as _npclip

#: physical bounds used to keep noisy forecasts plausible, per disturbance column
_LO = np.array([-60.0, 0.0, 0.0, 0.0, 500.0])
_HI = np.array([60.0, 100.0, 60.0, 1400.0, 1100.0])


def _window(weather: np.ndarray, k: int, horizon: int) -> np.ndarray:
    """Rows k..k+H-1 of the weather array, padded with the last row past its end."""
    n = weather.shape[0]
    idx = np.minimum(np.arange(k, k + horizon), n - 1)
    return weather[idx]


@dataclass(frozen=True)
class PerfectForecast:
    """The true weather over the horizon (an oracle; upper bound on what forecasts give)."""

    name: str = "perfect"

    def __call__(self, weather: np.ndarray, k: int, horizon: int) -> np.ndarray:
        return _window(np.asarray(weather, float), k, horizon).copy()


@dataclass(frozen=True)
class PersistenceForecast:
    """Current outdoor conditions held over the horizon (what a barn computer has without a
    forecast service)."""

    name: str = "persistence"

    def __call__(self, weather: np.ndarray, k: int, horizon: int) -> np.ndarray:
        w = np.asarray(weather, float)[min(k, len(weather) - 1)]
        return np.repeat(w[None, :], horizon, axis=0)



class PersistenceClimatologyForecast:
    """Today's anomaly from the diurnal climatology of the past days, damped towards it with lead.

    f(k + j) = c(k + j) + rho^j (y_k - c(k)): c(s) is the mean of the ``days`` whole days before
    the current one at the same step of the day (slot s = step mod ``steps_per_day``), rho the
    lag-one autocorrelation of the anomalies y - c over those days, per column, in [0, 1]. This
    is the linear combination of persistence and climatology with the weight that minimises the
    mean squared error of an AR(1) anomaly (Murphy 1992, "Climatology, persistence, and their
    linear combination as standards of reference in skill scores", Weather and Forecasting 7(4):
    692-698, doi:10.1175/1520-0434(1992)007<0692:CPATLC>2.0.CO;2). Only rows up to k are read
    (no future data); with no whole past day it is persistence. Days are blocks of
    ``steps_per_day`` rows from the start of the weather array.
    """

    name = "persistence_climatology"

    def __init__(self, days: int = 14, steps_per_day: int = 288) -> None:
        if days < 1 or steps_per_day < 1:
            raise ValueError("PersistenceClimatologyForecast: days and steps_per_day must be >= 1")
        self.days, self.steps_per_day = int(days), int(steps_per_day)
        self._cache: tuple = (None, -1, None, None, {})

    def climatology(self, weather: np.ndarray, day: int) -> tuple[np.ndarray, np.ndarray] | None:
        """(c (steps_per_day, n_col), rho (n_col,)) of the whole days before ``day``; None on day 0."""
        d0 = max(0, day - self.days)
        if day <= d0:
            return None
        spd = self.steps_per_day
        past = np.asarray(weather[d0 * spd:day * spd], float).reshape(day - d0, spd, -1)
        c = past.mean(axis=0)
        a = (past - c).reshape(-1, past.shape[2])
        den = np.sum(a[:-1] ** 2, axis=0)
        num = np.sum(a[:-1] * a[1:], axis=0)
        rho = np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 1.0)
        return c, np.clip(rho, 0.0, 1.0)

    def __call__(self, weather: np.ndarray, k: int, horizon: int) -> np.ndarray:
        k = min(int(k), len(weather) - 1)
        now = np.asarray(weather[k], float)
        day = k // self.steps_per_day
        ref, d, c, rho = self._cache[:4]
        if ref is not weather or d != day:
            got = self.climatology(weather, day)
            c, rho = got if got is not None else (None, None)
            self._cache = (weather, day, c, rho, {})
        if c is None:
            return np.repeat(now[None, :], horizon, axis=0)
        spd = self.steps_per_day
        ext, damp, dark = self._day_rows(horizon)
        s = k % spd
        if now.shape == (5,) and ext.shape[1] == 5:
            return _rows(ext, damp, dark, c[s], now, s, horizon)
        rows = ext[s:s + horizon]   # c at slots (k + j) mod steps_per_day, j < horizon
        out = rows + damp * (now - c[s])[None, :]
        n = out.shape[1]
        np.clip(out, _LO[:n], _HI[:n], out=out)
        if n > 3:
            np.copyto(out[:, 3], 0.0, where=dark[s:s + horizon])  # no sun where none was seen
        out[0] = now
        return out

    def _day_rows(self, horizon: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For the day's climatology c and rho: c with its first ``horizon`` rows repeated after
        its last (so that the slots of a horizon are one slice), rho^lead (horizon, n_col) and
        where c has no sun, kept per horizon for the day."""
        c, rho, per_h = self._cache[2], self._cache[3], self._cache[4]
        hit = per_h.get(horizon)
        if hit is None:
            idx = np.arange(self.steps_per_day + horizon) % self.steps_per_day
            ext = c[idx]
            dark = ext[:, 3] <= 0.0 if c.shape[1] > 3 else np.zeros(len(ext), bool)
            hit = per_h[horizon] = (ext, rho[None, :] ** np.arange(horizon)[:, None], dark)
        return hit


@njit(cache=True)
def _rows(ext, damp, dark, c_now, now, s, horizon):
    """PersistenceClimatologyForecast's rows of the five columns, element by element in the
    operations of its array form: c(slot) + rho^lead (now - c(now)), clipped to _LO.._HI, no sun
    where the climatology has none, row 0 = now."""
    out = np.empty((horizon, 5))
    for j in range(horizon):
        for i in range(5):
            v = _npclip(ext[s + j, i] + damp[j, i] * (now[i] - c_now[i]), _LO[i], _HI[i])
            out[j, i] = 0.0 if i == 3 and dark[s + j] else v
    out[0] = now
    return out


class NoisyForecast:
    """Truth plus an AR(1) error whose standard deviation grows with lead time.

    err_j = phi * err_{j-1} + sqrt(1 - phi^2) * eps_j, scaled by sigma * sqrt(j / h_ref) at
    lead j steps (random-walk-like growth of forecast error); row 0 (now) is exact.
    sigma: per-column 1-h-lead standard deviation (degC, %RH, m/s, W/m2, hPa). Seeded and
    reproducible: the error for step k depends only on (seed, k), not on call history.
    """

    name = "noisy"

    def __init__(
        self,
        seed: int = 0,
        sigma_1h: tuple[float, ...] = (1.0, 5.0, 1.0, 60.0, 0.5),
        phi: float = 0.9,
        steps_per_hour: int = 12,
    ) -> None:
        if not 0.0 <= phi < 1.0:
            raise ValueError("NoisyForecast.phi must be in [0, 1)")
        self.seed = int(seed)
        self.sigma_1h = np.asarray(sigma_1h, float)
        self.phi = float(phi)
        self.steps_per_hour = int(steps_per_hour)

    def __call__(self, weather: np.ndarray, k: int, horizon: int) -> np.ndarray:
        truth = _window(np.asarray(weather, float), k, horizon)
        rng = np.random.default_rng([self.seed, int(k)])
        eps = rng.standard_normal(truth.shape)
        err = np.zeros_like(truth)
        s = np.sqrt(1.0 - self.phi**2)
        for j in range(1, horizon):
            err[j] = self.phi * err[j - 1] + s * eps[j]
        lead = np.sqrt(np.arange(horizon) / self.steps_per_hour)[:, None]
        out = truth + err * self.sigma_1h * lead
        out = np.clip(out, _LO[: out.shape[1]], _HI[: out.shape[1]])
        if out.shape[1] > 3:
            out[:, 3] = np.where(truth[:, 3] <= 0.0, 0.0, out[:, 3])  # no sun at night
        return out


def make_forecast(kind: str, seed: int = 0, steps_per_day: int = 288):
    """'perfect' | 'persistence' | 'persistence_climatology' | 'noisy' -> a forecast callable
    f(weather, k, H) -> (H, 5); steps_per_day: the day length of the climatology, steps."""
    if kind == "perfect":
        return PerfectForecast()
    if kind == "persistence":
        return PersistenceForecast()
    if kind == "persistence_climatology":
        return PersistenceClimatologyForecast(steps_per_day=steps_per_day)
    if kind == "noisy":
        return NoisyForecast(seed=seed)
    raise ValueError(f"unknown forecast kind {kind!r}: use perfect, persistence, persistence_climatology "
                     "or noisy")
