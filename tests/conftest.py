import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: longer physics or learning checks (CI runs them in a reduced size)")


@pytest.fixture
def base_cfg():
    from papl.config import load_config
    return load_config("base")
