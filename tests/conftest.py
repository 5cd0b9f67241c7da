import pytest

from robots import Robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    return Robot()
