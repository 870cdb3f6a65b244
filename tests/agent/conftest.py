"""Fixtures of the agent tests: the explored cafe memory (once a session) and a real chat server.

`agent_memory` reuses the repository-wide ``explored`` fixture when there is one and otherwise
explores the default cafe once itself (~25-45 s); tests take private deep copies (`memory`).
`llm_server` is the chat-completions test server of ``tests/chat_server.py`` (a `ChatServer` on
127.0.0.1) that answers POSTs from a script of ``llm_server.reply(...)`` / ``llm_server.error(...)``
items (static methods, so test modules never import the server module), keeping every request; an
empty script answers ``error(500, "script exhausted")``. `secret` puts the test key in the
environment and `llm` builds ``openai:test-model`` models on the server.
"""

from __future__ import annotations

import copy

import pytest
from chat_server import llm, llm_server, secret  # noqa: F401 - fixtures


@pytest.fixture(scope="session")
def agent_memory(request):
    """The default cafe (seed 0) explored from the door: a `MultimodalMemory` (do not modify)."""
    try:
        return request.getfixturevalue("explored")[0]
    except pytest.FixtureLookupError:
        pass
    from meia.control.explore import Explorer
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    with CafeWorld(0) as world:
        memory = MultimodalMemory()
        Explorer(world.robot_io(), memory).run()
    return memory


@pytest.fixture()
def memory(agent_memory):
    """A private copy of the explored memory (skills add what they see)."""
    return copy.deepcopy(agent_memory)


@pytest.fixture(scope="session")
def saved_memory(agent_memory, tmp_path_factory):
    """The explored memory saved as a folder, for ``meia run --memory``."""
    d = tmp_path_factory.mktemp("agent-memory")
    agent_memory.save(d)
    return d


@pytest.fixture()
def world():
    from meia.sim.world import CafeWorld

    w = CafeWorld(0)
    yield w
    w.close()
