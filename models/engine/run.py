"""One controller on a weather array with a fixed herd and guidance: the closed loop for
`barntwin simulate`, the controller tests and the benches (the episode adds growth and guidance).
"""

from __future__ import annotations

import numpy as np

from models.climate import simulator as sim
from models.climate.herd_load import HerdLoad, diurnal_loads
from models.control.command import Command, Guidance
from models.control.forecast import PerfectForecast
from models.engine.loop import ClosedLoop
from models.engine.plant import Plant
from models.engine.recorder import ENERGY_FLOWS, Recorder
from models.vocabulary import start_command


def run_closed_loop(controller, weather: np.ndarray, load: HerdLoad, spec, guidance: Guidance | None = None,
                    x0: np.ndarray | None = None, u0: Command | None = None, forecast=None,
                    horizon_steps: int = 12, dt_s: float = 300.0, start_hour_local: float = 0.0,
                    hours_local: np.ndarray | None = None, flows: tuple[str, ...] = ENERGY_FLOWS,
                    plant: Plant | None = None, sensor=None, estimator=None) -> dict[str, np.ndarray]:
    """Run ``controller`` on weather (K, 5) with the barn simulator as plant.

    Parameters
    ----------
    controller : ControllerBase
    weather : (K, 5) array
        Outdoor rows (W_NAMES), one per step.
    load : HerdLoad
        The herd; its heat follows the diurnal activity factor of each step's local hour.
    spec : BarnSpec
        The barn (plant); ``plant`` overrides it with a Plant of its own.
    guidance : Guidance, optional
        In force over the whole run (default: the fixed band).
    x0, u0 : optional
        Start state (default: steady state under u0) and start command (default START_COMMAND);
        the plant's actuators start at u0 either way.
    forecast : callable, optional
        ``forecast(W, k, H)``; default the true weather (PerfectForecast).
    hours_local : (K,) array, optional
        Local hour of each step (real weather in local time); default from start_hour_local.
    flows : tuple of str
        StepFlows fields to record.
    sensor, estimator : optional
        The closed loop's sensor stage and barn estimator (ClosedLoop).

    Returns
    -------
    dict
        Per-step arrays over K steps: t_in_c, rh_in_pct, thi_in, co2_ppm after each step, u (K, 5),
        e_kwh (K, 4) (fan, heater fuel, pad pump, lights), decide_s, n_interventions, every
        recorded flow by name, x (K+1, 4) with x[0] the start state, and ``recorder``.
    """
    weather = np.asarray(weather, float)
    K = weather.shape[0]
    hrs = ((start_hour_local + np.arange(K) * dt_s / 3600.0) % 24.0 if hours_local is None
           else np.asarray(hours_local, float))
    loads = diurnal_loads(load, hrs)
    plant = plant or Plant(spec, dt_s)
    u_prev = u0 or start_command()
    if x0 is None:
        x = plant.initial_state(weather[0], loads[0], u_prev.as_array())
    else:
        x = np.asarray(x0, float)
        plant.actuators.reset(u_prev.as_array())   # the actuators start at u0 as from the steady state
    controller.reset()
    loop = ClosedLoop(plant, controller, forecast or PerfectForecast(), horizon_steps, sensor=sensor,
                      estimator=estimator)
    rec = Recorder(K, flows=tuple(dict.fromkeys((*ENERGY_FLOWS, *flows))))
    x_end, _ = loop.run(x, u_prev, weather, 0, loads, guidance or Guidance(), hrs, rec)
    cols = rec.columns()
    xs = np.vstack([rec.x, x_end[None, :]])
    d = sim.derived(xs[1:], weather, plant.spec)
    out = {"t_in_c": xs[1:, 0], "rh_in_pct": d["rh_in_pct"], "thi_in": d["thi_in"], "co2_ppm": xs[1:, 3],
           "u": rec.u, "e_kwh": np.column_stack([cols[n] for n in ("e_fan_kwh", "fuel_kwh", "e_cool_kwh",
                                                                  "e_light_kwh")]),
           "decide_s": rec.decide_s, "n_interventions": cols["n_interventions"].astype(int), "x": xs,
           "recorder": rec}
    out.update({n: cols[n] for n in rec.flow_names})
    return out
