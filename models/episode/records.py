"""Step and day record layouts of the episode (the SS-KStore e_in_t / e_out_d rows).

Steps are written into one preallocated float64 buffer per day (no pandas in the step loop);
:func:`steps_frame` turns a finished day into a DataFrame. Column meanings and units are in
docs/episode.md ("Records").
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: float columns of the step buffer, in buffer order (ints are cast when the frame is built)
STEP_FLOAT_COLS: tuple[str, ...] = (
    # state at the start of the step (what the controller observed)
    "t_in_c", "t_struct_c", "w_in_kgkg", "rh_in_pct", "thi_in", "co2_ppm", "air_speed_ms",
    # outdoor now
    "t_out_c", "rh_out_pct", "wind_ms", "ghi_wm2",
    # command applied over the step (after the safety filter)
    "u_vent", "u_heat", "u_cool", "u_damper", "u_light",
    # MPC cost of the chosen candidate and its terms (NaN for B0)
    "cost_total", "cost_comfort", "cost_energy", "cost_safety", "cost_conflict",
    "cost_switching", "bio_benefit",
    "n_candidates", "n_feasible", "n_interventions",
    # guidance in force (produced at the end of guidance_day = day - 1) and weights in force
    "t_low_c", "t_high_c", "thi_max", "tnz_low_c", "tnz_high_c", "lambda_comfort",
    "lambda_energy", "lambda_vent_heat", "beta_bio", "vent_bias", "heat_bias",
    "comfort_weight_adj", "w_a_c", "w_a_e", "w_a_sw", "w_b_bio",
    # herd load in force (growth output of the day before) and the diurnal activity factor
    "hp_load_w_head", "bw_load_kg", "activity",
    # energy and water over the step
    "e_fan_kwh", "e_heat_kwh", "fuel_kwh", "e_cool_kwh", "e_light_kwh", "water_l",
    # indicators and reward
    "comfort", "comfort_fixed", "unsafe", "reward",
)
IDX = {c: i for i, c in enumerate(STEP_FLOAT_COLS)}
INT_COLS = ("n_candidates", "n_feasible", "n_interventions")
BOOL_COLS = ("comfort", "comfort_fixed", "unsafe")


def new_buffer(steps_per_day: int) -> np.ndarray:
    """A NaN-filled (steps_per_day, n_cols) float64 buffer."""
    return np.full((steps_per_day, len(STEP_FLOAT_COLS)), np.nan)


def steps_frame(buf: np.ndarray, time_utc: pd.Series, day: int, context_id: str, phase: str,
                interventions: list[str]) -> pd.DataFrame:
    """The day's step records as a DataFrame (time_utc, day, step, guidance_day, floats, labels)."""
    n = buf.shape[0]
    data: dict = {"time_utc": time_utc.reset_index(drop=True),
                  "day": np.full(n, day, np.int64), "step": np.arange(n, dtype=np.int64),
                  "guidance_day": np.full(n, day - 1, np.int64)}
    for c, i in IDX.items():
        col = buf[:, i]
        if c in INT_COLS:
            data[c] = np.nan_to_num(col, nan=0.0).astype(np.int64)
        elif c in BOOL_COLS:
            data[c] = col > 0.5
        else:
            data[c] = col.copy()
    df = pd.DataFrame(data)
    df["context_id"] = pd.Series([context_id] * n, dtype="string")
    df["phase"] = pd.Series([phase] * n, dtype="string")
    df["interventions"] = pd.Series(interventions, dtype="string")
    return df
