"""The one control step that the simulated loop, the episode, the edge runtime and the edge replay
share:

    observation (built by the caller: the plant state or the sensor stage in the simulation,
                 the validated reading on the barn, a step record in the replay)
    -> estimate      obs = estimator.correct(obs)                      (identity without one)
    -> decide-or-hold  on a decision slot u = controller.decide(obs, guidance); in between the
                       last decision held, re-checked by the controller's safety filter
    -> (the caller applies u and records)
    -> estimate      estimator.predict(u_applied, w, load)

Move blocking in time: the controller decides on every ``decide_every``-th slot of the local day
(slot = step of the local day, 0 at midnight) and whenever nothing is held (the first step, or
after a fallback command on the barn); on the other slots it holds its last decision.
"""

from __future__ import annotations

import time
from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np

from models.climate.herd_load import HerdLoad
from models.control.base import Controller
from models.control.command import Command, Guidance, Observation


@runtime_checkable
class Estimator(Protocol):
    """A state (and parameter) estimator between the observation and the controller."""

    def correct(self, obs: Observation) -> Observation:
        """The observation the controller sees, corrected with the step's measurements."""
        ...

    def predict(self, u_applied: np.ndarray, w: np.ndarray, load: HerdLoad) -> None:
        """Advance the estimate over the step under the applied command (5,), the outdoor
        conditions (5,) (W_NAMES) and the herd load."""
        ...


class StepOutcome(NamedTuple):
    """What one control step gives: the observation the controller saw, its command, the command
    to hold from now on, whether this step held, the wall time of decide-or-hold (s) and the
    controller's diagnostics of a decision (None on a held step)."""

    obs: Observation
    cmd: Command
    held: Command
    was_held: bool
    decide_s: float
    diagnostics: dict | None


class ControlStep:
    """Estimate -> decide-or-hold -> safety for one controller.

    Parameters
    ----------
    controller : Controller
        Decides, holds (re-checks a held command with its safety filter) and reports diagnostics.
    decide_every : int
        Decide on every k-th slot of the local day and hold in between; 1: every step.
    estimator : Estimator, optional
        Corrects the observation before the decision and is advanced with the applied command;
        None: the observation as built.
    """

    def __init__(self, controller: Controller, decide_every: int = 1, estimator: Estimator | None = None) -> None:
        if decide_every > 1 and controller.safety is None:
            raise ValueError("decide_every > 1 needs a controller with a safety filter")
        self.controller, self.decide_every, self.estimator = controller, int(decide_every), estimator

    def decides(self, slot: int, held: Command | None) -> bool:
        """Whether the controller decides at ``slot`` (step of the local day) given the held
        command (None: nothing held)."""
        return self.decide_every == 1 or held is None or slot % self.decide_every == 0

    def __call__(self, obs: Observation, guidance: Guidance | None, slot: int,
                 held: Command | None) -> StepOutcome:
        """The command of one step from its observation; ``held``: the decision held so far."""
        if self.estimator is not None:
            obs = self.estimator.correct(obs)
        ctrl = self.controller
        t0 = time.perf_counter()
        if not self.decides(slot, held):
            cmd = ctrl.hold(held, obs, guidance)
            return StepOutcome(obs, cmd, held, True, time.perf_counter() - t0, None)
        cmd = ctrl.decide(obs, guidance)
        dec = time.perf_counter() - t0
        keep = cmd if self.decide_every == 1 else Command.from_array(cmd.as_array(), reason=cmd.reason + " | held")
        return StepOutcome(obs, cmd, keep, False, dec, ctrl.diagnostics())

    def applied(self, u_applied: np.ndarray, w: np.ndarray, load: HerdLoad) -> None:
        """The command issued for the step, as the controller's actuator models follow it (never
        the plant's own actuators: a stuck damper is for the estimator to find); advances the
        estimator."""
        if self.estimator is not None:
            self.estimator.predict(u_applied, w, load)
