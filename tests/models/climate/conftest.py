import numpy as np
import pytest


@pytest.fixture(scope="session")
def qazvin_W_heldout(spec):
    """Embedded Qazvin record 2022-01-01..2024-05-01 at 5 min as (K, 5) W_NAMES rows (held out
    from the QLPV identification, which used 2015-2021)."""
    import pandas as pd

    from pipelines.commands.simulate import load_weather_5min

    w5 = load_weather_5min("default", pd.Timestamp("2022-01-01", tz="UTC"), 850, spec.altitude_m)
    W = np.column_stack([w5.temp_c, w5.rh_pct, w5.wind_ms, w5.ghi_wm2, w5.pressure_hpa]).astype(float)
    W[:, 2:4] = np.nan_to_num(W[:, 2:4], nan=0.0)
    return W
