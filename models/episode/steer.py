"""Bounded day-to-day change of what the learners steer (the RL bias's action, the tuner's weight
multipliers): each day the applied value moves toward the learner's proposal by at most
MULT_RATE (multipliers, relative) or BIAS_RATE (biases, absolute), so that the MPC's weights
change smoothly rather than jumping between arms (docs/actuators.md "Smooth moves")."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from models.control.rl_bias import BiasAction

#: largest relative change of a weight multiplier per day
MULT_RATE = 0.1
#: largest change of a lattice bias per day, fraction of range
BIAS_RATE = 0.02


def toward_mult(prev: float, target: float, rate: float = MULT_RATE) -> float:
    """A multiplier moved from prev toward target by at most a factor (1 + rate)."""
    if prev <= 0.0 or target <= 0.0:
        return target
    return prev * min(1.0 + rate, max(1.0 / (1.0 + rate), target / prev))


def toward_bias(prev: float, target: float, rate: float = BIAS_RATE) -> float:
    """A bias moved from prev toward target by at most rate."""
    return prev + min(rate, max(-rate, target - prev))


def bounded_action(prev: dict | None, proposed: BiasAction) -> BiasAction:
    """The RL action applied today: yesterday's applied action (``prev``, BiasAction fields; None:
    the neutral action) moved toward the proposal."""
    p = prev or asdict(BiasAction())
    return BiasAction(comfort_mult=toward_mult(p["comfort_mult"], proposed.comfort_mult),
                      energy_mult=toward_mult(p["energy_mult"], proposed.energy_mult),
                      vent_bias=toward_bias(p["vent_bias"], proposed.vent_bias),
                      heat_bias=toward_bias(p["heat_bias"], proposed.heat_bias))


def bounded_multipliers(prev: dict | None, proposed: dict) -> dict:
    """The tuner's weight multipliers applied today: yesterday's (None: 1) moved toward the
    proposal."""
    prev = prev or {}
    return {k: toward_mult(float(prev.get(k, 1.0)), float(v)) for k, v in proposed.items()}


class EpisodeLearners:
    """The episode's learners for the day cycle (models/engine/day.py): the RL bias and the tuner
    of the episode state ``st``, what they apply moved smoothly from day to day (the steer of
    ``st``), switched by ``cfg`` (use_rl, use_tuner, tuner_period_days, n_days)."""

    def __init__(self, cfg, st) -> None:
        self.cfg, self.st = cfg, st

    def propose(self, context: str, phase: str, day: int, tune: bool) -> tuple[BiasAction | None, dict | None,
                                                                               list[dict]]:
        """The RL action of the day (None without RL) and, for a controller with cost weights,
        the tuner's multipliers (proposed at the start of each tuner period)."""
        cfg, st = self.cfg, self.st
        action = mult = None
        if cfg.use_rl:
            action = bounded_action(st.steer.get("rl"), st.rl.propose(context, phase))
            st.steer["rl"] = asdict(action)
        if tune:
            if cfg.use_tuner and (day - 1) % cfg.tuner_period_days == 0:
                st.tuner_m = st.tuner.propose()
            mult = st.steer["tuner"] = bounded_multipliers(st.steer.get("tuner"), st.tuner_m)
        return action, mult, []

    def learn(self, reward: float, day: int, context: str, phase: str, above_frac: float,
              below_frac: float, tune: bool) -> list[dict]:
        """The RL bias learns the day's reward; the tuner its period's mean (for a controller with
        cost weights)."""
        cfg, st = self.cfg, self.st
        if cfg.use_rl:
            st.rl.update(reward)
        if tune and cfg.use_tuner:
            st.tuner_acc.append(reward)
            if day % cfg.tuner_period_days == 0 or day == cfg.n_days:
                st.tuner.update(float(np.mean(st.tuner_acc)))
                st.tuner_acc = []
        return []
