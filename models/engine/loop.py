"""The one closed loop every caller shares (simulate, benches, controller tests, the episode,
the edge replay and the simulated barn):

    for each step k:
        obs_k          = sensor(k, x_k, ...)  or observe(x_k, ...)      (what the controller sees)
        u_k            = ControlStep(obs_k, guidance)   (models/engine/step.py: estimate, decide on
                         every ``decide_every``-th step of the local day, in between the last
                         decision re-checked by the safety filter)
        x_k+1, flows_k = plant.step(x_k, plant.applied(u_k, ..., w_k), w_k, load_k)   (the actuators
                         follow u_k as their models allow)
        recorder.record(k, ...)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from models.climate import psychrometrics as psy
from models.control.base import Controller
from models.control.command import Command, Guidance
from models.engine.observe import observe
from models.engine.plant import Plant
from models.engine.recorder import Recorder
from models.engine.sensor import SensorStage
from models.engine.step import ControlStep, Estimator


class ClosedLoop:
    """Plant, controller and forecast wired together.

    Parameters
    ----------
    plant : Plant
    controller : Controller
        Answers ``decide(observation, guidance) -> Command`` (models/control/base.py).
    forecast : callable
        ``forecast(W, k, horizon) -> (horizon, 5)`` outdoor rows the controller is given.
    horizon_steps : int
        Forecast rows per observation; with a plant power limit (grid events) as many as the
        controller's ``forecast_steps`` asks for, and the observation carries the schedule
        over them.
    decide_every : int
        Decide every k-th step of the local day and hold the command in between (move
        blocking); 1: every step.
    sensor : SensorStage, optional
        A measurement stage between plant and controller; default: the exact state (observe()).
    estimator : Estimator, optional
        The estimate stage of the control step (models/engine/step.py); default none.
    """

    def __init__(self, plant: Plant, controller: Controller, forecast: Callable, horizon_steps: int,
                 decide_every: int = 1, sensor: SensorStage | None = None,
                 estimator: Estimator | None = None) -> None:
        self.step = ControlStep(controller, decide_every, estimator)
        self.plant, self.controller, self.forecast = plant, controller, forecast
        self.horizon_steps, self.decide_every, self.sensor = int(horizon_steps), int(decide_every), sensor

    def observation(self, k: int, x: np.ndarray, W: np.ndarray, u_prev: Command, load, hour: float, H: int):
        """What the controller is shown at step k (before the estimate stage)."""
        w, Wf = W[k], self.forecast(W, k, H)
        u_max = self.plant.limits_ahead(k, hour, H, len(W) - 1)
        g = self.plant.gas
        nh3 = float(g[0]) if g is not None else math.nan
        if self.sensor is None:
            obs = observe(k * self.plant.dt_s, x, w, Wf, u_prev, load, hour, u_max=u_max, nh3_ppm=nh3)
        else:
            obs = self.sensor(k, x, w, Wf, u_prev, load, hour, nh3)
            obs = obs if u_max is None else obs.with_(u_max=u_max)
        return obs

    def run(self, x: np.ndarray, u_prev: Command, W: np.ndarray, k0: int, loads: Sequence,
            guidance: Guidance | None, hours_local: np.ndarray,
            recorder: Recorder | None = None) -> tuple[np.ndarray, Command]:
        """Run steps k0 .. k0 + len(loads) - 1 over the weather array W (K, 5) from state x.

        loads[i] and hours_local[i] belong to step k0 + i; the recorder (if given) gets row i.
        Returns the state after the last step and the last command.
        """
        plant, step = self.plant, self.step
        if not plant.actuators.started:   # a run from a given state: the actuators at u_prev
            plant.actuators.reset(u_prev.as_array())
        H = self.horizon_steps   # a controller's look-ahead tail only serves scheduled power limits
        if plant.power_limit is not None:
            H = max(H, int(self.controller.forecast_steps))
        per_hour = 3600.0 / plant.dt_s
        held = u_prev
        for i, load in enumerate(loads):
            k, hour = k0 + i, float(hours_local[i])
            w = W[k]
            obs = self.observation(k, x, W, u_prev, load, hour, H)
            out = step(obs, guidance, round(hour * per_hour), held)
            cmd, held = out.cmd, out.held
            u_cmd = cmd.as_array()
            u, overridden = plant.applied(u_cmd, k, hour, w, cmd.safety_break)
            step.applied(u_cmd, w, load)   # what the controller commanded: the plant's own stays its own
            g = plant.gas
            x_next, fl = plant.step_row(x, u, w, load)
            if recorder is not None:
                rh, thi = self.recorded_rh_thi(obs, x)
                recorder.record(i, x, rh, thi, u, cmd, fl, out.diagnostics, out.was_held, out.decide_s, overridden)
                if g is not None:
                    recorder.record_gas(i, g, plant.gas_step_flows, obs.nh3_ppm)
            x = np.asarray(x_next, float)
            u_prev = cmd
        return x, u_prev

    def recorded_rh_thi(self, obs, x: np.ndarray) -> tuple[float, float]:
        """RH (%) and THI of the plant state x for the step record: those of the observation built
        from the exact state without a sensor stage, else of the true state the sensor stage
        read (RH before its clip)."""
        if self.sensor is None:
            return obs.rh_in_pct, obs.thi_in
        rh = self.sensor.state_rh_pct
        return rh, float(psy.thi_nrc(x[0], rh))
