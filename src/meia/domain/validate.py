"""The plan validator: run a plan symbolically and classify what is wrong with it.

Error types (in the spirit of the Embodied Agent Interface), steps counted from 0:

* ``unknown_skill`` - the step names no skill;
* ``bad_argument`` - a malformed step, a missing or extra argument, a value outside its choices;
* ``unknown_object`` - a name that is not among the known objects (hallucinated);
* ``affordance`` - a known object the skill cannot act on (``wipe_table`` on ``coffee_machine``);
* ``missing_step`` - a precondition no step of the plan establishes (``not holding towel``);
* ``wrong_order`` - every unmet precondition is established, but only by a later step;
* ``redundant_step`` - a step that changes nothing, repeats the step before it, or (in a plan that
  fully executes, with goals given) can be left out with the plan still executing and meeting the
  same goals. ``say`` is never reported (it has no symbolic effect, but talking is not a flaw).

Two tracks are simulated. The *actual* track is what happens: a step that fails changes nothing
(it is skipped) and the rest runs on; it gives the per-step results, the final state and the goals
met. The *diagnosis* track assumes each failed step's own effect happened, so one flaw is reported
once instead of cascading (after a wrong-order ``take_towel`` the later ``wipe_table`` is not
reported again). Rejected steps (unknown skill/object, bad argument, affordance) are skipped in both.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from meia.domain.goals import Goal, goals_met, parse_goals
from meia.domain.score import removable_steps, simulate
from meia.domain.skills import Step, StepError, apply, establishes, execute, parse_plan, unmet
from meia.domain.state import CafeDomain, CafeState, require_state

ERROR_TYPES = ("unknown_skill", "bad_argument", "unknown_object", "affordance", "missing_step", "wrong_order",
               "redundant_step")
GOAL_FAILURE_TYPES = ("undone", "step_failed", "insufficient", "not_attempted")


@dataclass
class PlanReport:
    """The validator's verdict. `valid`: every step executed; `success`: valid and all goals met."""

    valid: bool
    errors: list[dict]
    steps: list[dict]
    final_state: CafeState
    goals: tuple[Goal, ...] = ()
    goals_met: list[bool] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.valid and all(self.goals_met)

    @property
    def goals_met_fraction(self) -> float:
        return sum(self.goals_met) / len(self.goals_met) if self.goals_met else 1.0

    def errors_of(self, type_: str) -> list[dict]:
        return [e for e in self.errors if e["type"] == type_]

    def to_dict(self) -> dict:
        return {
            "valid": self.valid, "success": self.success, "errors": self.errors, "steps": self.steps,
            "final_state": self.final_state.to_dict(),
            "goals": [{**g.to_dict(), "met": m} for g, m in zip(self.goals, self.goals_met)],
            "goals_met": sum(self.goals_met), "goals_met_fraction": self.goals_met_fraction,
        }


def _diagnose(i: int, step: Step, missing, s: CafeState, steps) -> dict:
    """wrong_order if a later step establishes every unmet precondition, else missing_step."""
    later: dict = {}
    for c in missing:
        for j in range(i + 1, len(steps)):
            if isinstance(steps[j], Step) and c in establishes(steps[j]):
                later[c] = j
                break
    text = "; ".join(c.unmet_text(s) for c in missing)
    if len(later) == len(missing):
        fixes = ", ".join(f"step {j} ({steps[j]})" for j in sorted(set(later.values())))
        return {"step": i, "type": "wrong_order", "detail": f"{step}: {text}; established only later by {fixes}"}
    return {"step": i, "type": "missing_step", "detail": f"{step}: {text}"}


def validate_plan(domain: CafeDomain, state: CafeState, plan, goals: Iterable | None = None,
                  known: Iterable[str] | None = None) -> PlanReport:
    """Run `plan` from `state`; `known` overrides the domain's names as the set a plan may mention."""
    require_state(state)
    steps = parse_plan(domain, plan, known)
    goal_list = parse_goals(domain, goals) if goals is not None else ()
    errors: list[dict] = []
    results: list[dict] = []
    actual = assumed = state
    prev_ok: Step | None = None
    for i, step in enumerate(steps):
        if isinstance(step, StepError):
            errors.append({"step": i, "type": step.type, "detail": step.detail})
            results.append({"step": i, "skill": None, "ok": False, "reason": step.detail})
            prev_ok = None
            continue
        ok, actual_next, missing = execute(actual, step)
        reason = "; ".join(c.unmet_text(actual) for c in missing) or None
        results.append({"step": i, "skill": step.name, "args": step.kw, "ok": ok, "reason": reason})
        actual = actual_next
        diag_missing = unmet(assumed, step)
        if diag_missing:
            if prev_ok == step:
                errors.append({"step": i, "type": "redundant_step", "detail": f"{step} repeats step {i - 1}"
                               f" and cannot execute again: {diag_missing[0].unmet_text(assumed)}"})
            else:
                errors.append(_diagnose(i, step, diag_missing, assumed, steps))
            assumed = apply(assumed, step)
            prev_ok = None
            continue
        nxt = apply(assumed, step)
        if nxt == assumed and step.name != "say":
            errors.append({"step": i, "type": "redundant_step", "detail": f"{step} changes nothing: its effects already hold"})
        assumed, prev_ok = nxt, step
    valid = all(r["ok"] for r in results)
    if goal_list and valid:
        flagged = {e["step"] for e in errors}
        for i in removable_steps(state, steps, goal_list):
            if i not in flagged and steps[i].name != "say":  # speech is never a flaw (see docs/domain.md)
                errors.append({"step": i, "type": "redundant_step", "detail": f"{steps[i]}: leaving it out, the plan"
                               " still executes and meets the same goals"})
        errors.sort(key=lambda e: e["step"])
    return PlanReport(valid, errors, results, actual, goal_list, goals_met(goal_list, actual))


_ADDRESSES = {"served": "place", "lights": "control_lights", "curtains": "control_curtains", "ac": "control_ac",
              "table_clean": "wipe_table", "floor_clean": "mop_floor", "chairs_straight": "straighten_chair"}


def classify_goal_failures(domain: CafeDomain, state: CafeState, plan, goals: Iterable,
                           known: Iterable[str] | None = None) -> list[dict]:
    """For each goal not met at the end: ``undone`` (met once, then lost), ``step_failed`` (a step aimed at
    it did not execute), ``insufficient`` (its steps ran but fell short) or ``not_attempted``."""
    require_state(state)
    steps = parse_plan(domain, plan, known)
    goal_list = parse_goals(domain, goals)
    failed, trace, final = simulate(state, steps)
    trace_met = [goals_met(goal_list, s) for s in [state] + trace]  # trace_met[i + 1]: after step i
    out = []
    for k, (goal, met) in enumerate(zip(goal_list, goals_met(goal_list, final))):
        if met:
            continue
        entry = {"goal": goal.to_dict(), "index": k}
        was = [i for i, flags in enumerate(trace_met) if flags[k]]
        aimed = [i for i, st in enumerate(steps) if isinstance(st, Step) and st.name == _ADDRESSES[goal.predicate]
                 and (goal.target is None or st.kw.get("target") == goal.target)]
        if was:
            lost = was[-1]  # trace_met[lost + 1] is the first state after it without the goal
            when = "initially" if lost == 0 else f"after step {lost - 1}"
            entry.update(type="undone", detail=f"{goal} held {when}, undone by step {lost} ({steps[lost]})")
        elif any(i in failed for i in aimed):
            i = next(i for i in aimed if i in failed)
            entry.update(type="step_failed", detail=f"step {i} ({steps[i]}) aimed at {goal} did not execute")
        elif aimed:
            entry.update(type="insufficient", detail=f"{goal}: steps {aimed} ran but {_shortfall(goal, final, goal_list)}")
        else:
            entry.update(type="not_attempted", detail=f"no {_ADDRESSES[goal.predicate]} step for {goal} in the plan")
        out.append(entry)
    return out


def _shortfall(goal: Goal, s: CafeState, goal_list) -> str:
    if goal.predicate == "served":
        want = sum(1 for g in goal_list if g == goal)
        return f"only {s.served_count(goal.item, goal.target)} of {want} {goal.item} reached {goal.target}"
    if goal.predicate == "ac":
        return (f"the AC ends {s.ac_power} at {s.temperature} (initially {s.ac_initial[0]} at {s.ac_initial[1]})")
    return "the goal does not hold at the end"
