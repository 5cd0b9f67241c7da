import pytest

from benchmarks.config import load_config
from benchmarks.scenario import run_episode
from robots import Robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    return Robot()


@pytest.fixture(scope="session")
def default_course() -> dict:
    """The default course (numeric robot terms, VM evaluation), summary and log."""
    return run_episode(load_config(None, ["controller.codegen=vm"]), keep_log=True)
