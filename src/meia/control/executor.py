"""Run a plan step by step in the world, with the symbolic state kept beside it.

Before anything moves the plan goes through the domain validator (names known to the
robot's memory, preconditions in order); an invalid plan is reported and not executed
unless forced. Execution stops at the first failing step. After every step the
symbolic state (the domain's prediction) is compared with the state read off the world;
any disagreement is reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from meia.control.skills import AT_DISTANCE, SkillRunner
from meia.domain import CafeDomain, CafeState, apply, parse_goals, parse_step, validate_plan
from meia.sim.goals import check_goals, items_on_table


@dataclass
class ExecReport:
    validation: dict
    steps: list = field(default_factory=list)
    goals: list = field(default_factory=list)
    goals_met: int = 0
    goals_total: int = 0
    path_cm: float = 0.0
    executed: bool = False
    disagreements: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.executed and all(s["ok"] for s in self.steps) and self.goals_met == self.goals_total

    def to_dict(self) -> dict:
        return {"validation": self.validation, "steps": self.steps, "goals_met": self.goals_met,
                "goals_total": self.goals_total, "goals": self.goals, "path_cm": round(self.path_cm, 1),
                "executed": self.executed, "disagreements": self.disagreements}


def domain_for(world, memory) -> CafeDomain:
    """The symbolic domain of this cafe; the objects a plan may name are those in memory."""
    return CafeDomain(world.table_names(), objects=[e.name for e in memory.language.entries()])


def held_kind(world) -> str | None:
    if world.held is None:
        return None
    obj = world.objects[world.held]
    return obj.attrs.get("item", obj.name)


def world_state(world, place: str) -> CafeState:
    """The symbolic state read off the world (evaluation and cross-checking only)."""
    served = []
    for t in world.table_names():
        for item, n in sorted(items_on_table(world, t).items()):
            served.append((item, t, n))
    ac = world.devices.ac
    return CafeState(
        place=place, held=held_kind(world), lights=world.devices.lights, curtains=world.devices.curtains,
        ac_power=ac.power, temperature=ac.temperature,
        ac_initial=(world.initial_ac["power"], world.initial_ac["temperature"]),
        dirty_tables=frozenset(o.table for o in world.objects.values() if o.kind == "dirt"),
        spills=frozenset(o.table for o in world.objects.values() if o.kind in ("spill", "garbage")),
        misplaced_chairs=frozenset(t for t in world.table_names() if not world.chairs_straight(t)),
        served=tuple(sorted(served)),
    )


COMPARED = ("held", "lights", "curtains", "ac_power", "temperature", "dirty_tables", "spills", "misplaced_chairs", "served")


def compare(symbolic: CafeState, actual: CafeState) -> list[dict]:
    out = []
    for f in COMPARED:
        a, b = getattr(symbolic, f), getattr(actual, f)
        if a != b:
            out.append({"field": f, "symbolic": _show(a), "world": _show(b)})
    return out


def _show(v):
    if isinstance(v, frozenset):
        return sorted(v)
    if isinstance(v, tuple):
        return [list(x) if isinstance(x, tuple) else x for x in v]
    return v


class Executor:
    """Validates and executes plans in a world with a memory.

    Args:
        world, memory: the cafe and the robot's memory (already explored).
        runner: the `SkillRunner` (created when not given).
    """

    def __init__(self, world, memory, runner: SkillRunner | None = None):
        self.world = world
        self.memory = memory
        self.runner = runner or SkillRunner(world, memory)
        self.place = "door"

    def domain(self) -> CafeDomain:
        return domain_for(self.world, self.memory)

    def state(self) -> CafeState:
        return world_state(self.world, self.place)

    def validate(self, steps, goals=None, state: CafeState | None = None):
        d = self.domain()
        return validate_plan(d, self.state() if state is None else state, steps, goals, known=d.known - self._unseen(d))

    def _unseen(self, d: CafeDomain) -> set:
        return {n for n in d.known if self.memory.language.find(n) is None}

    def run(self, steps, goals=(), force: bool = False) -> ExecReport:
        """Validate `steps`, execute them if valid (or forced), and check `goals` in the world."""
        goals = list(goals or [])
        d = self.domain()
        parse_goals(d, goals)  # bad goals are bad input
        report = self.validate(steps, goals)
        rep = ExecReport(validation={"valid": report.valid, "errors": report.errors}, goals_total=len(goals))
        start_m = self.world.robot.path_length_m
        if report.valid or force:
            rep.executed = True
            symbolic = self.state()
            known = d.known - self._unseen(d)
            for i, raw in enumerate(steps):
                try:
                    step = parse_step(d, raw, known)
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
                rep.disagreements += [{"step": i, **x} for x in compare(symbolic, self.state())]
                symbolic = self.state() if rep.disagreements and rep.disagreements[-1]["step"] == i else symbolic
        met = check_goals(self.world, goals) if goals else []
        rep.goals = [{**g, "met": bool(m)} for g, m in zip(goals, met)]
        rep.goals_met = int(sum(met))
        rep.path_cm = (self.world.robot.path_length_m - start_m) * 100.0
        return rep


__all__ = ["Executor", "ExecReport", "world_state", "domain_for", "AT_DISTANCE"]
