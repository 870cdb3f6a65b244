"""The robot's belief about the cafe, from its own perception only (DESIGN section 1a).

`perceived_state` turns MEM (what the cameras have seen: items standing on tables, messes
beside them, the device states read off the images) and the robot's own body (where it
stands, what it holds) into the symbolic `CafeState` the planner and the validator work
on. What the robot has not perceived is reported in ``unknown`` and filled with the
domain's defaults; the agent then plans the step that goes and checks (the skills read
the device at the device).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from meia.domain import FOOD, CafeState

NEAR_TABLE_M = 1.8
"""A mess within this distance of a table's centre belongs to that table (as the goal checks count it)."""

MESS_PREFIXES = {"dirty_tables": ("dirt_",), "spills": ("spill_", "garbage_")}


@dataclass
class Perceived:
    state: CafeState
    unknown: set = field(default_factory=set)


def _nearest_table(tables, x: float, y: float):
    best, best_d = None, float("inf")
    for t in tables:
        d = math.hypot(t.position[0] - x, t.position[1] - y)
        if d < best_d:
            best, best_d = t, d
    return best, best_d


def on_table(entry, table, margin: float = 0.03) -> bool:
    """Does the remembered `entry` stand on the remembered `table`'s top?"""
    top = table.position[2] + table.size[2] / 2
    return (abs(entry.position[0] - table.position[0]) <= table.size[0] / 2 + margin
            and abs(entry.position[1] - table.position[1]) <= table.size[1] / 2 + margin
            and top - 0.05 <= entry.position[2] <= top + 0.3)


def served_seen(memory, holding: str | None = None) -> tuple:
    """``(item, table, count)`` of the served items MEM has seen standing on tables."""
    tables = [e for e in memory.language.entries() if e.category == "table"]
    counts: Counter = Counter()
    for e in memory.language.entries():
        kind = e.name.rsplit("_", 1)[0]
        if kind not in FOOD or e.category != "item" or e.name == holding:
            continue
        for t in tables:
            if on_table(e, t):
                counts[(kind, t.name)] += 1
                break
    return tuple(sorted((it, tb, n) for (it, tb), n in counts.items()))


def messes_seen(memory) -> dict[str, frozenset]:
    """Tables with dirt on them / a spill or garbage beside them, as MEM has seen them."""
    tables = [e for e in memory.language.entries() if e.category == "table"]
    out = {f: set() for f in MESS_PREFIXES}
    for f, prefixes in MESS_PREFIXES.items():
        for e in memory.language.entries():
            if e.name.startswith(prefixes) and tables:
                t, d = _nearest_table(tables, e.position[0], e.position[1])
                if d < NEAR_TABLE_M:
                    out[f].add(t.name)
    return {f: frozenset(v) for f, v in out.items()}


def _initial(first, power: str, temp) -> tuple[str, int]:
    """The ``ac`` goals' reference: the first reading since the request (an AC that was off shows no set
    point: its reference temperature is the one it shows once on)."""
    if first is None:
        return (power, int(temp))
    return (first.power, int(first.temperature if first.temperature is not None else temp))


def perceived_state(memory, place: str, held: str | None, holding: str | None = None,
                    since_tick: int | None = None) -> Perceived:
    """The symbolic state as the robot perceives it (see the module docstring).

    Args:
        memory: the robot's `MultimodalMemory` (its ``devices`` hold the last device readings).
        place: where the robot believes it stands (the last ``move_to`` target).
        held: the kind of what it holds (``coffee`` ... ``mop``), known because it grasped it.
        holding: the held object's name (not counted as served).
        since_tick: device states seen before this observation of the memory (before the request) are
            stale: unknown. The ``ac`` goals' reference is the first AC reading since then.
    """
    base = CafeState()
    unknown = set()
    dev = memory.devices
    lights = dev.lights if dev.fresh("lights", since_tick) else None
    curtains = dev.curtains if dev.fresh("curtains", since_tick) else None
    ac = dev.ac if dev.fresh("ac", since_tick) else None
    first = dev.first_ac_since(since_tick) if since_tick is not None else ac
    if lights is None:
        unknown.add("lights")
    if curtains is None:
        unknown.add("curtains")
    if ac is None:
        unknown.add("ac")
    power = ac.power if ac is not None else base.ac_power
    temp = ac.temperature if ac is not None and ac.temperature is not None else base.temperature
    messes = messes_seen(memory)
    state = CafeState(
        place=place, held=held, lights=lights or base.lights, curtains=curtains or base.curtains,
        ac_power=power, temperature=int(temp), ac_initial=_initial(first, power, temp),
        dirty_tables=messes["dirty_tables"], spills=messes["spills"], misplaced_chairs=frozenset(),
        served=served_seen(memory, holding),
    )
    return Perceived(state, unknown)


__all__ = ["Perceived", "perceived_state", "served_seen", "messes_seen", "on_table", "NEAR_TABLE_M"]
