"""The interface every controller meets the loops through, and the base that implements it.

In the scikit-learn manner: ``__init__`` stores parameters and nothing else that a run changes;
state a run builds up (actuator memory, hysteresis latches, the weight multipliers in force) is
held in attributes ending in ``_``, read and written only through :meth:`get_state` and
:meth:`set_state`; :meth:`diagnostics` hands out those of the last decision (cost terms).

The closed loop (models/engine/step.py), the episode's day cycle (models/engine/day.py) and the
edge runtime use only what :class:`Controller` declares; they probe no attribute.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from models.control.command import Command, Guidance, Observation

if TYPE_CHECKING:
    from models.control.cost import CostWeights
    from models.control.safety import SafetyFilter


@runtime_checkable
class Controller(Protocol):
    """What a controller declares to the loops.

    Attributes
    ----------
    name : str
        Label of the controller in records.
    safety : SafetyFilter or None
        The filter that checks every command, a held one included (None: commands pass
        unchecked; such a controller cannot hold a decision over several steps).
    forecast_steps : int
        Forecast rows a decision reads (0: only the loop's own horizon).
    has_cost : bool
        Whether the controller scores candidates with cost weights (then
        :meth:`effective_weights` and :meth:`set_weight_multipliers` act).
    """

    name: str
    safety: SafetyFilter | None
    forecast_steps: int
    has_cost: bool

    def reset(self) -> None: ...

    def decide(self, observation: Observation, guidance: Guidance | None = None) -> Command: ...

    def hold(self, command: Command, observation: Observation, guidance: Guidance | None) -> Command: ...

    def diagnostics(self) -> dict: ...

    def effective_weights(self, guidance: Guidance | None) -> CostWeights: ...

    def set_weight_multipliers(self, multipliers: dict[str, float] | None) -> None: ...

    def observe_applied(self, u_prev: np.ndarray, u_applied: np.ndarray) -> None: ...

    def get_state(self) -> dict: ...

    def set_state(self, state: dict) -> None: ...


class ControllerBase:
    """decide(observation, guidance) -> Command, with every other member of :class:`Controller`
    at its default: no safety filter, no forecast of its own, no cost weights, no state."""

    name = "controller"
    safety: SafetyFilter | None = None
    forecast_steps = 0
    has_cost = False

    def reset(self) -> None:
        """Forget what a run built up (memory, latches, diagnostics)."""
        self.last_: dict = {}

    def decide(self, observation: Observation, guidance: Guidance | None = None) -> Command:
        raise NotImplementedError

    def diagnostics(self) -> dict:
        """The diagnostics of the last decision (cost terms of the chosen candidate, candidate
        counts; empty for a controller without them)."""
        return self.last_

    def effective_guidance(self, guidance: Guidance | None) -> Guidance:
        """The guidance the controller acts on (a fixed one for controllers that ignore it)."""
        return guidance if guidance is not None else Guidance()

    def hold(self, command: Command, observation: Observation, guidance: Guidance | None) -> Command:
        """A command held from an earlier decision, checked again by the safety filter."""
        if self.safety is None:
            return command
        return self.safety.apply(command, observation, self.effective_guidance(guidance))

    def effective_weights(self, guidance: Guidance | None) -> CostWeights:
        """The cost weights under ``guidance``; only for controllers with ``has_cost``."""
        raise TypeError(f"controller {self.name!r} has no cost weights")

    def set_weight_multipliers(self, multipliers: dict[str, float] | None) -> None:
        """Scale the cost weights by a tuner's multipliers (no-op for controllers without a cost)."""

    def observe_applied(self, u_prev: np.ndarray, u_applied: np.ndarray) -> None:
        """Take note of a command applied without a decision (a fallback; no-op by default)."""

    def get_state(self) -> dict:
        """The run state as JSON-able plain data (checkpoints, packages)."""
        return {}

    def set_state(self, state: dict) -> None:
        """Restore what :meth:`get_state` returned."""
