import pytest

from geargen.config import load_toml
from tests.helpers import EXAMPLES, SEED_DESIGN


@pytest.fixture
def seed_design():
    return SEED_DESIGN


@pytest.fixture
def planter_example_path():
    return EXAMPLES / "planter.toml"


@pytest.fixture
def planter_example():
    return load_toml(EXAMPLES / "planter.toml")
