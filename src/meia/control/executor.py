"""Run a plan step by step on the robot, with the symbolic state kept beside it.

Before anything moves the plan goes through the domain validator (names known to the
robot's memory, preconditions in order, from the state the robot perceives); an invalid
plan is reported and not executed unless forced. Execution stops at the first failing
step. After every step the symbolic state (the domain's prediction) is compared with the
state the robot perceives (``perceived_disagreements``); an optional ``cross_check``
(test and evaluation only, see `meia.eval.scoring.world_cross_check`) compares it with the
simulator's truth as well. Goals are reported as the robot believes them; grading them
against the world is the evaluation layer's business (`meia.eval`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from meia.control.belief import perceived_state
from meia.control.skills import AT_DISTANCE, SkillRunner
from meia.domain import CafeDomain, CafeState, apply, goals_met, parse_goals, parse_step, validate_plan


@dataclass
class ExecReport:
    validation: dict
    steps: list = field(default_factory=list)
    goals: list = field(default_factory=list)
    goals_believed: int = 0
    goals_total: int = 0
    path_cm: float = 0.0
    executed: bool = False
    perceived_disagreements: list = field(default_factory=list)
    disagreements: list = field(default_factory=list)

    @property
    def steps_ok(self) -> bool:
        return self.executed and all(s["ok"] for s in self.steps)

    @property
    def believed_success(self) -> bool:
        """Every step ran and the robot sees every goal met (its own judgement, not a grade)."""
        return self.steps_ok and self.goals_believed == self.goals_total

    def to_dict(self) -> dict:
        return {"validation": self.validation, "steps": self.steps, "goals_believed": self.goals_believed,
                "goals_total": self.goals_total, "goals": self.goals, "path_cm": round(self.path_cm, 1),
                "executed": self.executed, "perceived_disagreements": self.perceived_disagreements,
                "disagreements": self.disagreements}


def memory_tables(memory) -> list[str]:
    return [e.name for e in memory.language.entries() if e.category == "table"]


def domain_for(memory) -> CafeDomain:
    """The symbolic domain as the robot knows it: the tables and objects in its memory."""
    return CafeDomain(memory_tables(memory), objects=[e.name for e in memory.language.entries()])


PERCEIVED_FIELDS = ("held", "lights", "curtains", "ac_power", "temperature", "dirty_tables", "spills", "served")


def compare(symbolic: CafeState, actual: CafeState, fields=PERCEIVED_FIELDS, skip=()) -> list[dict]:
    out = []
    for f in fields:
        if f in skip:
            continue
        a, b = getattr(symbolic, f), getattr(actual, f)
        if a != b:
            out.append({"field": f, "symbolic": _show(a), "seen": _show(b)})
    return out


def _show(v):
    if isinstance(v, frozenset):
        return sorted(v)
    if isinstance(v, tuple):
        return [list(x) if isinstance(x, tuple) else x for x in v]
    return v


class Executor:
    """Validates and executes plans on a robot with a memory.

    Args:
        robot, memory: the robot (`RobotIO`) and its memory (already explored).
        runner: the `SkillRunner` (created when not given).
        cross_check: ``cross_check(symbolic_state, executor) -> [disagreement dicts]``, called after
            every step; for tests and evaluation (it may read the simulator), never for decisions.
    """

    def __init__(self, robot, memory, runner: SkillRunner | None = None,
                 cross_check: Callable[[CafeState, "Executor"], list] | None = None):
        self.robot = robot
        self.memory = memory
        self.runner = runner or SkillRunner(robot, memory)
        self.cross_check = cross_check
        self.place = "door"
        self.request_tick: int | None = None

    def domain(self) -> CafeDomain:
        return domain_for(self.memory)

    def note_request(self) -> None:
        """A request came: the robot looks where it stands, and device states seen before now are stale."""
        from meia.control.perceive import head_look  # noqa: PLC0415

        head_look(self.robot, self.memory)
        self.request_tick = self.memory.devices.tick

    def where(self) -> str:
        """Where the robot believes it stands: its last ``move_to`` target while it is still there by odometry
        (a skill such as ``straighten_chair`` walks about), else ``elsewhere``, so that a plan goes there first."""
        if self.place != "door":
            d = self.runner.distance_to(self.place)
            if d is None or d > AT_DISTANCE:
                return "elsewhere"
        return self.place

    def perceived(self):
        self.place = self.where()
        return perceived_state(self.memory, self.place, self.runner.held_item, self.runner.holding, self.request_tick)

    def state(self) -> CafeState:
        return self.perceived().state

    def validate(self, steps, goals=None, state: CafeState | None = None):
        d = self.domain()
        return validate_plan(d, self.state() if state is None else state, steps, goals, known=d.known)

    def run(self, steps, goals=(), force: bool = False, state: CafeState | None = None) -> ExecReport:
        """Validate `steps` (from `state`, by default the perceived one), execute them if valid (or
        forced), and say which `goals` the robot now sees met."""
        goals = list(goals or [])
        d = self.domain()
        parsed_goals = parse_goals(d, goals)  # bad goals are bad input
        state = self.state() if state is None else state
        report = validate_plan(d, state, steps, goals, known=d.known)
        rep = ExecReport(validation={"valid": report.valid, "errors": report.errors}, goals_total=len(goals))
        start_m = self.robot.path_length_m
        symbolic = state
        known_before = _known(self.perceived())
        if report.valid or force:
            rep.executed = True
            for i, raw in enumerate(steps):
                try:
                    step = parse_step(d, raw, d.known)
                except Exception as exc:  # noqa: BLE001 - a rejected step is reported, never executed
                    rep.steps.append({"skill": raw.get("skill") if isinstance(raw, dict) else None, "ok": False, "reason": str(exc)})
                    break
                res = self.runner.run(step.name, step.kw)
                rep.steps.append(res.to_dict())
                if not res.ok:
                    break
                symbolic = apply(symbolic, step)
                if step.name == "move_to":
                    self.place = step.kw["target"]
                seen = self.perceived()
                symbolic = _rebase(symbolic, seen, known_before)
                known_before = _known(seen)
                rep.perceived_disagreements += [{"step": i, **x} for x in compare_perceived(symbolic, seen)]
                if self.cross_check is not None:
                    rep.disagreements += [{"step": i, **x} for x in self.cross_check(symbolic, self)]
        final = self.perceived()
        met = goals_met(parsed_goals, _with_symbolic_unknowns(final, symbolic)) if goals else []
        rep.goals = [{**g, "believed_met": bool(m)} for g, m in zip(goals, met)]
        rep.goals_believed = int(sum(met))
        rep.path_cm = (self.robot.path_length_m - start_m) * 100.0
        return rep


MESS_FIELDS = ("dirty_tables", "spills")


def compare_perceived(symbolic: CafeState, seen) -> list[dict]:
    """The prediction against perception. A mess that was reported but not seen yet is no disagreement (the
    robot has not looked there); one seen that the prediction says is gone is."""
    out = compare(symbolic, seen.state, skip=_skips(seen) + MESS_FIELDS)
    for f in MESS_FIELDS:
        extra = getattr(seen.state, f) - getattr(symbolic, f)
        if extra:
            out.append({"field": f, "symbolic": _show(getattr(symbolic, f)), "seen": _show(getattr(seen.state, f))})
    return out


DEVICE_FIELDS = {"lights": ("lights",), "curtains": ("curtains",), "ac": ("ac_power", "temperature", "ac_initial")}


def _known(seen) -> frozenset:
    return frozenset(DEVICE_FIELDS) - frozenset(seen.unknown)


def _rebase(symbolic: CafeState, seen, known_before) -> CafeState:
    """A device the robot had not perceived and now has: its prediction gives way to the reading (the
    guess it planned with was not a prediction)."""
    from dataclasses import replace

    fill = {}
    for dev, fields in DEVICE_FIELDS.items():
        if dev not in known_before and dev not in seen.unknown:
            fill.update({f: getattr(seen.state, f) for f in fields})
    return replace(symbolic, **fill) if fill else symbolic


def _skips(seen) -> tuple:
    """The state fields the robot has not perceived (excluded from comparisons)."""
    out = []
    if "lights" in seen.unknown:
        out.append("lights")
    if "curtains" in seen.unknown:
        out.append("curtains")
    if "ac" in seen.unknown:
        out += ["ac_power", "temperature"]
    return tuple(out)


def _with_symbolic_unknowns(seen, symbolic: CafeState) -> CafeState:
    """The perceived state, with what the robot has not perceived taken from the plan's prediction."""
    from dataclasses import replace

    fill = {}
    if "lights" in seen.unknown:
        fill["lights"] = symbolic.lights
    if "curtains" in seen.unknown:
        fill["curtains"] = symbolic.curtains
    if "ac" in seen.unknown:
        fill.update(ac_power=symbolic.ac_power, temperature=symbolic.temperature, ac_initial=symbolic.ac_initial)
    fill["misplaced_chairs"] = symbolic.misplaced_chairs
    return replace(seen.state, **fill)


__all__ = ["Executor", "ExecReport", "domain_for", "compare", "AT_DISTANCE"]
