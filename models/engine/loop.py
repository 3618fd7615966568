"""The one closed loop every caller shares (simulate, benches, controller tests, the episode,
the edge replay and the simulated barn):

    for each step k:
        obs_k          = sensor(k, x_k, ...)  or observe(x_k, ...)      (what the controller sees)
        u_k            = controller.decide(obs_k, guidance)               (every ``decide_every``-th
                         step; in between the last decision, re-checked by the safety filter)
        x_k+1, flows_k = plant.step(x_k, plant.applied(u_k, ..., w_k), w_k, load_k)   (the actuators
                         follow u_k as their models allow)
        recorder.record(k, ...)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from models.climate import psychrometrics as psy
from models.control.command import Command, Guidance, Observation
from models.engine.observe import observe
from models.engine.plant import Plant
from models.engine.recorder import Recorder


class ClosedLoop:
    """Plant, controller and forecast wired together.

    Parameters
    ----------
    plant : Plant
    controller : ControllerBase
        Answers ``decide(observation, guidance) -> Command``.
    forecast : callable
        ``forecast(W, k, horizon) -> (horizon, 5)`` outdoor rows the controller is given.
    horizon_steps : int
        Forecast rows per observation; with a plant power limit (grid events) as many as the
        controller's ``forecast_steps`` asks for, and the observation carries the schedule
        over them.
    decide_every : int
        Decide every k-th step and hold the command in between (move blocking); 1: every step.
    sensor : callable, optional
        ``sensor(k, x, w, W_horizon, u_prev, load, hour_local) -> Observation``: a measurement
        stage between plant and controller; default: the exact state (observe()).
    estimator : optional
        ``correct(obs) -> obs`` before the controller decides (the state and model it sees) and
        ``predict(u_applied, w, load)`` once the command is applied (models.estimation).
    """

    def __init__(self, plant: Plant, controller, forecast: Callable, horizon_steps: int,
                 decide_every: int = 1, sensor: Callable | None = None, estimator=None) -> None:
        if decide_every > 1 and getattr(controller, "safety", None) is None:
            raise ValueError("decide_every > 1 needs a controller with a safety filter")
        self.plant, self.controller, self.forecast = plant, controller, forecast
        self.horizon_steps, self.decide_every, self.sensor = int(horizon_steps), int(decide_every), sensor
        self.estimator = estimator

    def decide(self, obs: Observation, guidance: Guidance | None, k: int,
               held: Command) -> tuple[Command, Command, bool]:
        """(command, the command to hold from now on, whether this step held) at step k."""
        if self.decide_every > 1 and k % self.decide_every != 0:
            return self.controller.hold(held, obs, guidance), held, True
        cmd = self.controller.decide(obs, guidance)
        if self.decide_every == 1:   # nothing is ever held
            return cmd, cmd, False
        return cmd, Command.from_array(cmd.as_array(), reason=cmd.reason + " | held"), False

    def run(self, x: np.ndarray, u_prev: Command, W: np.ndarray, k0: int, loads: Sequence,
            guidance: Guidance | None, hours_local: np.ndarray,
            recorder: Recorder | None = None) -> tuple[np.ndarray, Command]:
        """Run steps k0 .. k0 + len(loads) - 1 over the weather array W (K, 5) from state x.

        loads[i] and hours_local[i] belong to step k0 + i; the recorder (if given) gets row i.
        Returns the state after the last step and the last command.
        """
        plant, dt = self.plant, self.plant.dt_s
        if not plant.actuators.started:   # a run from a given state: the actuators at u_prev
            plant.actuators.reset(u_prev.as_array())
        H = self.horizon_steps   # a controller's look-ahead tail only serves scheduled power limits
        if plant.power_limit is not None:
            H = max(H, int(getattr(self.controller, "forecast_steps", 0)))
        diag_of = (lambda: getattr(self.controller, "last_", None))
        held = u_prev
        for i, load in enumerate(loads):
            k = k0 + i
            w, hour = W[k], float(hours_local[i])
            Wf = self.forecast(W, k, H)
            u_max = plant.limits_ahead(k, hour, H, len(W) - 1)
            if self.sensor is None:
                obs = observe(k * dt, x, w, Wf, u_prev, load, hour, u_max=u_max)
            else:
                obs = self.sensor(k, x, w, Wf, u_prev, load, hour)
                obs = obs if u_max is None else replace(obs, u_max=u_max)
            if self.estimator is not None:
                obs = self.estimator.correct(obs)
            t0 = time.perf_counter()
            cmd, held, was_held = self.decide(obs, guidance, k, held)
            dec = time.perf_counter() - t0
            u, overridden = plant.applied(cmd.as_array(), k, hour, w, cmd.safety_break)
            if self.estimator is not None:
                self.estimator.predict(cmd.as_array(), w, load)
            x_next, fl = plant.step_row(x, u, w, load)
            if recorder is not None:
                if self.sensor is None:
                    rh, thi = obs.rh_in_pct, obs.thi_in
                else:
                    rh = getattr(self.sensor, "state_rh_pct", None)   # the sensor stage has it
                    if rh is None:
                        rh = float(psy.relative_humidity(x[0], x[2], w[4] * 100.0))
                    thi = float(psy.thi_nrc(x[0], rh))
                recorder.record(i, x, rh, thi, u, cmd, fl, None if was_held else diag_of(), was_held, dec,
                                overridden)
            x = np.asarray(x_next, float)
            u_prev = cmd
        return x, u_prev
