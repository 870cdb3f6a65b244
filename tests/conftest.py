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


@pytest.fixture(scope="session")
def explored():
    """The default cafe explored once from the door: (memory, exploration report, score). ~45 s."""
    from meia.control.explore import Explorer
    from meia.eval.memory_eval import score_memory
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    w = CafeWorld(seed=0)
    memory = MultimodalMemory()
    report = Explorer(w.robot_io(), memory).run()
    score = score_memory(w, memory)
    w.close()
    return memory, report, score


@pytest.fixture()
def memory_copy(explored):
    """A private copy of the explored memory (skills update it as they look)."""
    import copy

    return copy.deepcopy(explored[0])


@pytest.fixture(scope="session")
def memory_dir(explored, tmp_path_factory):
    """The explored memory saved as a folder (for the CLI's --memory)."""
    d = tmp_path_factory.mktemp("memory")
    explored[0].save(d)
    return d
