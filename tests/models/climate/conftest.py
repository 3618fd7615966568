import numpy as np
import pytest

from models.climate.spec import default_barn
from models.climate.simulator import HerdLoad


@pytest.fixture(scope="session")
def spec():
    return default_barn()


@pytest.fixture(scope="session")
def load():
    return HerdLoad(120, 450.0, 1.3)

