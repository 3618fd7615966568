"""RL bias and Bayesian tuner move toward a known optimum on synthetic problems."""

import json

import numpy as np

from models.control.command import Guidance
from models.control.rl_bias import NEUTRAL, BiasAction, RLBias
from models.control.tuner import BayesTuner


def test_bandit_finds_best_arm_per_context():
    actions = [BiasAction(c, 1.0, 0.0, 0.0) for c in (0.8, 1.0, 1.25)]
    best = {"hot": 2, "cold": 0}
    rl = RLBias(actions=actions, epsilon=0.3, seed=1)
    rng = np.random.default_rng(0)
    for day in range(300):
        ctx = "hot" if day % 2 else "cold"
        a = rl.propose(ctx, "P2")
        r = (1.0 if actions.index(a) == best[ctx] else 0.0) + 0.3 * rng.standard_normal()
        rl.update(r)
    assert rl.greedy("hot", "P2") == actions[2]
    assert rl.greedy("cold", "P2") == actions[0]


def test_bandit_serialises_and_ablation_is_neutral():
    rl = RLBias(seed=2)
    for _ in range(5):
        rl.propose("c1", "P1"); rl.update(1.0)
    d = json.loads(json.dumps(rl.to_dict()))
    rl2 = RLBias.from_dict(d)
    assert rl2.q == rl.q and rl2.propose("c1", "P1") == rl.propose("c1", "P1")
    off = RLBias(enabled=False)
    assert off.propose("c1", "P1") == NEUTRAL


def test_bias_action_is_bounded():
    g = Guidance(vent_bias=0.99)
    g2 = BiasAction(1.25, 0.8, 0.05, 0.0).apply(g)
    assert g2.vent_bias == 1.0 and np.isclose(g2.comfort_weight_adj, 1.25)


def test_tuner_moves_toward_known_best_weights():
    target = np.array([0.5, -0.5])  # log2 multipliers of the optimum

    def reward(m):
        z = np.log2([m["a_c"], m["a_e"]])
        return -float(np.sum((z - target) ** 2))

    t = BayesTuner(names=("a_c", "a_e"), seed=0, n_init=4)
    first = None
    for i in range(14):
        m = t.propose()
        r = reward(m)
        first = r if first is None else first
        t.update(r)
    b = t.best()
    dist = np.linalg.norm(np.log2([b["a_c"], b["a_e"]]) - target)
    assert dist < 0.25
    assert reward(b) > first  # better than the neutral start


def test_tuner_deterministic_and_json_roundtrip():
    def run():
        t = BayesTuner(names=("a_c",), seed=5, n_init=2)
        for _ in range(5):
            m = t.propose(); t.update(-abs(np.log2(m["a_c"]) - 0.3))
        return t
    a, b = run(), run()
    assert a.X == b.X
    c = BayesTuner.from_dict(json.loads(json.dumps(a.to_dict())))
    assert c.propose() == a.propose()
