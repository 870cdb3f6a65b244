"""SSL helpers (DESIGN section 5): correct steps, and one case's ``s_i * l_c / max(l_g, l_p)``.

A step is correct when it executed successfully and is not redundant: leaving it out, the plan still
executes (no step that executed fails) and meets the same goals. Removability is checked from the
last step back, each removable step left out before the earlier ones are checked, so of two
identical steps one counts as correct (``sequential=False`` checks every step alone instead).
"""

from __future__ import annotations

from typing import Iterable

from meia.domain.goals import Goal, goals_met, parse_goals
from meia.domain.oracle import solve
from meia.domain.state import CafeDomain, CafeState, require_state
from meia.domain.skills import Step, StepError, execute, parse_plan
from meia.errors import BadInput


def simulate(state: CafeState, steps: list[Step | StepError], skip: frozenset[int] = frozenset()):
    """Actual-track run: (indices of failed steps, state after each step, final state)."""
    failed, trace, s = [], [], state
    for i, step in enumerate(steps):
        if i in skip:
            trace.append(s)
            continue
        if isinstance(step, StepError):
            failed.append(i)
        else:
            ok, s, _ = execute(s, step)
            if not ok:
                failed.append(i)
        trace.append(s)
    return failed, trace, s


def removable_steps(state: CafeState, steps: list[Step | StepError], goals: tuple[Goal, ...],
                    sequential: bool = True) -> list[int]:
    """Steps that executed and can be left out with no new failure and every met goal still met.

    `sequential` (the default) checks from the last step back and leaves each removable step out
    before checking the earlier ones, so of two identical steps one stays correct; otherwise every
    step is checked alone against the whole plan (the literal reading of DESIGN section 5).
    """
    failed, _, final = simulate(state, steps)
    failed_set = set(failed)
    met = goals_met(goals, final)
    removed: set[int] = set()
    for i in reversed(range(len(steps))):
        if i in failed_set:
            continue
        skip = frozenset(removed | {i}) if sequential else frozenset({i})
        new_failed, _, new_final = simulate(state, steps, skip)
        if set(new_failed) <= failed_set and all(b or not a for a, b in zip(met, goals_met(goals, new_final))):
            removed.add(i)
    return sorted(removed)


def correct_steps(domain: CafeDomain, state: CafeState, plan, goals: Iterable,
                  known: Iterable[str] | None = None, sequential: bool = True) -> list[int]:
    """Indices (from 0) of the plan's correct steps."""
    return _correct(require_state(state), parse_plan(domain, plan, known), parse_goals(domain, goals), sequential)


def _correct(state: CafeState, steps, goal_list, sequential: bool) -> list[int]:
    failed, _, _ = simulate(state, steps)
    removable = set(removable_steps(state, steps, goal_list, sequential))
    return [i for i in range(len(steps)) if i not in failed and i not in removable]


def count_correct_steps(domain: CafeDomain, state: CafeState, plan, goals: Iterable,
                        known: Iterable[str] | None = None, sequential: bool = True) -> int:
    """l_c before the cap: the number of correct steps."""
    return len(correct_steps(domain, state, plan, goals, known, sequential))


def ssl_case(goals_met_fraction: float, l_c: int, l_g: int, l_p: int) -> float:
    """``s_i * min(l_c, l_g) / max(l_g, l_p)``; a case needing no step, answered by no step, scores s_i."""
    if isinstance(goals_met_fraction, bool) or not isinstance(goals_met_fraction, (int, float)) \
            or not 0.0 <= goals_met_fraction <= 1.0:
        raise BadInput(f"goals_met_fraction must be a number in [0, 1], got {goals_met_fraction!r}")
    for name, value in (("l_c", l_c), ("l_g", l_g), ("l_p", l_p)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise BadInput(f"{name} must be a non-negative integer, got {value!r}")
    if l_c > l_p:
        raise BadInput(f"l_c ({l_c}) cannot exceed the plan length l_p ({l_p})")
    denominator = max(l_g, l_p)
    if denominator == 0:
        return float(goals_met_fraction)
    return goals_met_fraction * min(l_c, l_g) / denominator


def score_plan(domain: CafeDomain, state: CafeState, plan, goals: Iterable,
               known: Iterable[str] | None = None, l_g: int | None = None) -> dict:
    """One case scored symbolically: goals met, l_c, l_g (the oracle's, unless given), l_p and SSL."""
    require_state(state)
    steps = parse_plan(domain, plan, known)
    goal_list = parse_goals(domain, goals)
    if l_g is None:
        l_g = len(solve(domain, state, goal_list))
    _, _, final = simulate(state, steps)
    met = goals_met(goal_list, final)
    fraction = sum(met) / len(met) if met else 1.0
    l_c = len(_correct(state, steps, goal_list, True))
    l_p = len(steps)
    return {"goals_met": sum(met), "goals": len(met), "s": fraction, "success": all(met),
            "l_c": l_c, "l_g": l_g, "l_p": l_p, "ssl": ssl_case(fraction, l_c, l_g, l_p)}

