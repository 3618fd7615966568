"""Identify the shipped QLPV surrogate: `python data/climate/build_qlpv.py [--out data/climate/qlpv_default.npz]`.

Runs the mechanistic model (models.climate.simulator) over random one-day windows of the embedded
Qazvin weather record 2015-2021 under seeded random piecewise-constant commands, fits the QLPV by
least squares (models.climate.qlpv.identify) and reports one-step and one-hour-ahead errors per
rho cell on held-out windows from 2022-2024. Writes qlpv_default.npz (coefficients) and
qlpv_default.json (provenance and the error table).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from models.climate import qlpv
from models.climate.spec import default_barn, default_barn_path

WEATHER = REPO / "data" / "weather" / "qazvin_40731_synop_3h_2015-2024.csv.gz"


def weather_array(start: str, end: str, altitude_m: float) -> np.ndarray:
    """The embedded record, cleaned and resampled to 5 min, as (K, 5) W_NAMES rows."""
    import pandas as pd

    from models.weather.clean import clean_weather
    from models.weather.readers import read_weather
    from models.weather.resample import to_5min
    from models.weather.timeaxis import sync_time

    df = clean_weather(read_weather(WEATHER, altitude_m=altitude_m)).clean
    w5 = to_5min(sync_time(df))
    w5 = w5[(w5["time_utc"] >= pd.Timestamp(start, tz="UTC")) & (w5["time_utc"] < pd.Timestamp(end, tz="UTC"))]
    W = np.column_stack([w5.temp_c, w5.rh_pct, w5.wind_ms, w5.ghi_wm2, w5.pressure_hpa]).astype(float)
    W[:, 2:4] = np.nan_to_num(W[:, 2:4], nan=0.0)
    return W[np.isfinite(W[:, :2]).all(axis=1)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(REPO / "data" / "climate" / "qlpv_default.npz"))
    ap.add_argument("--seed", type=int, default=20260101)
    ap.add_argument("--windows", type=int, default=128, help="training windows per mass group")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    spec = default_barn()
    W_train = weather_array("2015-01-01", "2022-01-01", spec.altitude_m)
    W_test = weather_array("2022-01-01", "2024-06-01", spec.altitude_m)
    train = qlpv.simulate_dataset(spec, W_train, seed=a.seed, n_windows=a.windows)
    test = qlpv.simulate_dataset(spec, W_test, seed=a.seed + 1, n_windows=max(8, a.windows // 4))
    try:
        commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        commit = ""
    meta = {
        "what": "QLPV surrogate of models.climate.simulator (x+ = x + A(rho)x + B(rho)u + E(rho)w~ + c(rho))",
        "barn_spec": str(default_barn_path().relative_to(REPO)),
        "barn_spec_sha256": hashlib.sha256(default_barn_path().read_bytes()).hexdigest(),
        "weather": str(WEATHER.relative_to(REPO)),
        "train_period_utc": ["2015-01-01", "2022-01-01"],
        "test_period_utc": ["2022-01-01", "2024-06-01"],
        "seed": a.seed,
        "windows_per_mass_group": a.windows,
        "window_steps": 288,
        "mass_groups_kg": [200, 350, 550, 750],
        "excitation": "random piecewise-constant commands, holds 10 min..2 h; heat on in 30 %, cool in 40 % of holds",
        "t_out_edges_c": list(qlpv.T_OUT_EDGES_C),
        "mass_edges_kg": list(qlpv.MASS_EDGES_KG),
        "dt_s": 300.0,
        "code_commit": commit,
        "method": "numpy.linalg.lstsq per rho cell, column-scaled features, ridge 1e-8; pooled fit for cells < 3000 samples",
    }
    model = qlpv.identify(spec, train, meta=meta)
    errors = qlpv.prediction_errors(model, spec, test)
    model.meta["n_samples_per_cell"] = {qlpv.cell_label(c): int(n) for c, n in enumerate(model.n_samples)}
    model.meta["errors_vs_mechanistic_test"] = errors
    model.save(a.out)
    print(json.dumps(errors["all"], indent=1))
    print(f"wrote {a.out} in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
