"""Fixtures shared by the model tests: the default barn and a typical fattening herd load."""

import pytest

from models.climate.simulator import HerdLoad
from models.climate.spec import default_barn


@pytest.fixture(scope="session")
def spec():
    return default_barn()


@pytest.fixture(scope="session")
def load():
    """120 bulls of 450 kg gaining 1.3 kg/d (the barn file's default herd)."""
    return HerdLoad(120, 450.0, 1.3)
