"""The one day cycle that the episode and the edge runtime share (the slow loop around the control
step, models/engine/step.py):

    start of day:  the guidance in force (the episode's growth and SARG of yesterday, the edge's
                   herd reference and context) -> the learners' proposals: the RL bias's action
                   applied to it, the tuner's weight multipliers set on the controller -> the
                   effective cost weights of the day
    each step:     the step's indicators (in the band in force, in the fixed evaluation band,
                   unsafe) and its reward, by :func:`step_indicators`; the edge sums them one
                   reading at a time in a :class:`DayTally`
    end of day:    the day's reward -> the learners updated

The multi-rate coupling is the source paper's (Amiri, "A Trans-Domain Digital Twin for Bio-Aware
Control of Climate and Energy in Cattle Fattening Barns Using Single-Episode Optimizer Learning",
arXiv preprint, 2026; code archive doi:10.5281/zenodo.21877123: "Multi-Rate Coupling Between
Loops").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from models.climate import psychrometrics as psy
from models.control.base import Controller
from models.control.command import Guidance
from models.control.rl_bias import BiasAction
from models.vocabulary import EVAL_BAND, in_band, step_reward, unsafe

#: the cost weights a day records (CostWeights fields)
WEIGHT_NAMES = ("a_c", "a_e", "a_sw", "b_bio")
#: the weights of a day without cost weights
NO_WEIGHTS = (math.nan,) * len(WEIGHT_NAMES)
#: THI above which a step counts as heat-stressed in the day's aggregate (LWSI "alert")
THI_HEAT = 74.0


class Learners(Protocol):
    """The learners of the day cycle (the episode's RL bias and tuner, the edge's bounded copies)."""

    def propose(self, context: str, phase: str, day: int, tune: bool) -> tuple[BiasAction | None, dict | None,
                                                                               list[dict]]:
        """(RL action of the day or None, weight multipliers or None, log records); tune: the
        controller has cost weights for the tuner to scale."""
        ...

    def learn(self, reward: float, day: int, context: str, phase: str, above_frac: float,
              below_frac: float, tune: bool) -> list[dict]:
        """Update from the day's reward and the shares of its steps above / below the band in
        force (tune as for :meth:`propose`); log records."""
        ...


@dataclass(frozen=True)
class DayStart:
    """What the start of a day puts in force: the guidance, the weight multipliers (None: the
    controller's own), the effective cost weights (WEIGHT_NAMES; NaN without a cost) and the
    learners' log records."""

    guidance: Guidance
    multipliers: dict | None
    weights: tuple
    log: list


class DayCycle:
    """Start and end of a day for one controller."""

    def __init__(self, controller: Controller) -> None:
        self.controller = controller

    def start(self, learners: Learners, guidance: Guidance, context: str, phase: str, day: int) -> DayStart:
        """The learners shape ``guidance`` (in force for ``day``) and the controller's weights."""
        ctrl = self.controller
        action, mult, log = learners.propose(context, phase, day, ctrl.has_cost)
        g = guidance if action is None else action.apply(guidance)
        weights = NO_WEIGHTS
        if ctrl.has_cost:
            ctrl.set_weight_multipliers(mult)
            ew = ctrl.effective_weights(g)
            weights = tuple(getattr(ew, n) for n in WEIGHT_NAMES)
        return DayStart(g, mult, weights, log)

    def end(self, learners: Learners, reward: float, day: int, context: str, phase: str,
            above_frac: float = math.nan, below_frac: float = math.nan) -> list[dict]:
        """The learners learn the day's reward; their log records."""
        return learners.learn(reward, day, context, phase, above_frac, below_frac, self.controller.has_cost)


def step_indicators(t_c, rh_pct, thi, co2_ppm, kwh, guidance: Guidance, n_head: float,
                    steps_per_day: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(in the band in force, in the fixed evaluation band, unsafe, step reward) of steps.

    Parameters
    ----------
    t_c, rh_pct, thi, co2_ppm : array_like
        Indoor temperature (degC), RH (%), THI (NRC 1971) and CO2 (ppm) of each step.
    kwh : array_like
        Final energy of each step (fans, heater fuel, pad pump, lights), kWh.
    guidance : Guidance
        The band in force.
    n_head : float
        Animals (or places of an empty barn) the energy scale of the reward is per.
    steps_per_day : int
        Steps of a day.
    """
    band = in_band(t_c, thi, rh_pct, guidance)
    fixed = in_band(t_c, thi, rh_pct, EVAL_BAND)
    bad = unsafe(t_c, rh_pct, thi, co2_ppm)
    return band, fixed, bad, step_reward(band, bad, kwh, n_head, steps_per_day)


@dataclass
class DayTally:
    """Sums over the trusted readings of the local day in progress (the edge's running form of
    the day's aggregate; plain fields, kept in the edge state)."""

    date: str = ""
    n: int = 0
    n_fallback: int = 0
    t_out_sum: float = 0.0
    rh_out_sum: float = 0.0
    wind_sum: float = 0.0
    t_out_min: float = float("inf")
    t_out_max: float = float("-inf")
    thi_over: int = 0           # readings with THI above THI_HEAT
    below_lct: int = 0          # readings with t_in below the herd's LCT
    above_band: int = 0
    below_band: int = 0
    comfort_fixed: int = 0      # readings inside the fixed evaluation band (EVAL_BAND)
    reward_sum: float = 0.0
    energy_kwh: float = 0.0

    def add(self, v: dict, kwh: float, guidance: Guidance, lct_c: float, n_head: float, steps_per_day: int) -> None:
        """One trusted reading ``v`` (t_in_c, rh_in_pct, co2_ppm, t_out_c, rh_out_pct, wind_ms) with
        the estimated energy of its step, kWh (NaN: none), under ``guidance``."""
        self.n += 1
        t, rh, co2 = v["t_in_c"], v["rh_in_pct"], v["co2_ppm"]
        thi = float(psy.thi_nrc(t, rh))
        self.t_out_sum += v["t_out_c"]
        self.rh_out_sum += v["rh_out_pct"]
        self.wind_sum += v["wind_ms"]
        self.t_out_min, self.t_out_max = min(self.t_out_min, v["t_out_c"]), max(self.t_out_max, v["t_out_c"])
        self.thi_over += int(thi > THI_HEAT)
        self.below_lct += int(t < lct_c)
        self.above_band += int(t > guidance.t_high_c or thi > guidance.thi_max)
        self.below_band += int(t < guidance.t_low_c)
        e = kwh if math.isfinite(kwh) else 0.0
        _, fixed, _, r = step_indicators(t, rh, thi, co2, e, guidance, n_head, steps_per_day)
        self.comfort_fixed += int(bool(fixed))
        self.energy_kwh += e
        self.reward_sum += float(r)

    def reward(self) -> float:
        """The day's reward: the mean step reward (NaN without a trusted reading)."""
        return self.reward_sum / self.n if self.n > 0 else math.nan

    def band_shares(self) -> tuple[float, float]:
        """Shares of the trusted readings above and below the band in force."""
        n = max(1, self.n)
        return self.above_band / n, self.below_band / n

    def means(self) -> dict:
        """The day's outdoor means and extremes (the CCLL context features)."""
        n = max(1, self.n)
        return {"tmean_c": self.t_out_sum / n, "rh_mean_pct": self.rh_out_sum / n,
                "wind_mean_ms": self.wind_sum / n, "tmin_c": self.t_out_min, "tmax_c": self.t_out_max}
