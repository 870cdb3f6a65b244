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
    """The default cafe explored once from the door: (memory, exploration report, score). ~45 s.

    The memory also fills the exploration cache (`meia.eval.gym_env.cached_memory`, seed 0), when it is
    empty, so that the benchmark runs of later tests load it instead of exploring the same cafe again."""
    from meia.control.explore import Explorer
    from meia.eval.memory_eval import score_memory
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    from meia.eval import gym_env

    w = CafeWorld(seed=0)
    memory = MultimodalMemory()
    report = Explorer(w.robot_io(), memory).run()
    score = score_memory(w, memory)
    w.close()
    path, key = gym_env.cache_path(0)  # the same exploration the benchmarks' cache holds: fill it for them
    if not (path / "key.json").is_file():
        gym_env.store_memory(memory, path, key)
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
