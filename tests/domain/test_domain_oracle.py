"""The oracle: valid, goal-meeting, optimal (vs brute force), deterministic and fast."""

from __future__ import annotations

import random
import time
from dataclasses import replace

import pytest

from meia.domain import (
    SKILL_NAMES, CafeDomain, make_step, oracle_length, oracle_plan, parse_goals, plan_case, solve, validate_plan,
)
from meia.domain.oracle import _Search
from meia.errors import BadInput

from .helpers import astar_unpruned_length, brute_force_length, random_case

DOMAIN = CafeDomain.default(12, objects=["plant_3"])


def test_fifty_random_goal_sets_validate_and_cover_every_skill_and_predicate():
    rng = random.Random(1234)
    skills_used, predicates = set(), set()
    for _ in range(50):
        setup, goals = random_case(rng, DOMAIN, rng.randint(2, 10))
        state = DOMAIN.initial_state(setup)
        plan = oracle_plan(DOMAIN, state, goals)
        report = validate_plan(DOMAIN, state, plan, goals)
        assert report.valid, report.errors
        assert report.success and all(report.goals_met), (goals, plan)
        assert report.errors == [], report.errors  # no redundant step in a shortest plan
        skills_used |= {step["skill"] for step in plan}
        predicates |= {g["predicate"] for g in goals}
    assert skills_used == set(SKILL_NAMES) - {"say"}  # say never changes the symbolic state
    assert len(predicates) == 7


def test_optimal_against_brute_force_bfs():
    small = CafeDomain.default(3)
    rng = random.Random(7)
    checked = 0
    while checked < 14:
        setup, goals = random_case(rng, small, rng.randint(1, 3))
        state = small.initial_state(setup)
        length = oracle_length(small, state, goals)
        if length > 8:
            continue
        assert brute_force_length(small, state, goals, limit=length) == length, (setup, goals)
        checked += 1


def test_heuristic_is_admissible_along_brute_force_paths():
    small = CafeDomain.default(3)
    rng = random.Random(11)
    for _ in range(12):
        setup, goals = random_case(rng, small, rng.randint(1, 3))
        state = small.initial_state(setup)
        search = _Search(small, parse_goals(small, goals), state)
        plan = solve(small, state, goals)
        s = state
        for k, step in enumerate(plan):
            remaining = len(plan) - k
            assert search.heuristic(s) <= remaining
            assert search.heuristic(s) <= brute_force_length(small, s, goals, limit=remaining)
            s = step.skill.effect(s, step.kw)


def test_pruning_keeps_optimum_on_medium_cases():
    """A* over the full unpruned step space (same admissible heuristic) finds the same length."""
    mid = CafeDomain.default(4)
    rng = random.Random(99)
    for _ in range(6):
        setup, goals = random_case(rng, mid, rng.randint(3, 5))
        state = mid.initial_state(setup)
        search = _Search(mid, parse_goals(mid, goals), state)
        assert astar_unpruned_length(mid, state, goals, search.heuristic) == oracle_length(mid, state, goals)


def test_served_multiplicity_needs_one_trip_per_item():
    state = DOMAIN.initial_state()
    goals = [{"predicate": "served", "item": "coffee", "target": "table_3"}] * 3
    plan = oracle_plan(DOMAIN, state, goals)
    assert [s["skill"] for s in plan].count("make_coffee") == 3
    assert len(plan) == 12
    assert validate_plan(DOMAIN, state, plan, goals).success


def test_known_plans_and_edge_cases():
    state = DOMAIN.initial_state({"ac": {"power": "off", "temperature": 26}})
    plan = oracle_plan(DOMAIN, state, [{"predicate": "ac", "change": "cooler"}])
    assert plan == [make_step("move_to", target="ac_panel").to_dict(), make_step("control_ac", action="on").to_dict(),
                    make_step("control_ac", action="cooler").to_dict()]
    assert oracle_plan(DOMAIN, DOMAIN.initial_state({"lights": "off"}), [{"predicate": "lights", "state": "off"}]) == []
    both = [{"predicate": "table_clean", "target": "table_2"}, {"predicate": "floor_clean", "target": "table_2"}]
    state = DOMAIN.initial_state({"dirty_tables": ["table_2"], "spills_near": ["table_2"]})
    assert oracle_length(DOMAIN, state, both) == 10  # towel, wipe, put back (2 moves), mop
    case = {"setup": {"misplaced_chairs_at": ["table_4"]}, "goals": [{"predicate": "chairs_straight", "target": "table_4"}]}
    assert plan_case(DOMAIN, case) == [{"skill": "move_to", "args": {"target": "table_4"}},
                                       {"skill": "straighten_chair", "args": {"target": "table_4"}}]


def test_start_holding_something_is_handled():
    base = DOMAIN.initial_state()
    holding_bread = replace(base, held="bread", place="bar")
    goals = [{"predicate": "served", "item": "coffee", "target": "table_1"}]
    plan = solve(DOMAIN, holding_bread, goals)
    assert len(plan) == 6 and plan[1].name == "place"  # bread put down at the goal table first
    holding_towel = replace(base, held="towel")
    plan = solve(DOMAIN, holding_towel, goals)
    assert [s.name for s in plan][:2] == ["move_to", "put_back"]


def test_unreachable_and_bad_goals_raise_bad_input():
    state = DOMAIN.initial_state({"ac": {"temperature": 16}})
    with pytest.raises(BadInput, match="minimum"):
        solve(DOMAIN, state, [{"predicate": "ac", "change": "cooler"}])
    with pytest.raises(BadInput, match="contradictory"):
        solve(DOMAIN, state, [{"predicate": "lights", "state": "on"}, {"predicate": "lights", "state": "off"}])
    with pytest.raises(BadInput, match="contradictory"):
        solve(DOMAIN, state, [{"predicate": "ac", "change": "off"}, {"predicate": "ac", "change": "warmer"}])
    with pytest.raises(BadInput, match="table_99"):
        solve(DOMAIN, state, [{"predicate": "table_clean", "target": "table_99"}])


def test_deterministic():
    rng = random.Random(5)
    setup, goals = random_case(rng, DOMAIN, 8)
    state = DOMAIN.initial_state(setup)
    first = oracle_plan(DOMAIN, state, goals)
    for _ in range(3):
        assert oracle_plan(DOMAIN, DOMAIN.initial_state(setup), list(goals)) == first


@pytest.mark.parametrize("n_goals", [2, 5, 10])
def test_fast(n_goals):
    rng = random.Random(n_goals)
    worst = 0.0
    for _ in range(10):
        setup, goals = random_case(rng, DOMAIN, n_goals)
        state = DOMAIN.initial_state(setup)
        t0 = time.perf_counter()
        solve(DOMAIN, state, goals)
        worst = max(worst, time.perf_counter() - t0)
    assert worst < 1.0, worst
