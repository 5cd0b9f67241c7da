import pytest

from benchmarks.config import load_config
from benchmarks.episode import run_episode
from robots import Robot


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a closed-loop run or campaign of more than a few seconds (deselect with -m 'not slow')")


@pytest.fixture(scope="session")
def robot() -> Robot:
    return Robot()


@pytest.fixture(scope="session")
def default_course() -> dict:
    """The default course on the defaults (compiled, fused tick), summary and log."""
    return run_episode(load_config(None), keep_log=True)
