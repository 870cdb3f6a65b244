"""A short Python API: build the cafe, explore it, hand the robot a request or a plan, grade the result.

    >>> from meia import api
    >>> world = api.cafe(seed=0, setup={"dirty_tables": ["table_2"]})
    >>> memory = api.explore(world)                      # the robot's own MEM, ~35 s on a laptop CPU
    >>> len(memory.language) > 500
    True
    >>> r = api.execute(world, memory, [
    ...     {"skill": "move_to", "args": {"target": "towel_rack"}}, {"skill": "take_towel", "args": {}},
    ...     {"skill": "move_to", "args": {"target": "table_2"}}, {"skill": "wipe_table", "args": {"target": "table_2"}}],
    ...     goals=[{"predicate": "table_clean", "target": "table_2"}])
    >>> r["validation"]["valid"], r["goals_met"], r["goals_total"]
    (True, 1, 1)
    >>> r = api.instruct(world, memory, "Could I get a glass of water here?", table="table_2")
    >>> r["model"], r["goals"]
    ('builtin', [{'predicate': 'served', 'item': 'water', 'target': 'table_2'}])
    >>> api.grade(world, r["goals"])[0]["met"]
    True
    >>> world.close()

`cafe` and `grade` touch the simulator (the scene and its scoring); `explore`, `execute` and
`instruct` act only through the robot (`world.robot_io()`), as `meia.control` and `meia.agent` do.
"""

from __future__ import annotations

from typing import Iterable, Sequence


def cafe(seed: int = 0, setup: dict | None = None):
    """The default cafe (`CafeWorld`), deterministic from `seed`, with an instruction case's `setup` applied."""
    from meia.sim.world import CafeWorld

    world = CafeWorld(seed)
    if setup:
        world.set_up(setup)
    return world


def explore(world, max_viewpoints: int = 40):
    """Let the robot explore from where it stands; returns its `MultimodalMemory`."""
    from meia.eval.cases import explore_world

    memory, _ = explore_world(world, max_viewpoints=max_viewpoints)
    return memory


def execute(world, memory, steps: Sequence[dict], goals: Iterable[dict] = (), force: bool = False) -> dict:
    """Validate `steps` from the robot's belief (what it perceives plus the `goals` as reported) and
    execute them if valid; the result carries the executor's report and the goals graded in the world."""
    from meia.agent.instruct import belief_state
    from meia.control.executor import Executor
    from meia.eval.scoring import grade as grade_goals

    goals = list(goals)
    ex = Executor(world.robot_io(), memory)
    ex.note_request()
    rep = ex.run(list(steps), goals, force=force, state=belief_state(ex.perceived(), goals))
    graded = grade_goals(world, goals)
    return {**rep.to_dict(), "goals_graded": graded, "goals_met": sum(g["met"] for g in graded)}


def instruct(world, memory, text: str, table: str | None = None, model: str = "builtin", **model_options) -> dict:
    """What a guest at `table` says, understood, planned, validated and carried out by the agent.

    `model`: ``builtin`` (offline) or ``openai:<name>`` (keyword options go to the backend, e.g.
    ``base_url``). The result is the agent's (``goals`` understood, ``plan``, ``steps``,
    ``believed_met``); grade it with `grade` against the goals you expected.
    """
    from meia.agent.instruct import InstructionAgent
    from meia.models import make_model

    agent = InstructionAgent(make_model(model, **model_options), world.robot_io(), memory)
    return agent.handle(text, table)


def grade(world, goals: Iterable[dict]) -> list[dict]:
    """Each goal with ``met`` as the simulator finds it (scoring only)."""
    from meia.eval.scoring import grade as grade_goals

    return grade_goals(world, list(goals))


__all__ = ["cafe", "explore", "execute", "instruct", "grade"]
