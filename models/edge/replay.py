"""Round trip of a package: the edge's decision core re-decides recorded days of the training
episode from their recorded observations and must choose the same commands."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from models.climate.axes import STATE_NAMES, U_NAMES
from models.climate.herd_load import HerdLoad
from models.control.candidates import ActuatorMemory
from models.control.command import Command, Guidance
from models.control.forecast import make_forecast
from models.edge.policy import EdgePolicy
from models.engine import observe
from models.engine.step import ControlStep
from models.vocabulary import RECORDED_GUIDANCE, START_COMMAND


def _weights_to_multipliers(row: dict, base, use_bio: bool) -> dict:
    """Tuner multipliers from the recorded effective weights (w = base x m x guidance mult)."""
    def m(w, b, g):
        d = b * g
        return float(w / d) if d > 0 and math.isfinite(w) else 1.0
    return {"a_c": m(row["w_a_c"], base.a_c, row["lambda_comfort"] * row["comfort_weight_adj"]),
            "a_e": m(row["w_a_e"], base.a_e, row["lambda_energy"]),
            "a_sw": m(row["w_a_sw"], base.a_sw, 1.0),
            "b_bio": m(row["w_b_bio"], base.b_bio, row["beta_bio"] if use_bio else 0.0)}


def _recorded_weather(s: pd.DataFrame, k_all: np.ndarray, horizon: int, p_site_hpa: float,
                      pressure_hpa) -> np.ndarray:
    """(K, 5) outdoor rows rebuilt from the step records (for the forecast window); pressure from
    ``pressure_hpa`` (scalar or per step) or the site pressure."""
    K = int(k_all.max()) + horizon + 1
    Wg = np.empty((K, 5))
    cols = np.column_stack([s[c].to_numpy(float) for c in ("t_out_c", "rh_out_pct", "wind_ms", "ghi_wm2")])
    idx = np.searchsorted(k_all, np.arange(K)).clip(0, len(k_all) - 1)
    Wg[:, :4] = cols[idx]
    if pressure_hpa is None:
        Wg[:, 4] = p_site_hpa
    else:
        Wg[:, 4] = np.broadcast_to(np.asarray(pressure_hpa, float), (len(s),))[idx]
    return Wg


def _memory_before(s: pd.DataFrame, first: int, memory: dict | None, ke: int) -> tuple[ActuatorMemory, np.ndarray]:
    """The controller's actuator memory and previous command at row ``first``: given, or rebuilt
    from the commands of the earlier rows."""
    mem = ActuatorMemory()
    U = s[list(U_NAMES)].to_numpy(float)
    u_prev = np.array(START_COMMAND)
    if memory is not None:
        mem.steps_since_change = np.asarray(memory["steps_since_change"], np.int64)
        mem.last_dir = np.asarray(memory["last_dir"], float)
        return mem, (U[first - 1].copy() if first > 0 else u_prev)
    steps_i = s["step"].to_numpy(np.int64)
    for i in range(first):
        if steps_i[i] % ke == 0:
            mem.update(u_prev, U[i])
        u_prev = U[i].copy()
    return mem, u_prev


def replay_day(policy: EdgePolicy, steps: pd.DataFrame, day: int, pressure_hpa=None,
               memory: dict | None = None, multipliers: dict | None = None,
               weather: np.ndarray | None = None, tol: float = 1e-9,
               min_agree: float = 0.99) -> tuple[bool, dict]:
    """Re-decide every step of ``day`` from its recorded observation and guidance; compare with
    the recorded commands.

    The observation is rebuilt as the episode built it (models.engine.observe): state and outdoor
    columns of the step record, the training forecast over the weather of the given steps (or
    ``weather`` (K, 5), the episode's disturbance array), the recorded herd load and previous
    command. pressure_hpa: station pressure, hPa (scalar or per step; default the site's).
    memory: the controller memory at the start of the day (checkpoint["controller"]["memory"]
    of day - 1); default rebuilt from the commands of the earlier steps given (exact when they
    start at day 1). multipliers: tuner multipliers of the day; default recovered from the
    recorded weights. Returns (share of agreeing steps >= min_agree, details).
    """
    cfg, spec, mpc = policy.cfg, policy.spec, policy.mpc
    spd, dt, H, ke = cfg.steps_per_day, cfg.dt_s, cfg.horizon_steps, int(cfg.decide_every_steps)
    s = steps.sort_values(["day", "step"]).reset_index(drop=True)
    if not (s["day"] == day).any():
        raise ValueError(f"replay_day: no step records of day {day}")
    k_all = (s["day"].to_numpy(np.int64) - 1) * spd + s["step"].to_numpy(np.int64)
    Wg = (np.asarray(weather, float) if weather is not None
          else _recorded_weather(s, k_all, H, spec.p_site_pa / 100.0, pressure_hpa))
    fc = make_forecast(cfg.forecast, cfg.seed, steps_per_day=spd)
    first = int(np.flatnonzero(s["day"].to_numpy() == day)[0])
    mem, u_prev = _memory_before(s, first, memory, ke)
    U_rec = s[list(U_NAMES)].to_numpy(float)
    step = ControlStep(mpc, ke)
    held = Command.from_array(u_prev)
    recs = s.iloc[first:][s["day"].iloc[first:] == day].to_dict("records")
    agree, max_diff, first_diff = 0, 0.0, None
    for j, r in enumerate(recs):
        i, k = first + j, int(k_all[first + j])
        x = np.array([r[c] for c in STATE_NAMES], float)
        load = HerdLoad(cfg.n_head, float(r["bw_load_kg"]), 1.0, float(r["hp_load_w_head"]), float(r["activity"]))
        obs = observe(k * dt, x, Wg[min(k, len(Wg) - 1)], fc(Wg, k, H), Command.from_array(u_prev), load,
                      float((int(r["step"]) * dt / 3600.0) % 24.0),
                      measured={"t_in_c": x[0], "rh_in_pct": r["rh_in_pct"], "co2_ppm": x[3]})
        g = Guidance(**{f: float(r[f]) for f in RECORDED_GUIDANCE})
        mpc.set_weight_multipliers(multipliers or _weights_to_multipliers(r, mpc.params.weights, mpc.params.use_bio))
        mpc.set_state({"memory": mem.to_dict()})
        out = step(obs, g, int(r["step"]), held)
        cmd, held = out.cmd, out.held
        if not out.was_held:
            mem.update(u_prev, U_rec[i])
        d = float(np.max(np.abs(cmd.as_array() - U_rec[i])))
        max_diff = max(max_diff, d)
        if d <= tol:
            agree += 1
        elif first_diff is None:
            first_diff = {"step": int(r["step"]), "recorded": U_rec[i].tolist(), "replayed": cmd.as_array().tolist()}
        u_prev = U_rec[i].copy()
    n = len(recs)
    share = agree / n if n else 0.0
    rebuilt = "rebuilt from day 1" if len(s) and s["day"].iloc[0] == 1 and s["step"].iloc[0] == 0 \
        else f"rebuilt from {first} earlier steps"
    return share >= min_agree, {"day": int(day), "steps": n, "agree": agree, "share": share,
                                "max_abs_diff": max_diff, "first_difference": first_diff,
                                "memory": "given" if memory is not None else rebuilt}


def replay_agrees(parts, steps: pd.DataFrame, day: int, **kw) -> tuple[bool, dict]:
    """Round-trip check of a package: (tables, docs) or an object with .tables/.docs; keywords
    go to :func:`replay_day` (pressure_hpa, memory, multipliers, weather, tol)."""
    tables, docs = parts if isinstance(parts, tuple) else (parts.tables, parts.docs)
    return replay_day(EdgePolicy.from_parts(tables, docs), steps, day, **kw)
