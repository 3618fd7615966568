"""The SARG reference shared by the runs of a study: one key for runs that differ only in their
controller, prices, uncertainty or grid events; the disk copy reads back exactly; a run scored on
the shared copy gives the row it gives on its own reference."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from models.episode import EpisodeConfig, reference_growth
from models.evaluation import runs
from models.evaluation.runs import RunKey, reference_for, reference_key, run_scenario
from models.guidance.sarg import sarg_reference
from warehouse import segments

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from _episode_growth_standin import synthetic_weather

REPO = Path(__file__).resolve().parents[3]
START = "2017-01-10"


def _base(**kw) -> EpisodeConfig:
    herd = yaml.safe_load((REPO / "config" / "herd_default.yaml").read_text())["herd"]
    return EpisodeConfig(**{"n_days": 3, "start_date": START, "growth": herd, **kw})


def test_runs_differing_in_controller_prices_uncertainty_or_grid_share_the_key():
    base = _base()
    keys = {reference_key(RunKey(s, 0, START, 3, prices=p, uncertainty=u, grid=g).config(base))
            for s in ("B0", "B3", "B3-no_sarg", "B3-qlpv_predictor") for p in ("eu", "iran")
            for u in ("", "uncertain") for g in ("", "none")}
    assert len(keys) == 1


def test_the_herd_seed_and_days_change_the_key():
    base = _base()
    k = reference_key(RunKey("B3", 0, START, 3).config(base))
    others = [RunKey("B3", 1, START, 3), RunKey("B3", 0, START, 4), RunKey("B3", 0, START, 3, warmup=1, herd="mid")]
    assert all(reference_key(r.config(base)) != k for r in others)
    assert reference_key(RunKey("B3", 0, START, 3).config(_base(n_head=60))) != k


def test_the_process_keeps_one_build_per_key_and_hands_out_copies(monkeypatch):
    calls = []
    monkeypatch.setattr(runs, "_REFERENCES", {})
    real = runs.sarg_reference
    monkeypatch.setattr(runs, "sarg_reference", lambda g, n: calls.append(n) or real(g, n))
    cfg = RunKey("B3", 0, START, 3).config(_base())
    a = reference_for(cfg)
    a.loc[0, "bw_ref_kg"] = -1.0                      # a caller's change stays its own
    b = reference_for(RunKey("B0", 0, START, 3, prices="iran").config(_base()))
    assert calls == [3] and b.loc[0, "bw_ref_kg"] > 0
    pd.testing.assert_frame_equal(b, sarg_reference(reference_growth(cfg), 3), check_exact=True)


def test_the_disk_copy_reads_back_exactly_and_is_built_once(tmp_path):
    cfg = RunKey("B3", 0, START, 3).config(_base())
    built = []

    def build():
        built.append(1)
        return sarg_reference(reference_growth(cfg), cfg.n_days)

    a = segments.read_or_write_reference(tmp_path, reference_key(cfg), "v1", build)
    b = segments.read_or_write_reference(tmp_path, reference_key(cfg), "v1", build)
    assert built == [1]
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    segments.read_or_write_reference(tmp_path, reference_key(cfg), "v2", build)   # another code version
    assert built == [1, 1]


def test_a_run_on_the_shared_copy_scores_as_on_its_own_reference(tmp_path):
    base = _base(n_days=2)
    run = RunKey("B0", 0, START, 2)
    cfg = run.config(base)
    shared = segments.read_or_write_reference(tmp_path, reference_key(cfg), "v", lambda: reference_for(cfg))
    w = synthetic_weather(START, 2)
    own = run_scenario(w, None, run, base)
    via = run_scenario(w, None, run, base, sarg_ref=shared)
    assert set(own.row) == set(via.row)
    for k, v in own.row.items():
        if k in ("steps_per_s", "wall_s"):           # the run's timing
            continue
        assert (v == via.row[k]) or (isinstance(v, float) and np.isnan(v) and np.isnan(via.row[k])), k
