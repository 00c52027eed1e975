from pathlib import Path

import pytest

from geargen.config import load_toml
from linkage.planter import PlanterDesign

EXAMPLES = Path(__file__).resolve().parent.parent / "export" / "examples"

#: The seed paper's printed design (SPEC §1).
SEED_DESIGN = PlanterDesign(L1=114.0, L2=200.93, psi_a=-54.61, psi_b=-93.78,
                            phi=(46.07, 155.61, 266.22), chi=(52.35, 145.63, 249.71))


@pytest.fixture
def seed_design():
    return SEED_DESIGN


@pytest.fixture
def planter_example_path():
    return EXAMPLES / "planter.toml"


@pytest.fixture
def planter_example():
    return load_toml(EXAMPLES / "planter.toml")
