import numpy as np
import pytest


@pytest.fixture(scope="session")
def spec():
    from models.climate.spec import default_barn
    return default_barn()


@pytest.fixture(scope="session")
def load():
    from models.climate.simulator import HerdLoad
    return HerdLoad(120, 450.0, 1.3)


@pytest.fixture(scope="session")
def predictor(spec):
    from models.control.predictor import ClimatePredictor
    return ClimatePredictor(spec)


W_SITE = 868.6  # hPa at ~1280 m


def const_weather(t_c, rh=40.0, ghi=0.0, n=12):
    return np.tile(np.array([t_c, rh, 2.0, ghi, W_SITE]), (n, 1))
