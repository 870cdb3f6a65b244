"""World-state checks of the seven goal predicates (DESIGN section 4).

Each check reads the physical world: items resting on a table top, dirt bodies on
it, spills and garbage on the floor beside it, chairs at their home poses, and the
device states. ``served`` counts multiplicity: three identical goals need three items.
"""

from __future__ import annotations

from collections import Counter

from meia.errors import BadInput
from meia.sim.devices import ITEMS

PREDICATES = {
    "served": {"item": ITEMS, "target": "table"},
    "lights": {"state": ("on", "off")},
    "curtains": {"state": ("open", "closed")},
    "ac": {"change": ("cooler", "warmer", "on", "off")},
    "table_clean": {"target": "table"},
    "floor_clean": {"target": "table"},
    "chairs_straight": {"target": "table"},
}


def validate_goal(goal, tables) -> dict:
    """Check one goal dict's predicate and arguments; returns it, or raises `BadInput`."""
    if not isinstance(goal, dict) or "predicate" not in goal:
        raise BadInput(f"bad goal {goal!r}: expected an object with a 'predicate'")
    pred = goal["predicate"]
    if pred not in PREDICATES:
        raise BadInput(f"unknown goal predicate {pred!r}; predicates are {', '.join(PREDICATES)}")
    spec = PREDICATES[pred]
    extra = set(goal) - set(spec) - {"predicate"}
    if extra:
        raise BadInput(f"goal {pred!r} has unknown argument(s) {', '.join(sorted(extra))}")
    for arg, allowed in spec.items():
        if arg not in goal:
            raise BadInput(f"goal {pred!r} needs argument {arg!r}")
        value = goal[arg]
        ok = value in tables if allowed == "table" else value in allowed
        if not ok:
            choices = "a table name" if allowed == "table" else ", ".join(allowed)
            raise BadInput(f"goal {pred!r}: bad {arg} {value!r}; expected {choices}")
    return goal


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


def floor_clean(world, table: str, radius: float = 1.8) -> bool:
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
    """One bool per goal, in order; identical ``served`` goals share the items on the table."""
    goals = [validate_goal(g, world.tables) for g in goals]
    out = []
    used: Counter = Counter()
    served_cache: dict[str, Counter] = {}
    for g in goals:
        p = g["predicate"]
        if p == "served":
            have = served_cache.setdefault(g["target"], items_on_table(world, g["target"]))
            key = (g["item"], g["target"])
            used[key] += 1
            out.append(have[g["item"]] >= used[key])
        elif p == "lights":
            out.append(world.devices.lights == g["state"])
        elif p == "curtains":
            cover = world.devices.curtains_cover_windows()
            out.append(cover > 0.9 if g["state"] == "closed" else cover < 0.1)
        elif p == "ac":
            out.append(ac_goal(world, g["change"]))
        elif p == "table_clean":
            out.append(table_clean(world, g["target"]))
        elif p == "floor_clean":
            out.append(floor_clean(world, g["target"]))
        else:
            out.append(world.chairs_straight(g["target"]))
    return out
