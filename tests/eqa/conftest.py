"""Shared fixtures of the EQA tests: the packaged dataset (parsed once) and one default-cafe world."""

from __future__ import annotations

import json

import pytest


@pytest.fixture(scope="session")
def packaged_text():
    from meia.eqa.dataset import packaged_path

    return packaged_path().read_text(encoding="utf-8")


@pytest.fixture(scope="session")
def packaged(packaged_text):
    return json.loads(packaged_text)


@pytest.fixture(scope="module")
def cafe():
    from meia.sim.scenes import WORLD_SEED
    from meia.sim.world import CafeWorld

    world = CafeWorld(WORLD_SEED)
    yield world
    world.close()
