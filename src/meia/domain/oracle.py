"""The oracle: a shortest valid plan (fewest steps) from a state to a set of goals; its length is l_g.

A* over `CafeState`s, each step costing 1, with three reductions that keep an optimal plan in the
searched space (docs/domain.md gives the arguments):

* only steps that serve a remaining goal are generated (no coffee nobody ordered, no wiping a
  table that is not a goal, lights only towards the goal state, ...);
* `move_to` only targets a place where some such step is then possible (a move followed by
  another move is never shorter than moving once);
* a step that commutes with everything else (lights, curtains, AC buttons, wipe/mop with the
  tool in hand, straighten with an empty hand) is taken at once when possible.

The heuristic is admissible: the missing non-move steps plus a lower bound on the visits they need
(docs/domain.md). Ties are broken by depth then insertion order, so the result is deterministic.
"""

from __future__ import annotations

import heapq
from collections import Counter
from dataclasses import dataclass
from typing import Iterable, Mapping

from meia.domain.goals import Goal, all_met, parse_goals, unreachable_reason
from meia.domain.skills import Step, apply, make_step, unmet
from meia.domain.state import FOOD, SOURCE, CafeDomain, CafeState, require_state
from meia.errors import BadInput, MeiaError


@dataclass(frozen=True)
class _Todo:
    """What is still missing in one state."""

    deficit: dict          # (item, table) -> count still to serve
    prod: dict             # item -> count still to make / grab
    useful_held: bool      # the held food still has a table to go to
    dirty: frozenset
    spill: frozenset
    chairs: frozenset
    lights: str | None     # the lights action still needed
    curtains: str | None
    ac_next: str | None    # the next AC button to press
    ac_count: int
    take_towel: bool
    take_mop: bool
    releases: int          # put_back / extra place steps still needed (lower bound)


class _Search:
    def __init__(self, domain: CafeDomain, goals: tuple[Goal, ...], start: CafeState):
        self.start = start
        self.goals = goals
        self.need = Counter((g.item, g.target) for g in goals if g.predicate == "served")
        self.lights = next((g.state for g in goals if g.predicate == "lights"), None)
        self.curtains = next((g.state for g in goals if g.predicate == "curtains"), None)
        self.ac = frozenset(g.change for g in goals if g.predicate == "ac")
        self.clean = frozenset(g.target for g in goals if g.predicate == "table_clean")
        self.floor = frozenset(g.target for g in goals if g.predicate == "floor_clean")
        self.chairs = frozenset(g.target for g in goals if g.predicate == "chairs_straight")
        goal_tables = {g.target for g in goals if g.target is not None}
        tables = [t for t in domain.tables if t in goal_tables]
        self.release_tables = tables or [domain.tables[0]]
        self.places = list(domain.stations) + tables
        if not tables:
            self.places.append(domain.tables[0])
        self._todo_cache: dict[CafeState, _Todo] = {}

    # ---- bookkeeping -----------------------------------------------------------------------
    def todo(self, s: CafeState) -> _Todo:
        cached = self._todo_cache.get(s)
        if cached is not None:
            return cached
        deficit = {}
        for key, n in self.need.items():
            missing = n - s.served_count(*key)
            if missing > 0:
                deficit[key] = missing
        item_need = Counter()
        for (item, _), n in deficit.items():
            item_need[item] += n
        useful_held = s.held in FOOD and item_need[s.held] > 0
        prod = {}
        for item, n in item_need.items():
            n -= 1 if s.held == item else 0
            if n > 0:
                prod[item] = n
        dirty, spill, chairs = self.clean & s.dirty_tables, self.floor & s.spills, self.chairs & s.misplaced_chairs
        take_towel = bool(dirty) and s.held != "towel"
        take_mop = bool(spill) and s.held != "mop"
        ac_next, ac_count = self._ac(s)
        pickups = sum(prod.values()) + take_towel + take_mop
        tool_pickups = take_towel + take_mop
        needed = max(pickups - (s.held is None), 1 if chairs and s.held is not None else 0)
        food_places = sum(deficit.values()) - (1 if pickups and not tool_pickups else 0)
        todo = _Todo(
            deficit, prod, useful_held, dirty, spill, chairs,
            self.lights if self.lights and s.lights != self.lights else None,
            self.curtains if self.curtains and s.curtains != self.curtains else None,
            ac_next, ac_count, take_towel, take_mop, max(0, needed - max(0, food_places)),
        )
        self._todo_cache[s] = todo
        return todo

    def _ac(self, s: CafeState) -> tuple[str | None, int]:
        if not self.ac:
            return None, 0
        need_on = s.ac_power == "off" and bool(self.ac & {"on", "cooler", "warmer"})
        need_off = s.ac_power == "on" and "off" in self.ac
        initial = s.ac_initial[1]
        presses, button = 0, None
        if "cooler" in self.ac and s.temperature >= initial:
            presses, button = s.temperature - initial + 1, "cooler"
        elif "warmer" in self.ac and s.temperature <= initial:
            presses, button = initial - s.temperature + 1, "warmer"
        nxt = "on" if need_on else "off" if need_off else button
        return nxt, need_on + need_off + presses

    def heuristic(self, s: CafeState) -> int:
        t = self.todo(s)
        pickups = sum(t.prod.values()) + t.take_towel + t.take_mop
        places = sum(t.deficit.values())
        switches = (t.lights is not None) + (t.curtains is not None) + (t.ac_count > 0)
        actions = (pickups + places + len(t.dirty) + len(t.spill) + len(t.chairs) + (t.lights is not None)
                   + (t.curtains is not None) + t.ac_count + t.releases)
        served_tables = {table for _, table in t.deficit}
        unneeded_food = s.held in FOOD and not t.useful_held
        visits = (pickups + places + len(t.dirty) + len(t.spill) + len(t.chairs - served_tables) + switches
                  + t.releases - (1 if unneeded_food and t.releases else 0))
        if visits and self._required_at(s, t, s.place):
            visits -= 1
        return actions + visits

    def _required_at(self, s: CafeState, t: _Todo, p: str) -> bool:
        """Whether some missing step happens at `p`, whatever the hand holds."""
        if p in t.dirty or p in t.spill or p in t.chairs or any(tb == p for _, tb in t.deficit):
            return True
        if any(p == SOURCE[item][1] for item in t.prod):
            return True
        if (p == "towel_rack" and (t.take_towel or (s.held == "towel" and t.releases))) or (
                p == "mop_station" and (t.take_mop or (s.held == "mop" and t.releases))):
            return True
        if s.held in FOOD and not t.useful_held and t.releases and p in self.release_tables:
            return True
        return (p == "light_switch" and t.lights is not None) or (p == "curtains" and t.curtains is not None) or (
            p == "ac_panel" and t.ac_count > 0)

    # ---- successors ------------------------------------------------------------------------
    @staticmethod
    def _forced_at(s: CafeState, t: _Todo, p: str) -> Step | None:
        """A missing step at `p` that commutes with every other step: taking it at once is optimal."""
        held = s.held
        if p == "light_switch" and t.lights:
            return make_step("control_lights", state=t.lights)
        if p == "curtains" and t.curtains:
            return make_step("control_curtains", state=t.curtains)
        if p == "ac_panel" and t.ac_next:
            return make_step("control_ac", action=t.ac_next)
        if held == "towel" and p in t.dirty:
            return make_step("wipe_table", target=p)
        if held == "mop" and p in t.spill:
            return make_step("mop_floor", target=p)
        if held is None and p in t.chairs:
            return make_step("straighten_chair", target=p)
        return None

    def _hand_steps_at(self, s: CafeState, t: _Todo, p: str) -> list[Step]:
        """Useful steps at `p` that change what the hand holds."""
        held = s.held
        out = []
        if held is None:
            for item, (skill, station) in SOURCE.items():
                if p == station and (t.prod.get(item) or (item == "towel" and t.take_towel)
                                     or (item == "mop" and t.take_mop)):
                    out.append(make_step(skill))
        elif held in FOOD:
            if t.deficit.get((held, p)) or (not t.useful_held and t.releases and p in self.release_tables):
                out.append(make_step("place", target=p))
        elif p == SOURCE[held][1] and t.releases:
            out.append(make_step("put_back"))
        return out

    def successors(self, s: CafeState) -> list[Step]:
        t = self.todo(s)
        forced = self._forced_at(s, t, s.place)
        if forced is not None:
            return [forced]
        moves = [make_step("move_to", target=q) for q in self.places
                 if q != s.place and (self._forced_at(s, t, q) or self._hand_steps_at(s, t, q))]
        return self._hand_steps_at(s, t, s.place) + moves

    # ---- A* ------------------------------------------------------------------------------
    def run(self, max_expansions: int) -> list[Step]:
        start = self.start
        best = {start: 0}
        parent: dict[CafeState, tuple[CafeState, Step] | None] = {start: None}
        heap = [(self.heuristic(start), 0, 0, start)]
        counter = 1
        expansions = 0
        while heap:
            _, neg_g, _, s = heapq.heappop(heap)
            g = -neg_g
            if g > best[s]:
                continue
            if all_met(self.goals, s):
                return self._path(parent, s)
            expansions += 1
            if expansions > max_expansions:
                raise MeiaError(f"oracle search gave up after {max_expansions} expansions")
            for step in self.successors(s):
                assert not unmet(s, step), (s, step)
                nxt = apply(s, step)
                if g + 1 < best.get(nxt, 1 << 30):
                    best[nxt] = g + 1
                    parent[nxt] = (s, step)
                    heapq.heappush(heap, (g + 1 + self.heuristic(nxt), -(g + 1), counter, nxt))
                    counter += 1
        raise BadInput(f"no plan reaches the goals {[str(g) for g in self.goals]}")

    @staticmethod
    def _path(parent, s) -> list[Step]:
        steps = []
        while parent[s] is not None:
            s, step = parent[s]
            steps.append(step)
        return steps[::-1]


def solve(domain: CafeDomain, state: CafeState, goals: Iterable, max_expansions: int = 2_000_000) -> list[Step]:
    """A shortest plan as `Step`s; raises `BadInput` for malformed or unreachable goals."""
    goals = parse_goals(domain, goals)
    require_state(state)
    reason = unreachable_reason(goals, state)
    if reason:
        raise BadInput(reason)
    return _Search(domain, goals, state).run(max_expansions)


def oracle_plan(domain: CafeDomain, state: CafeState, goals: Iterable) -> list[dict]:
    """A shortest plan as step dicts ``{"skill": ..., "args": {...}}``."""
    return [step.to_dict() for step in solve(domain, state, goals)]


def oracle_length(domain: CafeDomain, state: CafeState, goals: Iterable) -> int:
    """l_g: the number of steps of a shortest plan."""
    return len(solve(domain, state, goals))


def plan_case(domain: CafeDomain, case: Mapping) -> list[dict]:
    """The oracle plan of an instruction case (DESIGN section 4): from its `setup` to its `goals`."""
    if not isinstance(case, Mapping) or "goals" not in case:
        raise BadInput("an instruction case must be an object with 'goals'")
    return oracle_plan(domain, domain.initial_state(case.get("setup")), case["goals"])
