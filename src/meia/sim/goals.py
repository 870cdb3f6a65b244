"""World-state checks of the seven goal predicates (DESIGN section 4).

Each check reads the physical world: items resting on a table top, dirt bodies on
it, spills and garbage on the floor beside it, chairs at their home poses, and the
device states. ``served`` counts multiplicity: three identical goals need three items.
The predicates, their arguments and what "near a table" means are the domain's
(`meia.domain.vocabulary`); goals are validated by the domain's parser.
"""

from __future__ import annotations

from collections import Counter
from functools import lru_cache

from meia.domain import NEAR_TABLE_RADIUS_M, CafeDomain, Goal, parse_goals


@lru_cache(maxsize=8)
def _domain(tables: tuple[str, ...]) -> CafeDomain:
    return CafeDomain(tables)


def parse_world_goals(world, goals) -> tuple[Goal, ...]:
    """`goals` (dicts or `Goal`) checked by the domain against `world`'s tables; raises `BadInput` naming the fault."""
    return parse_goals(_domain(tuple(world.tables)), goals)


def validate_goal(goal, tables) -> dict:
    """Deprecated: one goal checked by the domain (`meia.domain.parse_goal`) against `tables`; returns its dict."""
    return parse_goals(_domain(tuple(tables)), [goal])[0].to_dict()


def items_on_table(world, table: str) -> Counter:
    """Items (coffee, water, milk, bread) resting on `table`'s top, by kind."""
    t = world.tables[table]
    (cx, cy), (w, d) = t.center, t.size
    out = Counter()
    for obj in world.objects.values():
        if obj.kind != "item" or obj.name == world.held:
            continue
        x, y, z = world.position(obj.name)
        if abs(x - cx) <= w / 2 + 0.02 and abs(y - cy) <= d / 2 + 0.02 and t.height - 0.03 <= z <= t.height + 0.25:
            out[obj.attrs["item"]] += 1
    return out


def table_clean(world, table: str) -> bool:
    t = world.tables[table]
    (cx, cy), (w, d) = t.center, t.size
    for obj in world.objects.values():
        if obj.kind == "dirt":
            x, y, z = world.position(obj.name)
            if abs(x - cx) <= w / 2 and abs(y - cy) <= d / 2 and abs(z - t.height) < 0.1:
                return False
    return True


def floor_clean(world, table: str, radius: float = NEAR_TABLE_RADIUS_M) -> bool:
    t = world.tables[table]
    cx, cy = t.center
    for obj in world.objects.values():
        if obj.kind in ("spill", "garbage"):
            x, y, z = world.position(obj.name)
            if z < 0.2 and (x - cx) ** 2 + (y - cy) ** 2 <= radius ** 2:
                return False
    return True


def ac_goal(world, change: str) -> bool:
    ac, init = world.devices.ac, world.initial_ac
    if change in ("on", "off"):
        return ac.power == change
    if ac.power != "on":
        return False
    return ac.temperature < init["temperature"] if change == "cooler" else ac.temperature > init["temperature"]


def check_goals(world, goals) -> list[bool]:
    """One bool per goal, in order; identical ``served`` goals share the items on the table.

    The goals are validated first by the domain (`meia.domain.parse_goal`): an unknown predicate, a
    missing or extra argument, a bad value or a table this world lacks is a `BadInput` naming it.
    """
    out = []
    used: Counter = Counter()
    served_cache: dict[str, Counter] = {}
    for g in parse_world_goals(world, goals):
        p = g.predicate
        if p == "served":
            have = served_cache.setdefault(g.target, items_on_table(world, g.target))
            key = (g.item, g.target)
            used[key] += 1
            out.append(have[g.item] >= used[key])
        elif p == "lights":
            out.append(world.devices.lights == g.state)
        elif p == "curtains":
            cover = world.devices.curtains_cover_windows()
            out.append(cover > 0.9 if g.state == "closed" else cover < 0.1)
        elif p == "ac":
            out.append(ac_goal(world, g.change))
        elif p == "table_clean":
            out.append(table_clean(world, g.target))
        elif p == "floor_clean":
            out.append(floor_clean(world, g.target))
        else:
            out.append(world.chairs_straight(g.target))
    return out
