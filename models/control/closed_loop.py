"""A minimal closed loop (controller -> simulator plant) for controller tests and benches.

The coupled multi-rate episode (growth, guidance, KStore) is models/episode (issue 6); this
loop only runs one controller on a weather array with a fixed herd and guidance, and returns
the 5-min trace as arrays, so that controllers can be compared on identical inputs
(barn-physics-and-metrics.md 5.4).
"""

from __future__ import annotations

import time

import numpy as np

from models.control.command import Command, Guidance, Observation
from models.control.forecast import PerfectForecast


def run_closed_loop(controller, weather: np.ndarray, load, spec, guidance: Guidance | None = None,
                    x0: np.ndarray | None = None, u0: Command | None = None,
                    forecast=None, horizon_steps: int = 12, dt_s: float = 300.0,
                    start_hour_local: float = 0.0, hours_local: np.ndarray | None = None,
                    ) -> dict[str, np.ndarray]:
    """Run ``controller`` on weather (K, 5) with the mechanistic simulator as plant.

    Returns arrays over K steps: t_in_c, rh_in_pct, thi_in, co2_ppm, u (K, 5), e_kwh (K, 4)
    (fan, heater fuel, cooler, lights), decide_s (wall), decide_cpu_s, n_interventions, and the
    states x (K+1, 4). hours_local (K,) overrides start_hour_local (real weather in local time).
    """
    from models.climate import simulator as sim

    g = guidance or Guidance()
    fc = forecast or PerfectForecast()
    weather = np.asarray(weather, float)
    K = weather.shape[0]
    u_prev = u0 or Command(0.2, 0.0, 0.0, 0.28, 0.0)
    x = sim.initial_state(weather[0], spec, load, u_prev.as_array()) if x0 is None else np.asarray(x0, float)
    xs = np.empty((K + 1, x.shape[-1])); xs[0] = x
    U = np.empty((K, 5)); E = np.empty((K, 4)); dec = np.empty(K); cpu = np.empty(K)
    nint = np.zeros(K, int)
    hrs = (start_hour_local + np.arange(K) * dt_s / 3600.0) % 24.0 if hours_local is None \
        else np.asarray(hours_local, float)
    controller.reset()
    for k in range(K):
        w = weather[k]
        d = sim.derived(x, w, spec)
        obs = Observation(time_s=k * dt_s, x=x, w=w, W=fc(weather, k, horizon_steps), u_prev=u_prev,
                          load=load, t_in_c=float(x[0]), rh_in_pct=float(d["rh_in_pct"]),
                          co2_ppm=float(x[3]), thi_in=float(d["thi_in"]),
                          hour_local=float(hrs[k]))
        t0, c0 = time.perf_counter(), time.process_time()
        cmd = controller.decide(obs, g)
        dec[k], cpu[k] = time.perf_counter() - t0, time.process_time() - c0
        nint[k] = len(cmd.interventions)
        u = cmd.as_array()
        x, fl = sim.step(x, u, w, load, spec, dt_s)
        U[k] = u
        E[k] = [float(fl.e_fan_kwh), float(fl.fuel_kwh), float(fl.e_cool_kwh), float(fl.e_light_kwh)]
        xs[k + 1] = x
        u_prev = cmd
    d = sim.derived(xs[1:], weather, spec)
    return {"t_in_c": xs[1:, 0], "rh_in_pct": d["rh_in_pct"], "thi_in": d["thi_in"],
            "co2_ppm": xs[1:, 3], "u": U, "e_kwh": E, "decide_s": dec, "decide_cpu_s": cpu, "n_interventions": nint, "x": xs}


def synthetic_weather(days: float, t_mean_c: float, t_amp_k: float, rh_mean_pct: float = 40.0,
                      rh_amp_pct: float = 15.0, ghi_max_wm2: float = 800.0, pressure_hpa: float = 868.6,
                      wind_ms: float = 2.0, dt_s: float = 300.0, seed: int | None = None) -> np.ndarray:
    """A diurnal outdoor series (K, 5): temperature peaking at 15 h, RH in antiphase, a clear-sky
    half-sine sun 6-18 h (no weather file needed for tests). Optional seeded noise."""
    K = round(days * 86400 / dt_s)
    h = (np.arange(K) * dt_s / 3600.0) % 24.0
    t = t_mean_c + t_amp_k * np.cos(2 * np.pi * (h - 15.0) / 24.0)
    rh = np.clip(rh_mean_pct - rh_amp_pct * np.cos(2 * np.pi * (h - 15.0) / 24.0), 5, 100)
    ghi = ghi_max_wm2 * np.clip(np.sin(np.pi * (h - 6.0) / 12.0), 0, None)
    if seed is not None:
        rng = np.random.default_rng(seed)
        t = t + np.cumsum(rng.normal(0, 0.05, K))
    return np.column_stack([t, rh, np.full(K, wind_ms), ghi, np.full(K, pressure_hpa)])
