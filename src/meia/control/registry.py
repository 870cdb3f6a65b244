"""The skill registry: one entry per skill, its symbolic spec and its physical execution together.

A skill is a `meia.domain.Skill` (typed parameters, preconditions, effect, the ``needs``/``does``
text of the prompts) plus ``run(runner, **args) -> SkillResult``, the body that executes it on the
robot through a `SkillRunner`. Everything else is generated from the registry: the validator and
the plan schema (the domain's skill table), the prompts' skill list (`meia.domain.describe`), the
executor's dispatch (`SkillRunner.run`) and the Gymnasium action table (`action_table`).

Adding a skill touches one module::

    from meia.control.registry import register_skill
    from meia.control.skills import SkillResult
    from meia.domain import Param, Skill

    def wave(runner, side):
        runner.robot.set_joints({f"{side}_shoulder_pitch": -1.2})
        return SkillResult("wave", True)

    register_skill(Skill("wave", (Param("side", "choice", ("left", "right")),), "nothing", "waves a hand",
                         requires=lambda s, a: (), effect=lambda s, a: s, establishes=lambda a: frozenset()),
                   wave)

The A* oracle (`meia.domain.oracle`) searches with the domain's own successor rules for the seven
goal predicates; a new skill that changes none of them never appears in its plans.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from meia.domain import SKILLS, Skill, register_skill as register_spec, unregister_skill as unregister_spec
from meia.errors import BadInput

Run = Callable[..., "object"]
_PHYSICAL: dict[str, Run] = {}


@dataclass(frozen=True)
class SkillEntry:
    """A registered skill: its symbolic `spec` and its physical `run(runner, **args)`."""

    spec: Skill
    run: Run

    @property
    def name(self) -> str:
        return self.spec.name


def register_skill(spec: Skill, run: Run, *, replace: bool = False) -> SkillEntry:
    """Register a skill's spec with the domain and its execution with the robot's runner."""
    if not callable(run):
        raise TypeError(f"the execution of skill {spec.name!r} must be callable")
    if spec.name in _PHYSICAL and not replace and _PHYSICAL[spec.name] is not run:
        raise BadInput(f"a skill named {spec.name!r} is already registered")
    register_spec(spec, replace=replace)
    _PHYSICAL[spec.name] = run
    return SkillEntry(spec, run)


def register_physical(name: str, run: Run) -> None:
    """Attach the execution of a skill whose spec the domain already has (the built-ins)."""
    if name not in SKILLS:
        raise BadInput(f"no skill {name!r} in the domain to attach an execution to")
    _PHYSICAL[name] = run


def unregister_skill(name: str) -> None:
    unregister_spec(name)
    _PHYSICAL.pop(name, None)


def entry(name: str) -> SkillEntry:
    _builtins()
    if name not in SKILLS or name not in _PHYSICAL:
        raise BadInput(f"unknown skill {name!r}; skills are {', '.join(s for s in SKILLS if s in _PHYSICAL)}")
    return SkillEntry(SKILLS[name], _PHYSICAL[name])


def _builtins() -> None:
    import meia.control.skills  # noqa: F401,PLC0415 - attaches the built-in executions


def entries() -> list[SkillEntry]:
    """Every skill with both a spec and an execution, the built-ins first."""
    _builtins()
    return [SkillEntry(SKILLS[n], _PHYSICAL[n]) for n in SKILLS if n in _PHYSICAL]


DEFAULT_TEXT = "How can I help you?"


def action_table(tables, stations) -> list[dict]:
    """Every skill call an agent may choose (the Gymnasium action space), generated from the registry:
    one action per value of each parameter (``object``: every station and table; ``table``: every table;
    ``choice``: every choice; ``text``: one greeting), in registration order."""
    out: list[dict] = []
    for e in entries():
        combos: list[dict] = [{}]
        for p in e.spec.params:
            values = {"object": list(stations) + list(tables), "table": list(tables), "choice": list(p.choices),
                      "text": [DEFAULT_TEXT]}.get(p.kind)
            if values is None:
                raise BadInput(f"skill {e.name!r}: parameter kind {p.kind!r} has no action values")
            combos = [{**c, p.name: v} for c in combos for v in values]
        out += [{"skill": e.name, "args": c} for c in combos]
    return out


__all__ = ["SkillEntry", "register_skill", "register_physical", "unregister_skill", "entry", "entries", "action_table"]
