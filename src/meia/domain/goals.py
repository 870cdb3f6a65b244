"""The seven goal predicates of DESIGN section 4, parsed, checked and evaluated on a `CafeState`.

``served`` counts multiplicity: a goal list with the same ``served`` goal three times is met only
when three such items rest on the table; the first ``n`` copies count as met when ``n`` are there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

from meia.domain.state import CafeDomain, CafeState
from meia.domain.vocabulary import AC_CHANGES, PREDICATE_ARGS, PREDICATES, TABLE, TEMP_MAX, TEMP_MIN
from meia.errors import BadInput

__all__ = ["AC_CHANGES", "PREDICATES", "PREDICATE_ARGS", "Goal", "ac_change_holds", "all_met", "goals_met",
           "parse_goal", "parse_goals", "unreachable_reason"]


@dataclass(frozen=True)
class Goal:
    """One sub-task; only the fields of its predicate are set."""

    predicate: str
    item: str | None = None
    target: str | None = None
    state: str | None = None
    change: str | None = None

    def to_dict(self) -> dict:
        out = {"predicate": self.predicate}
        for key in PREDICATES[self.predicate]:
            out[key] = getattr(self, key)
        return out

    def holds(self, s: CafeState) -> bool:
        """Whether this goal (a single copy, for ``served``) holds in `s`."""
        return _holds(self, s, 1)

    def __str__(self) -> str:
        return f"{self.predicate}({', '.join(f'{k}={v}' for k, v in self.to_dict().items() if k != 'predicate')})"


def _holds(g: Goal, s: CafeState, copy: int) -> bool:
    p = g.predicate
    if p == "served":
        return s.served_count(g.item, g.target) >= copy
    if p == "lights":
        return s.lights == g.state
    if p == "curtains":
        return s.curtains == g.state
    if p == "ac":
        return ac_change_holds(g.change, s)
    if p == "table_clean":
        return g.target not in s.dirty_tables
    if p == "floor_clean":
        return g.target not in s.spills
    return g.target not in s.misplaced_chairs


def ac_change_holds(change: str, s: CafeState) -> bool:
    """``cooler``/``warmer``: AC on and the set-point below/above the case's initial one; ``on``/``off``: power."""
    if change == "on":
        return s.ac_power == "on"
    if change == "off":
        return s.ac_power == "off"
    initial = s.ac_initial[1]
    if change == "cooler":
        return s.ac_power == "on" and s.temperature < initial
    return s.ac_power == "on" and s.temperature > initial


def parse_goal(domain: CafeDomain, goal) -> Goal:
    """Check a goal dict (or `Goal`) against the domain; raise `BadInput` naming what is wrong.

    The predicates and their arguments are `meia.domain.vocabulary.PREDICATE_ARGS`; a ``target`` must be
    one of `domain`'s tables.
    """
    if isinstance(goal, Goal):
        goal = goal.to_dict()
    if not isinstance(goal, Mapping):
        raise BadInput(f"a goal must be an object with a 'predicate', got {goal!r}")
    if "predicate" not in goal:
        raise BadInput(f"a goal needs a 'predicate' (predicates: {', '.join(PREDICATES)}), got {dict(goal)!r}")
    pred = goal["predicate"]
    if not isinstance(pred, str) or pred not in PREDICATES:
        raise BadInput(f"unknown goal predicate {pred!r} (predicates: {', '.join(PREDICATES)})")
    spec = PREDICATE_ARGS[pred]
    fields = PREDICATES[pred]
    for key in goal:
        if key != "predicate" and key not in spec:
            raise BadInput(f"goal {pred}: unexpected field {key!r} (fields: {', '.join(fields)})")
    for key in fields:
        if key not in goal:
            raise BadInput(f"goal {pred}: missing field {key!r}")
    values = {key: goal[key] for key in fields}
    for key, allowed in spec.items():
        value = values[key]
        if allowed == TABLE:
            domain.require_table(value, f"goal {pred}.{key}")
        elif not isinstance(value, str) or value not in allowed:
            raise BadInput(f"goal {pred}: {key} must be one of {'/'.join(allowed)}, got {value!r}")
    return Goal(pred, **values)


def parse_goals(domain: CafeDomain, goals: Iterable) -> tuple[Goal, ...]:
    if isinstance(goals, (Mapping, str, bytes)):
        raise BadInput(f"goals must be a list of goal objects, got {goals!r}")
    return tuple(parse_goal(domain, g) for g in goals)


def goals_met(goals: Iterable[Goal], s: CafeState) -> list[bool]:
    """One flag per goal, in order; copies of a ``served`` goal are met in order of appearance."""
    seen: dict[Goal, int] = {}
    out = []
    for g in goals:
        seen[g] = seen.get(g, 0) + 1
        out.append(_holds(g, s, seen[g]))
    return out


def all_met(goals: Iterable[Goal], s: CafeState) -> bool:
    return all(goals_met(goals, s))


def unreachable_reason(goals: Iterable[Goal], s: CafeState) -> str | None:
    """Why no plan can meet all `goals` from `s` (contradictory goals, a set-point at its limit), or None."""
    goals = tuple(goals)
    for pred in ("lights", "curtains"):
        states = {g.state for g in goals if g.predicate == pred}
        if len(states) > 1:
            return f"contradictory goals: {pred} both {' and '.join(sorted(states))}"
    changes = {g.change for g in goals if g.predicate == "ac"}
    for a, b in (("on", "off"), ("cooler", "warmer"), ("cooler", "off"), ("warmer", "off")):
        if a in changes and b in changes:
            return f"contradictory goals: ac {a} and ac {b}"
    initial = s.ac_initial[1]
    if "cooler" in changes and initial <= TEMP_MIN:
        return f"ac cooler is impossible: the initial set-point {initial} is already the minimum {TEMP_MIN}"
    if "warmer" in changes and initial >= TEMP_MAX:
        return f"ac warmer is impossible: the initial set-point {initial} is already the maximum {TEMP_MAX}"
    return None
