"""Shared fixtures: worlds are cheap (~0.4 s) but rendering is not, so tests share them per module."""

import pytest


@pytest.fixture(scope="module")
def world():
    from meia.sim.world import CafeWorld

    w = CafeWorld(seed=0)
    yield w
    w.close()


@pytest.fixture()
def fresh_world():
    from meia.sim.world import CafeWorld

    w = CafeWorld(seed=0)
    yield w
    w.close()
