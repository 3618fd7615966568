"""A deterministic toy episode that streams through EpisodeStream (driven by test_stream.py).

State after day d is a float carried in the checkpoint; each day's 288 step rows depend on the
state and a per-day seeded generator, so any lost or repeated day changes the final numbers.
"""

import sys
import time

import numpy as np
import pandas as pd

from warehouse.kstore import KStore
from warehouse.stream import EpisodeStream


def main(kstore_path: str, n_days: int, sleep_s: float) -> None:
    stream = EpisodeStream(KStore(kstore_path), run_id="toy-s7", scenario="toy", config_hash="c0ffee",
                           seed=7, n_days=n_days, flush_days=3)
    resume = stream.open()
    x = resume.state["x"] if resume.state else 0.0
    for day in range(resume.days_done + 1, n_days + 1):
        rng = np.random.default_rng([7, day])
        noise = rng.normal(size=288)
        t = x + np.cumsum(noise) * 0.01
        x = float(t[-1])
        steps = pd.DataFrame({"step": np.arange(288), "t_in_c": t})
        stream.add_day(day, steps, {"x_end": x, "t_mean": float(t.mean())}, checkpoint=lambda x=x: {"x": x})
        time.sleep(sleep_s)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]))
