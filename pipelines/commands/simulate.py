"""`barntwin simulate`: run the barn climate model on real weather under a controller -> 5-min CSV.

The lead registers it with ``app.command("simulate")(simulate_command)``.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Annotated

import numpy as np
import pandas as pd
import typer

REPO = Path(__file__).resolve().parents[2]
DEFAULT_WEATHER = REPO / "data" / "weather" / "qazvin_40731_synop_3h_2015-2024.csv.gz"
LOCAL_TZ = "Asia/Tehran"

REQUIRED_COLUMNS = (
    "time_utc", "t_out_c", "rh_out_pct", "t_in_c", "rh_in_pct", "thi_in", "co2_ppm",
    "u_vent", "u_heat", "u_cool", "u_damper", "u_light",
    "e_fan_kwh", "e_heat_kwh", "e_cool_kwh", "e_light_kwh", "water_l",
)


@lru_cache(maxsize=2)
def _read_clean(path_str: str, mtime_ns: int, altitude_m: float) -> pd.DataFrame:
    """read_weather + clean_weather, cached per (file, modification time, altitude)."""
    from models.weather.clean import clean_weather
    from models.weather.readers import read_weather

    return clean_weather(read_weather(Path(path_str), altitude_m=altitude_m)).clean


def load_weather_5min(weather: str, start: pd.Timestamp, days: int, altitude_m: float) -> pd.DataFrame:
    """Read, clean and resample a weather file to 5 min for [start, start + days)."""
    path = DEFAULT_WEATHER if weather == "default" else Path(weather)
    if not path.exists():
        raise FileNotFoundError(f"weather file not found: {path}")
    df = _read_clean(str(path.resolve()), path.stat().st_mtime_ns, float(altitude_m))
    end = start + pd.Timedelta(days=days)
    margin = pd.Timedelta(days=2)
    df = df[(df["time_utc"] >= start - margin) & (df["time_utc"] <= end + margin)]
    if len(df) < 2:
        raise ValueError(f"{path}: no weather between {start} and {end}")
    from models.weather.resample import to_5min
    from models.weather.timeaxis import sync_time

    w5 = to_5min(sync_time(df))
    w5 = w5[(w5["time_utc"] >= start) & (w5["time_utc"] < end)].reset_index(drop=True)
    expected = days * 288
    if len(w5) < expected:
        raise ValueError(f"{path}: weather covers only {len(w5)} of {expected} 5-min steps from {start}")
    return w5


def _controller(name: str, spec):
    """Simple controllers from models.climate; anything else from models.control (if present)."""
    from models.climate.controllers_simple import make_simple_controller

    try:
        return make_simple_controller(name, spec.p_site_pa)
    except ValueError:
        pass
    from models.control.factory import make_controller

    return _ControlAdapter(make_controller(name, spec))


class _ControlAdapter:
    """Wraps a models.control controller (decide(observation, guidance)) as decide_array."""

    def __init__(self, ctrl):
        from models.control.command import Command, Guidance

        self.ctrl, self.name = ctrl, getattr(ctrl, "name", "controller")
        self.guidance = Guidance()
        self.u_prev = Command()
        self.horizon = 12

    def bind(self, W: np.ndarray, load) -> None:
        self.W, self.load = W, load

    def decide_array(self, x, w, hour_local, k=0, time_s=0.0):
        from models.control.command import Observation

        Wf = self.W[k:k + self.horizon]
        if len(Wf) < self.horizon:
            Wf = np.vstack([Wf, np.repeat(Wf[-1:], self.horizon - len(Wf), axis=0)])
        obs = Observation(time_s=time_s, x=x, w=w, W=Wf, u_prev=self.u_prev, load=self.load,
                          hour_local=hour_local)
        cmd = self.ctrl.decide(obs, self.guidance)
        self.u_prev = cmd
        return cmd.as_array()


def run_simulation(W: np.ndarray, hours_local: np.ndarray, controller, spec, load_base, dt_s: float = 300.0):
    """Closed loop over the weather rows W (K, 5). Returns dict of per-step arrays."""
    from dataclasses import replace

    from models.climate.herd_load import activity_factor
    from models.climate.simulator import FLOW_NAMES, N_X, derived, initial_state, step

    n = len(W)
    X = np.empty((n, N_X))
    U = np.empty((n, 5))
    flows = {k: np.empty(n) for k in FLOW_NAMES}
    u0 = np.array([0.3, 0.0, 0.0, 0.5, 0.0])
    x = initial_state(W[0], spec, replace(load_base, activity=float(activity_factor(hours_local[0]))), u0)
    if hasattr(controller, "bind"):
        controller.bind(W, load_base)
    for k in range(n):
        load = replace(load_base, activity=float(activity_factor(hours_local[k])))
        if isinstance(controller, _ControlAdapter):
            u = controller.decide_array(x, W[k], hours_local[k], k=k, time_s=k * dt_s)
        else:
            u = controller.decide_array(x, W[k], hours_local[k])
        x, f = step(x, u, W[k], load, spec, dt_s)
        X[k], U[k] = x, u
        for name in FLOW_NAMES:
            flows[name][k] = getattr(f, name)
    d = derived(X, W, spec, U)
    return {"X": X, "U": U, "flows": flows, "derived": d}


def simulate_command(
    weather: Annotated[str, typer.Option(help="weather file (SYNOP/OWM/EPW) or 'default' (embedded Qazvin record)")] = "default",
    start: Annotated[str, typer.Option(help="first day, UTC, e.g. 2023-07-01")] = "2023-07-01",
    days: Annotated[int, typer.Option(help="number of days to simulate")] = 2,
    controller: Annotated[str, typer.Option(help="'constant:vent=1,heat=0,cool=0,damper=1', 'thermostat', or a models.control name (b0, mpc, ...)")] = "thermostat",
    barn: Annotated[str | None, typer.Option(help="barn YAML (default config/barn_default.yaml)")] = None,
    herd_kg: Annotated[float | None, typer.Option(help="mean live mass per head, kg (default from the barn file)")] = None,
    out: Annotated[str | None, typer.Option(help="output CSV (default var/simulate_<start>_<days>d.csv)")] = None,
) -> pd.DataFrame:
    """Run the barn climate model on real weather under a controller; write the 5-minute trace."""
    from models.climate.simulator import HerdLoad
    from models.climate.spec import default_barn, load_barn_spec

    if days < 1:
        raise typer.BadParameter("--days must be at least 1")
    spec = load_barn_spec(barn) if barn else default_barn()
    hd = spec.herd_default
    load = HerdLoad(hd.n_head, float(herd_kg) if herd_kg is not None else hd.mass_kg, hd.gain_kg_d)
    if load.mass_kg <= 0:
        raise typer.BadParameter("--herd-kg must be positive")
    t0 = pd.Timestamp(start)
    t0 = t0.tz_localize("UTC") if t0.tzinfo is None else t0.tz_convert("UTC")
    w5 = load_weather_5min(weather, t0, days, spec.altitude_m)
    W = np.column_stack([w5["temp_c"], w5["rh_pct"], w5["wind_ms"], w5["ghi_wm2"], w5["pressure_hpa"]]).astype(float)
    W[:, 2:4] = np.nan_to_num(W[:, 2:4], nan=0.0)
    if np.isnan(W[:, :2]).any():
        bad = int(np.flatnonzero(np.isnan(W[:, :2]).any(axis=1))[0])
        raise ValueError(f"{weather}: temperature/RH missing at {w5['time_utc'].iloc[bad]} after resampling")
    local = w5["time_utc"].dt.tz_convert(LOCAL_TZ)
    hours = (local.dt.hour + local.dt.minute / 60.0).to_numpy(float)
    ctrl = _controller(controller, spec)
    res = run_simulation(W, hours, ctrl, spec, load)
    X, U, fl, d = res["X"], res["U"], res["flows"], res["derived"]
    df = pd.DataFrame({
        "time_utc": w5["time_utc"].to_numpy(),
        "t_out_c": W[:, 0], "rh_out_pct": W[:, 1], "wind_ms": W[:, 2], "ghi_wm2": W[:, 3], "pressure_hpa": W[:, 4],
        "t_in_c": X[:, 0], "rh_in_pct": d["rh_in_pct"], "thi_in": d["thi_in"], "co2_ppm": X[:, 3],
        "t_struct_c": X[:, 1], "w_in_kgkg": X[:, 2], "dewpoint_c": d["dewpoint_c"], "air_speed_ms": d["air_speed_ms"],
        "u_vent": U[:, 0], "u_heat": U[:, 1], "u_cool": U[:, 2], "u_damper": U[:, 3], "u_light": U[:, 4],
        "e_fan_kwh": fl["e_fan_kwh"], "e_heat_kwh": fl["e_heat_kwh"], "e_cool_kwh": fl["e_cool_kwh"],
        "e_light_kwh": fl["e_light_kwh"], "water_l": fl["water_l"], "fuel_kwh": fl["fuel_kwh"],
        "gas_m3": fl["gas_m3"], "condensation_kg": fl["condensation_kg"], "vent_m3h": fl["vent_m3h"],
    })
    df["time_utc"] = pd.to_datetime(df["time_utc"], utc=True)
    path = Path(out) if out else REPO / "var" / f"simulate_{t0:%Y-%m-%d}_{days}d.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(path, index=False, float_format="%.6g")
    tot = {k: float(df[k].sum()) for k in ("e_fan_kwh", "e_heat_kwh", "e_cool_kwh", "e_light_kwh", "water_l")}
    typer.echo(
        f"simulated {days} d from {t0:%Y-%m-%d} ({len(df)} steps, controller {controller}, herd "
        f"{load.n_head} x {load.mass_kg:g} kg): T_in {df.t_in_c.min():.1f}..{df.t_in_c.max():.1f} degC, "
        f"THI max {df.thi_in.max():.1f}, CO2 max {df.co2_ppm.max():.0f} ppm; fan {tot['e_fan_kwh']:.1f} kWh, "
        f"heat {tot['e_heat_kwh']:.1f} kWh, cool {tot['e_cool_kwh']:.1f} kWh, lights {tot['e_light_kwh']:.1f} kWh, "
        f"water {tot['water_l']:.0f} L -> {path}"
    )
    return df
