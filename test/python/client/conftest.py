"""Fixtures for the client suite: a fake kernel on a socket or pty, and an arm connected to it."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fakebot import FIXTURE_TABLE, FakeRobot  # noqa: E402

import redarm.client as client  # noqa: E402



@pytest.fixture
def table():
    return client.Table.load(FIXTURE_TABLE)


@pytest.fixture
def bot():
    robot = FakeRobot()
    yield robot
    robot.close()


@pytest.fixture
def url(bot):
    return bot.serve_socket()


@pytest.fixture
def arm(url, table):
    with client.connect(url, protocol=table, timeout_s=1.0, connect_timeout_s=2.0) as a:
        yield a
