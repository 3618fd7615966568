"""Benchmark: SETD package build, write and load, and the edge controller's latency per reading.

Targets (issue 7): load < 200 ms, decision < 2 ms per reading (median and p99), on 2 cores and on
one core (`taskset -c 0`, the barn computer is small). The baseline measured in the same run is
the B0 thermostat's decision on the same readings.

The package comes from a real 2-day B3 episode (real climate, MPC and growth barn mode, default
MPC size unless --small) on a synthetic winter sine; for the build time at full size its step
records are tiled to 1000 days (288,000 rows) spread over the 12 x 5 context-phase grid, since
the build cost depends on rows and cells, not on the values.

    .venv/bin/python bench/bench_edge.py [--readings 600] [--small] [--qlpv] [--decide-every 3]
                                         [--no-taskset]
    .venv/bin/python bench/bench_edge.py --compare-days 20     # cold start vs package start
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def _weather(start_date: str, n_days: int, t_mean_c: float = 4.0):
    import numpy as np
    import pandas as pd

    start = pd.Timestamp(start_date, tz="UTC") - pd.Timedelta(hours=3.5)
    n = n_days * 288 + 24
    t = pd.date_range(start, periods=n, freq="300s")
    h = (np.arange(n) * 300 / 3600.0) % 24.0
    return pd.DataFrame({"time_utc": t, "temp_c": t_mean_c - 6 * np.cos(2 * np.pi * (h - 5) / 24),
                         "rh_pct": 60.0, "wind_ms": 2.0,
                         "ghi_wm2": np.maximum(0.0, 700 * np.sin(np.pi * (h - 6) / 12)), "pressure_hpa": 868.0})


def _contexts(w):
    """A seeded 12-context CCLL model on a synthetic 90-day climate, the bench weather's days, and
    the generator (its later draws make the sensor noise)."""
    import numpy as np
    import pandas as pd

    from models.guidance.ccll import fit_contexts

    rng = np.random.default_rng(0)
    tm = np.linspace(-5, 30, 90) + rng.normal(0, 1, 90)
    daily = pd.DataFrame({"date": pd.date_range("2015-01-01", periods=90), "tmean_c": tm,
                          "rh_mean_pct": np.clip(80 - 1.5 * tm + rng.normal(0, 5, 90), 10, 100),
                          "wind_mean_ms": np.abs(2 + rng.normal(0, 1, 90))})
    model = fit_contexts(daily, 12, seed=0)
    loc = w["time_utc"] + pd.Timedelta(hours=3.5)
    wd = pd.DataFrame({"date": loc.dt.tz_localize(None).dt.normalize(), "tmean_c": w["temp_c"],
                       "rh_mean_pct": w["rh_pct"], "wind_mean_ms": w["wind_ms"]}).groupby("date").mean().reset_index()
    return model, wd, rng


def child(readings: int, small: bool, tmp: str, extra: dict | None = None) -> dict:
    import numpy as np
    import pandas as pd
    import yaml

    from models.climate.spec import default_barn
    from models.control.baselines import Thermostat
    from models.control.command import Command, Observation
    from models.edge.package_content import build_setd_parts
    from models.edge.policy import EdgeHerd, EdgePolicy
    from models.edge.runtime import EdgeController
    from models.episode import EpisodeConfig, run_episode
    from models.episode.loop import reference_growth
    from models.guidance.ccll import assign_contexts
    from models.guidance.phases import PHASES
    from models.guidance.sarg import sarg_reference
    from warehouse.package import read_package, write_package

    out: dict = {}
    herd = yaml.safe_load((REPO / "config" / "herd_default.yaml").read_text())["herd"]
    size = {"n_vent_levels": 3, "n_heat_levels": 3, "n_cool_levels": 1, "horizon_steps": 12} if small else {}
    size.update(extra or {})
    start = "2016-01-10"
    cfg = EpisodeConfig(n_days=2, start_date=start, scenario="B3", keep_steps=True, growth=herd, **size)
    w = _weather(start, 2)
    model, wd, rng = _contexts(w)
    ccll_daily = assign_contexts(model, wd)
    t0 = time.perf_counter()
    ref = sarg_reference(reference_growth(cfg), 400)
    cks = {}
    res = run_episode(w, ccll_daily, ref, cfg, on_day=lambda d, s, r, ck: cks.__setitem__(d, ck()))
    out["episode_2d_s"] = time.perf_counter() - t0
    steps, days = res.steps, res.days
    # ---- package build at full size: tile to 1000 days over the grid
    n_rep = 500
    big = pd.concat([steps] * n_rep, ignore_index=True)
    big["day"] = np.repeat(np.arange(1, 2 * n_rep + 1), 288)
    cells = [(c, p) for c in model.context_ids for p in PHASES]
    pick = rng.integers(0, len(cells), 2 * n_rep)
    big["context_id"] = pd.Series(np.repeat([cells[i][0] for i in pick], 288), dtype="string")
    big["phase"] = pd.Series(np.repeat([cells[i][1] for i in pick], 288), dtype="string")
    bdays = pd.concat([days] * n_rep, ignore_index=True)
    bdays["day"] = np.arange(1, 2 * n_rep + 1)
    bdays["context_id"] = [cells[i][0] for i in pick]
    bdays["phase"] = [cells[i][1] for i in pick]
    spec = default_barn().model_dump(mode="json")
    t0 = time.perf_counter()
    tables, docs = build_setd_parts(big, bdays, model.to_dict(), ref, cks[2], cfg.model_dump(mode="json"), spec,
                                    {"run_id": "bench"})
    out["build_s_288k_rows"] = time.perf_counter() - t0
    pkg_path = Path(tmp) / "bench.setd"
    t0 = time.perf_counter()
    man = write_package(pkg_path, tables, docs, {"run_id": "bench"})
    out["write_s"] = time.perf_counter() - t0
    out["package_bytes"] = man["package_bytes"]
    loads = []
    for _ in range(5):
        t0 = time.perf_counter()
        pkg = read_package(pkg_path)
        pol = EdgePolicy.from_parts(pkg.tables, pkg.docs, barn_spec=spec, package_sha256=pkg.sha256)
        loads.append(time.perf_counter() - t0)
    out["load_ms_first"] = loads[0] * 1e3
    out["load_ms_median"] = float(np.median(loads)) * 1e3
    # ---- decision latency per reading
    hcfg = EdgeHerd(n_head=120, mean_weight_kg=350.0)
    ctrl = EdgeController(pol, hcfg)
    wr = _weather("2016-02-01", readings // 288 + 2)
    rd = []
    for i in range(readings):
        r = wr.iloc[i]
        rd.append({"time_utc": r["time_utc"].isoformat(), "t_in_c": 14 + 2 * np.sin(i / 40) + 0.1 * rng.standard_normal(),
                   "rh_in_pct": 60 + rng.standard_normal(), "co2_ppm": 1500 + 30 * rng.standard_normal(),
                   "t_out_c": float(r["temp_c"]), "rh_out_pct": 60 + rng.standard_normal(),
                   "wind_ms": 2 + 0.1 * rng.standard_normal()})
    lat, mpc_lat, over = [], [], []
    for r in rd:
        n0 = len(pol.mpc.decide_s)
        t0 = time.perf_counter()
        ctrl.step(r)
        dt = time.perf_counter() - t0
        lat.append(dt)
        m = pol.mpc.decide_s[-1] if len(pol.mpc.decide_s) > n0 else 0.0
        if m:
            mpc_lat.append(m)
        over.append(dt - m)
    lat = np.array(lat) * 1e3
    mpc = np.array(mpc_lat) * 1e3
    # baseline: B0 thermostat on the same observations
    th = Thermostat()
    b0 = []
    x = np.array([14.0, 14.0, 0.006, 1500.0])
    for r in rd:
        obs = Observation(time_s=0.0, x=x, w=np.array([r["t_out_c"], r["rh_out_pct"], r["wind_ms"], 0.0, 868.0]),
                          W=np.zeros((1, 5)), u_prev=Command(), t_in_c=r["t_in_c"], rh_in_pct=r["rh_in_pct"],
                          co2_ppm=r["co2_ppm"])
        t0 = time.perf_counter()
        th.decide(obs)
        b0.append(time.perf_counter() - t0)
    b0 = np.array(b0) * 1e3
    out.update(
        mpc_candidates=int(pol.mpc.params.candidates.n_candidates), horizon=int(pol.mpc.params.horizon_steps),
        reading_ms_median=float(np.median(lat)), reading_ms_p99=float(np.percentile(lat, 99)),
        mpc_ms_median=float(np.median(mpc)), mpc_ms_p99=float(np.percentile(mpc, 99)),
        edge_overhead_ms_median=float(np.median(over) * 1e3), mpc_share=len(mpc_lat) / len(rd),
        b0_ms_median=float(np.median(b0)), b0_ms_p99=float(np.percentile(b0, 99)), readings=len(rd),
    )
    return out


def compare(n_days: int, edge_days: int = 3) -> None:
    """Cold start vs package start on the same closed-loop trace after an n_days B3 episode
    (10-candidate MPC, real growth) on weather whose daily mean swings 0..10 degC; the herd on the
    barn continues where the episode's herd stopped. Prints per-day comfort, energy, reward."""
    import numpy as np
    import yaml

    from models.climate.spec import default_barn
    from models.edge.package_content import build_setd_parts
    from models.edge.policy import EdgeHerd, EdgePolicy
    from models.edge.runtime import EdgeController
    from models.episode import EpisodeConfig, run_episode
    from models.episode.loop import reference_growth
    from models.guidance.ccll import assign_contexts
    from models.guidance.sarg import sarg_reference

    size = {"n_vent_levels": 3, "n_heat_levels": 3, "n_cool_levels": 1, "horizon_steps": 12}
    herd = yaml.safe_load((REPO / "config" / "herd_default.yaml").read_text())["herd"]
    start = "2016-01-10"
    total = n_days + edge_days + 1
    w = _weather(start, total)
    day_i = np.arange(len(w)) // 288
    w["temp_c"] = w["temp_c"] + 5.0 + 5.0 * np.sin(2 * np.pi * day_i / 10.0) - 4.0
    model, wd, rng = _contexts(w)
    cfg = EpisodeConfig(n_days=n_days, start_date=start, scenario="B3", keep_steps=True, growth=herd,
                        tuner_period_days=3, **size)
    ref = sarg_reference(reference_growth(cfg), n_days + edge_days + 30)
    cks = {}
    t0 = time.perf_counter()
    res = run_episode(w, assign_contexts(model, wd), ref, cfg, on_day=lambda d, s_, r, ck: cks.__setitem__(d, ck()))
    print(f"episode {n_days} d: {time.perf_counter() - t0:.0f} s, comfort (fixed band) "
          f"{res.days['comfort_pct'].mean():.1f} %, contexts {sorted(res.days['context_id'].unique())}")
    spec = default_barn()
    parts = build_setd_parts(res.steps, res.days, model.to_dict(), ref, cks[n_days], cfg.model_dump(mode="json"),
                             spec.model_dump(mode="json"), {"run_id": "compare"})
    k0 = n_days * 288
    trace = w.iloc[k0:k0 + edge_days * 288].reset_index(drop=True)
    herd_cfg = EdgeHerd(n_head=cfg.n_head, entry_date=start, entry_weight_kg=float(ref["bw_ref_kg"].iloc[0]))
    for name, pol in (("package", EdgePolicy.from_parts(*parts)), ("cold", EdgePolicy.cold_start(spec, cfg.n_head, **size))):
        ctrl = EdgeController(pol, herd_cfg)
        df = _edge_days(ctrl, trace, ref, n_days, cfg.n_head, np.asarray(res.final_state["x"], float), spec, rng)
        g = ctrl.g
        print(f"   band of the last day: {g.t_low_c:.1f}..{g.t_high_c:.1f} degC, THI <= {g.thi_max:.0f}, phase {g.phase or '-'}, "
              f"day rewards {[round(r['reward'], 3) for r in ctrl.state().day_rewards]}")
        print(f"-- {name} start (context {ctrl.state().context or '-'}, days logged {len(ctrl.state().day_rewards)}):\n{df.round(2).to_string()}")


def _edge_days(ctrl, trace, ref, day0: int, n_head: int, x0, spec, rng):
    """The edge controller on the simulated barn through the one closed loop (models.engine with
    a noisy sensor stage, models.edge.barn_loop.ReadingController), the herd of the reference;
    per day: share of steps in the band in force and in the fixed evaluation band (%), energy
    (kWh) and the edge's daily reward."""
    import numpy as np
    import pandas as pd

    from models.climate.herd_load import HerdLoad, activity_factor
    from models.control.forecast import PerfectForecast
    from models.edge.barn_loop import ReadingController
    from models.engine import ClosedLoop, Plant, Recorder, SensorStage
    from models.vocabulary import EVAL_BAND, in_band, start_command

    bands = []

    class _Banded(ReadingController):
        def decide(self, observation, guidance=None):
            cmd = super().decide(observation, guidance)
            bands.append(ctrl.g)
            return cmd

    W = trace[["temp_c", "rh_pct", "wind_ms", "ghi_wm2", "pressure_hpa"]].to_numpy(float)
    hours = (np.arange(len(trace)) * 300 / 3600.0) % 24.0
    day = day0 + 1 + np.arange(len(trace)) // 288
    r = ref.set_index("day")
    loads = [HerdLoad(n_head, float(r.at[d, "bw_ref_kg"]), float(r.at[d, "adg_ref_kg"]), float(r.at[d, "hp_ref_w_head"]),
                      float(activity_factor(h))) for d, h in zip(day, hours, strict=True)]
    sensor = SensorStage(trace["time_utc"], {"t_in_c": 0.1, "rh_in_pct": 1.0, "co2_ppm": 20.0}, int(rng.integers(1 << 30)))
    loop = ClosedLoop(Plant(spec, 300.0), _Banded(ctrl), PerfectForecast(), 1, sensor=sensor)
    rec = Recorder(len(trace))
    loop.run(x0, start_command(), W, 0, loads, None, hours, rec)
    c = rec.columns()
    t, rh, thi = c["t_in_c"], c["rh_in_pct"], c["thi_in"]
    df = pd.DataFrame({"day": np.arange(len(trace)) // 288 + 1,
                       "band": [bool(in_band(a, b, e, g)) for a, b, e, g in zip(t, thi, rh, bands, strict=True)],
                       "fixed": in_band(t, thi, rh, EVAL_BAND),
                       "kwh": sum(c[n] for n in ("e_fan_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh"))})
    df = df.groupby("day").agg(band_pct=("band", "mean"), fixed_pct=("fixed", "mean"), kwh=("kwh", "sum"))
    df[["band_pct", "fixed_pct"]] *= 100
    rewards = [d["reward"] for d in ctrl.state().day_rewards]
    df["reward"] = rewards[:len(df)] + [np.nan] * (len(df) - len(rewards))
    return df


def _run_child(args, pin: bool) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--readings", str(args.readings)]
    if args.small:
        cmd.append("--small")
    if args.qlpv:
        cmd.append("--qlpv")
    cmd += ["--decide-every", str(args.decide_every)]
    if pin:
        cmd = ["taskset", "-c", "0", *cmd]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, check=False)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or [f"rc {p.returncode}"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--readings", type=int, default=600)
    ap.add_argument("--small", action="store_true", help="10-candidate MPC (3x3x1, H12) instead of the default")
    ap.add_argument("--qlpv", action="store_true", help="package trained with the QLPV predictor")
    ap.add_argument("--decide-every", type=int, default=1, help="package trained with decide_every_steps")
    ap.add_argument("--no-taskset", action="store_true")
    ap.add_argument("--child", action="store_true")
    ap.add_argument("--compare-days", type=int, default=0,
                    help="only: cold start vs package start after an episode of this many days")
    a = ap.parse_args()
    if a.compare_days:
        compare(a.compare_days)
        return
    if a.child:
        with tempfile.TemporaryDirectory() as tmp:
            extra = {"qlpv_predictor": True} if a.qlpv else {}
            if a.decide_every > 1:
                extra["decide_every_steps"] = a.decide_every
            print(json.dumps(child(a.readings, a.small, tmp, extra)))
        return
    runs = {"2 cores": _run_child(a, False)}
    if not a.no_taskset and shutil.which("taskset"):
        runs["1 core (taskset -c 0)"] = _run_child(a, True)
    label = ("10-candidate" if a.small else "default") + " MPC" + (", QLPV predictor" if a.qlpv else "") \
        + (f", decide every {a.decide_every} readings" if a.decide_every > 1 else "")
    for name, r in runs.items():
        print(f"== {name}: {label}")
        if "error" in r:
            print(f"   error: {r['error']}")
            continue
        print(f"   2-day episode for the package: {r['episode_2d_s']:.1f} s")
        print(f"   package build (288,000 step rows, 1000 days): {r['build_s_288k_rows']:.2f} s; "
              f"write {r['write_s']:.2f} s; size {r['package_bytes'] / 1e6:.2f} MB (target < 5 MB)")
        print(f"   package load + verify + policy: first {r['load_ms_first']:.0f} ms, "
              f"median of 5 {r['load_ms_median']:.0f} ms (target < 200 ms)")
        print(f"   per reading ({r['readings']} readings, MPC {r['mpc_candidates']} candidates x H{r['horizon']}): "
              f"median {r['reading_ms_median']:.2f} ms, p99 {r['reading_ms_p99']:.2f} ms (target < 2 ms)")
        print(f"     MPC decide on {100 * r['mpc_share']:.0f} % of the readings: median {r['mpc_ms_median']:.2f} ms, "
              f"p99 {r['mpc_ms_p99']:.2f} ms; edge overhead per reading (validation, estimate, guidance, "
              f"safety, output row) median {r['edge_overhead_ms_median']:.2f} ms")
        print(f"   baseline B0 thermostat decide: median {r['b0_ms_median'] * 1e3:.0f} us, p99 "
              f"{r['b0_ms_p99'] * 1e3:.0f} us; edge reading / B0 = {r['reading_ms_median'] / r['b0_ms_median']:.0f}x "
              f"(median), {r['reading_ms_p99'] / r['b0_ms_p99']:.0f}x (p99)")


if __name__ == "__main__":
    main()
