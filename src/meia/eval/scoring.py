"""Scoring against the simulator's truth: goal checks and the executor's cross-check.

This is where the simulator's records may be read: to grade a case or a round against the
goals written in it, and to compare the domain's prediction with the world in tests. Nothing
here feeds back into what the robot decides.
"""

from __future__ import annotations

from meia.domain import CafeState
from meia.sim.goals import check_goals, items_on_table

WORLD_FIELDS = ("held", "lights", "curtains", "ac_power", "temperature", "dirty_tables", "spills", "misplaced_chairs",
                "served")


def grade(world, goals) -> list[dict]:
    """Each written goal with ``met`` as the simulator finds it."""
    goals = list(goals or [])
    met = check_goals(world, goals) if goals else []
    return [{**g, "met": bool(m)} for g, m in zip(goals, met)]


def world_state(world, place: str) -> CafeState:
    """The symbolic state read off the world (evaluation and cross-checking only)."""
    served = []
    for t in world.table_names():
        for item, n in sorted(items_on_table(world, t).items()):
            served.append((item, t, n))
    ac = world.devices.ac
    held = None
    if world.held is not None:
        obj = world.objects[world.held]
        held = obj.attrs.get("item", obj.name)
    return CafeState(
        place=place, held=held, lights=world.devices.lights, curtains=world.devices.curtains,
        ac_power=ac.power, temperature=ac.temperature,
        ac_initial=(world.initial_ac["power"], world.initial_ac["temperature"]),
        dirty_tables=frozenset(o.table for o in world.objects.values() if o.kind == "dirt"),
        spills=frozenset(o.table for o in world.objects.values() if o.kind in ("spill", "garbage")),
        misplaced_chairs=frozenset(t for t in world.table_names() if not world.chairs_straight(t)),
        served=tuple(sorted(served)),
    )


def world_cross_check(world):
    """``cross_check(symbolic, executor)`` for `Executor`: the prediction vs the simulator, field by field."""
    from meia.control.executor import _skips, compare  # noqa: PLC0415

    def check(symbolic: CafeState, executor) -> list[dict]:
        # a device the robot has not perceived since the request is a guess in its state, not a prediction
        skip = _skips(executor.perceived())
        out = compare(symbolic, world_state(world, executor.place), fields=WORLD_FIELDS, skip=skip)
        return [{"field": d["field"], "symbolic": d["symbolic"], "world": d["seen"]} for d in out]

    return check


__all__ = ["grade", "world_state", "world_cross_check", "check_goals"]
