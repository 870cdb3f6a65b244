"""Shared test helpers: random goal sets and a brute-force planner over the full, unpruned step space."""

from __future__ import annotations

import heapq
import random
from collections import deque

from meia.domain import AC_ACTIONS, SOURCE, CafeDomain, CafeState, Step, all_met, apply, make_step, parse_goals, unmet
from meia.eval.registry import sample_case


def random_case(rng: random.Random, domain: CafeDomain, n_goals: int, tables: int | None = None):
    """A consistent (setup, goals) pair with `n_goals` goals drawn over all seven predicates (the oracle
    benchmark's sampler, over the first `tables` tables of `domain`)."""
    return sample_case(rng, list(domain.tables[: tables or len(domain.tables)]), n_goals)


def all_steps(domain: CafeDomain) -> list[Step]:
    """Every step instance of the domain except `say` (which never changes the state)."""
    steps = [make_step("move_to", target=t) for t in sorted(domain.known)]
    steps += [make_step(skill) for skill, _ in SOURCE.values()] + [make_step("put_back")]
    for t in domain.tables:
        steps += [make_step(name, target=t) for name in ("place", "wipe_table", "mop_floor", "straighten_chair")]
    steps += [make_step("control_ac", action=a) for a in AC_ACTIONS]
    steps += [make_step("control_curtains", state=v) for v in ("open", "closed")]
    steps += [make_step("control_lights", state=v) for v in ("on", "off")]
    return steps


def brute_force_length(domain: CafeDomain, state: CafeState, goals, limit: int = 12) -> int | None:
    """Breadth-first search over all applicable steps: the true shortest plan length (None past `limit`)."""
    goals = parse_goals(domain, goals)
    steps = all_steps(domain)
    seen = {state}
    frontier = deque([(state, 0)])
    while frontier:
        s, g = frontier.popleft()
        if all_met(goals, s):
            return g
        if g >= limit:
            continue
        for step in steps:
            if not unmet(s, step):
                t = apply(s, step)
                if t not in seen:
                    seen.add(t)
                    frontier.append((t, g + 1))
    return None


def astar_unpruned_length(domain: CafeDomain, state: CafeState, goals, heuristic) -> int:
    """A* over the full step space with the given (admissible) heuristic: checks the oracle's pruning."""
    goals = parse_goals(domain, goals)
    steps = all_steps(domain)
    best = {state: 0}
    heap = [(heuristic(state), 0, 0, state)]
    counter = 1
    while heap:
        _, neg_g, _, s = heapq.heappop(heap)
        g = -neg_g
        if g > best[s]:
            continue
        if all_met(goals, s):
            return g
        for step in steps:
            if not unmet(s, step):
                t = apply(s, step)
                if g + 1 < best.get(t, 1 << 30):
                    best[t] = g + 1
                    heapq.heappush(heap, (g + 1 + heuristic(t), -(g + 1), counter, t))
                    counter += 1
    raise AssertionError("no plan")
