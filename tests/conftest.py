"""Fixtures shared by every test folder; the plain helpers they use are in tests/helpers.py."""

from __future__ import annotations

import pytest

from tests.helpers import BT_TREE, command, make_bt_run


@pytest.fixture
def run_command():
    """:func:`command`: ``run_command("experiments", "evolve", "--config", path)`` is the finished process."""
    return command


@pytest.fixture(scope="session")
def bt_run(tmp_path_factory):
    """``make_bt_run`` of ``BT_TREE`` with the gate on: one 3000-cycle episode (a time-out)."""
    return make_bt_run(tmp_path_factory.mktemp("bt_run"), BT_TREE)
