import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "data", "scenarios")


@pytest.fixture
def data_dir():
    return DATA


@pytest.fixture
def workload():
    import fastfrenet as ff
    return ff.reference_workload()
