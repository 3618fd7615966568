"""Bounded online fine-tuning on the barn: RL bias values, tuner multipliers, context priors.

The edge continues the learners the package carries (models.control.rl_bias.RLBias and
models.control.tuner.BayesTuner, the same classes as the episode) from observed daily rewards,
inside documented limits (docs/edge.md "Online adaptation"):

* daily reward clipped to [-REWARD_CLIP, REWARD_CLIP] before any update, so a bad day (or a
  sensor fault that slipped through) cannot push a value without bound; RL values are averages
  of clipped rewards, hence inside the same interval;
* RL: in a cell the bandit has tried, its best arm with probability 1 - eps, eps capped at
  EPSILON_MAX on the barn; in a cell never tried, RLBias.propose (which tries untried arms
  first). The arms themselves are bounded adjustments of the guidance (rl_bias.default_actions);
* tuner multipliers kept within a trust region of +-TUNER_TRUST_LOG2 (log2) around the
  package's best multipliers and inside the tuner's own box [2^-bound, 2^bound];
* per-context prior offsets on vent_bias / heat_bias moved by ETA_PRIOR x (share of the day
  above the band - share below) and clipped to +-PRIOR_OFFSET_MAX.
Every change is returned as a log record (kind, key, before, after, reward).
"""

from __future__ import annotations

import math

import numpy as np

from models.control.rl_bias import RLBias
from models.control.tuner import BayesTuner

REWARD_CLIP = 2.0
EPSILON_MAX = 0.05
TUNER_TRUST_LOG2 = 0.5
PRIOR_OFFSET_MAX = 0.2
ETA_PRIOR = 0.05
TUNER_PERIOD_DAYS = 7


class EdgeAdapter:
    """Holds the edge copies of the learners; plain-data state through to_dict/from_dict."""

    def __init__(self, rl: RLBias, tuner: BayesTuner, tuner_center: dict[str, float],
                 offsets: dict | None = None, tuner_m: dict | None = None, days: int = 0,
                 tuner_acc: list | None = None, enabled: bool = True) -> None:
        self.rl, self.tuner = rl, tuner
        self.rl.epsilon = min(self.rl.epsilon, EPSILON_MAX)
        self.rl.epsilon_min = min(self.rl.epsilon_min, EPSILON_MAX)
        self.tuner_center = {k: float(v) for k, v in tuner_center.items()}
        self.offsets = {k: [float(a), float(b)] for k, (a, b) in (offsets or {}).items()}
        self.tuner_m = dict(tuner_m) if tuner_m else dict(self.tuner_center)
        self.days = int(days)
        self.tuner_acc = list(tuner_acc or [])
        self.enabled = bool(enabled)

    # ---- start of day -----------------------------------------------------------------
    def bound_multipliers(self, m: dict[str, float]) -> dict[str, float]:
        """Clip proposed multipliers into the trust region and the tuner box (log2 space)."""
        out = {}
        for k, v in m.items():
            c = math.log2(max(self.tuner_center.get(k, 1.0), 1e-9))
            z = math.log2(max(float(v), 1e-9))
            z = min(c + TUNER_TRUST_LOG2, max(c - TUNER_TRUST_LOG2, z))
            z = min(self.tuner.bound, max(-self.tuner.bound, z))
            out[k] = float(2.0 ** z)
        return out

    def start_day(self, context: str, phase: str):
        """(RL action of the day, weight multipliers of the day, log records)."""
        log = []
        rl = self.rl
        k = rl.key(context, phase)
        n = rl.n.get(k)
        rng = np.random.default_rng([rl.seed, rl.steps, 11])
        if rl.enabled and n and sum(n) > 0 and rng.random() >= rl._eps():
            # a cell the bandit has tried: exploit its best arm (explore with probability eps)
            a = rl._best(rl.q[k], n)
            rl._pending = (k, a)
            action = rl.actions[a]
        else:   # new cell (or exploration): the bandit's own rule (untried arms first)
            action = rl.propose(context, phase)
        if self.enabled and self.tuner.enabled and self.days % TUNER_PERIOD_DAYS == 0:
            before = dict(self.tuner_m)
            self.tuner_m = self.bound_multipliers(self.tuner.propose())
            # credit the reward to what is applied (the bounded multipliers), not the raw proposal
            self.tuner._pending = [math.log2(self.tuner_m[nm]) for nm in self.tuner.names]
            log.append({"kind": "tuner_propose", "key": "", "before": before, "after": dict(self.tuner_m),
                        "reward": math.nan})
        return action, dict(self.tuner_m), log

    def propose(self, context: str, phase: str, day: int, tune: bool):
        """The day cycle's start (models/engine/day.py Learners): :meth:`start_day`."""
        return self.start_day(context, phase)

    def learn(self, reward: float, day: int, context: str, phase: str, above_frac: float,
              below_frac: float, tune: bool) -> list[dict]:
        """The day cycle's end (models/engine/day.py Learners): :meth:`end_day`."""
        return self.end_day(context, phase, reward, above_frac, below_frac)

    def prior_offset(self, context: str) -> tuple[float, float]:
        v = self.offsets.get(context, [0.0, 0.0])
        return float(v[0]), float(v[1])

    # ---- end of day -------------------------------------------------------------------
    def end_day(self, context: str, phase: str, reward: float, above_frac: float, below_frac: float) -> list[dict]:
        """Update the learners from the day's reward and comfort deviations; returns log records."""
        log = []
        self.days += 1
        if not math.isfinite(reward):
            return [{"kind": "skip", "key": f"{context}|{phase}", "before": None, "after": None,
                     "reward": reward}]
        r = float(np.clip(reward, -REWARD_CLIP, REWARD_CLIP))
        if self.enabled and self.rl.enabled and self.rl._pending is not None:
            k, a = self.rl._pending
            before = self.rl.q.get(k, [0.0] * len(self.rl.actions))[a]
            self.rl.update(r)
            log.append({"kind": "rl_update", "key": f"{k}#{a}", "before": before,
                        "after": self.rl.q[k][a], "reward": r})
        else:
            self.rl._pending = None
        if self.enabled and self.tuner.enabled:
            self.tuner_acc.append(r)
            if self.days % TUNER_PERIOD_DAYS == 0 and self.tuner._pending is not None:
                self.tuner.update(float(np.mean(self.tuner_acc)))
                log.append({"kind": "tuner_update", "key": "", "before": None,
                            "after": dict(self.tuner_m), "reward": float(np.mean(self.tuner_acc))})
                self.tuner_acc = []
        if self.enabled and context and math.isfinite(above_frac) and math.isfinite(below_frac):
            v0, h0 = self.prior_offset(context)
            d = ETA_PRIOR * (above_frac - below_frac)
            v1 = float(np.clip(v0 + d, -PRIOR_OFFSET_MAX, PRIOR_OFFSET_MAX))
            h1 = float(np.clip(h0 - d, -PRIOR_OFFSET_MAX, PRIOR_OFFSET_MAX))
            if (v1, h1) != (v0, h0):
                self.offsets[context] = [v1, h1]
                log.append({"kind": "prior_offset", "key": context, "before": [v0, h0],
                            "after": [v1, h1], "reward": r})
        return log

    def to_dict(self) -> dict:
        return {"rl": self.rl.to_dict(), "rl_pending": list(self.rl._pending) if self.rl._pending else None,
                "tuner": self.tuner.to_dict(), "tuner_center": dict(self.tuner_center),
                "offsets": {k: list(v) for k, v in self.offsets.items()}, "tuner_m": dict(self.tuner_m),
                "days": self.days, "tuner_acc": list(self.tuner_acc), "enabled": self.enabled}

    @classmethod
    def from_dict(cls, d: dict) -> EdgeAdapter:
        rl = RLBias.from_dict(d["rl"])
        if d.get("rl_pending"):
            rl._pending = (str(d["rl_pending"][0]), int(d["rl_pending"][1]))
        return cls(rl, BayesTuner.from_dict(d["tuner"]), d["tuner_center"], d.get("offsets"),
                   d.get("tuner_m"), d.get("days", 0), d.get("tuner_acc"), d.get("enabled", True))
