"""The skills of DESIGN section 3 as data: typed parameters, preconditions and effects.

This table is the single source of truth: the oracle searches with `unmet`/`apply`, the validator
classifies failures with the `Cond` objects, and `describe` renders `needs`/`does` for prompts.
A plan step is ``{"skill": name, "args": {...}}``; `parse_step` checks it against a domain
(names, argument values, affordances) and returns a hashable `Step`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from typing import Callable, Iterable, Mapping

from meia.domain.state import FOOD, SOURCE, TEMP_MAX, TEMP_MIN, TOOLS, CafeDomain, CafeState
from meia.errors import BadInput

AC_ACTIONS = ("cooler", "warmer", "on", "off")


@dataclass(frozen=True)
class Cond:
    """A precondition: ``at X``, ``hand_empty``, ``holding X``, ``holding_food``, ``holding_tool``, ``ac_on``."""

    kind: str
    value: str | None = None

    def holds(self, s: CafeState) -> bool:
        k = self.kind
        if k == "at":
            return s.place == self.value
        if k == "hand_empty":
            return s.held is None
        if k == "holding":
            return s.held == self.value
        if k == "holding_food":
            return s.held in FOOD
        if k == "holding_tool":
            return s.held in TOOLS
        if k == "ac_on":
            return s.ac_power == "on"
        raise AssertionError(f"unknown condition kind {k!r}")

    def unmet_text(self, s: CafeState) -> str:
        hand = f"holding {s.held}" if s.held else "hand empty"
        k = self.kind
        if k == "at":
            return f"not at {self.value} (robot is at {s.place})"
        if k == "hand_empty":
            return f"hand not empty ({hand})"
        if k == "holding":
            return f"not holding {self.value} ({hand})"
        if k == "holding_food":
            return f"not holding a food or drink item ({hand})"
        if k == "holding_tool":
            return f"not holding a tool ({hand})"
        return "the AC is off"

    def __str__(self) -> str:
        return self.kind if self.value is None else f"{self.kind} {self.value}"


@dataclass(frozen=True)
class Param:
    """One argument: `kind` is ``object`` (any known name), ``table``, ``choice`` or ``text``."""

    name: str
    kind: str
    choices: tuple[str, ...] = ()
    doc: str = ""


@dataclass(frozen=True)
class Skill:
    name: str
    params: tuple[Param, ...]
    needs: str
    does: str
    requires: Callable[[CafeState, dict], tuple[Cond, ...]]
    effect: Callable[[CafeState, dict], CafeState]
    establishes: Callable[[dict], frozenset[Cond]]


class StepError(BadInput):
    """A step rejected before execution; `type` is an error type of the validator's taxonomy."""

    def __init__(self, type_: str, detail: str):
        super().__init__(detail)
        self.type = type_
        self.detail = detail


@dataclass(frozen=True)
class Step:
    """A checked plan step (hashable); `args` is a sorted tuple of (name, value)."""

    name: str
    args: tuple[tuple[str, str], ...] = ()

    @property
    def skill(self) -> Skill:
        return SKILLS[self.name]

    @property
    def kw(self) -> dict:
        return dict(self.args)

    def to_dict(self) -> dict:
        return {"skill": self.name, "args": dict(self.args)}

    def __str__(self) -> str:
        return f"{self.name}({', '.join(f'{k}={v}' for k, v in self.args)})"


def make_step(name: str, **args: str) -> Step:
    return Step(name, tuple(sorted(args.items())))


# ---- the skill table -------------------------------------------------------------------------

_NONE: frozenset[Cond] = frozenset()
_EMPTY = Cond("hand_empty")
_TARGET_TABLE = Param("target", "table", doc="a table")


def _producer(name: str, item: str, station: str, does: str) -> Skill:
    kind = "holding_tool" if item in TOOLS else "holding_food"
    return Skill(
        name, (), f"at {station}, hand empty", does,
        requires=lambda s, a: (Cond("at", station), _EMPTY),
        effect=lambda s, a: replace(s, held=item),
        establishes=lambda a: frozenset({Cond("holding", item), Cond(kind)}),
    )


def _place(s: CafeState, a: dict) -> CafeState:
    if s.held in FOOD:
        s = s.with_served(s.held, a["target"])
    return replace(s, held=None)


def _put_back_requires(s: CafeState, a: dict) -> tuple[Cond, ...]:
    if s.held in TOOLS:
        return (Cond("holding_tool"), Cond("at", SOURCE[s.held][1]))
    return (Cond("holding_tool"),)


def _ac_effect(s: CafeState, a: dict) -> CafeState:
    action = a["action"]
    if action in ("on", "off"):
        return replace(s, ac_power=action)
    step = -1 if action == "cooler" else 1
    return replace(s, temperature=min(TEMP_MAX, max(TEMP_MIN, s.temperature + step)))


def _at_target(extra: Cond | None = None):
    return lambda s, a: (Cond("at", a["target"]),) + ((extra,) if extra else ())


_SKILL_LIST = (
    Skill("move_to", (Param("target", "object", doc="any known object (a station, a table or an object in memory)"),),
          "target known", "the robot stands next to target",
          requires=lambda s, a: (), effect=lambda s, a: replace(s, place=a["target"]),
          establishes=lambda a: frozenset({Cond("at", a["target"])})),
    _producer("make_coffee", "coffee", "coffee_machine", "operates the machine; holds a coffee"),
    _producer("pour_water", "water", "kettle", "pours; holds a cup of water"),
    _producer("grab_bread", "bread", "bread_cabinet", "holds bread"),
    _producer("grab_milk", "milk", "milk_station", "a glass of milk appears on the bar and is grasped; holds milk"),
    Skill("place", (_TARGET_TABLE,), "at target, holding coffee, water, milk or bread (not a tool)",
          "the item rests on the table, served there; hand empty",
          requires=_at_target(Cond("holding_food")), effect=_place,
          establishes=lambda a: frozenset({_EMPTY})),
    _producer("take_towel", "towel", "towel_rack", "holds the towel"),
    _producer("take_mop", "mop", "mop_station", "holds the mop"),
    Skill("put_back", (), "holding a tool, at its station (towel_rack for the towel, mop_station for the mop)",
          "the tool hangs back at its station; hand empty",
          requires=_put_back_requires, effect=lambda s, a: replace(s, held=None),
          establishes=lambda a: frozenset({_EMPTY})),
    Skill("wipe_table", (_TARGET_TABLE,), "at target, holding the towel", "the table is clean",
          requires=_at_target(Cond("holding", "towel")),
          effect=lambda s, a: replace(s, dirty_tables=s.dirty_tables - {a["target"]}), establishes=lambda a: _NONE),
    Skill("mop_floor", (Param("target", "table", doc="the table the spill is near"),),
          "at target, holding the mop", "the spill near the table is gone",
          requires=_at_target(Cond("holding", "mop")),
          effect=lambda s, a: replace(s, spills=s.spills - {a["target"]}), establishes=lambda a: _NONE),
    Skill("control_ac", (Param("action", "choice", AC_ACTIONS, "button to press"),),
          "at ac_panel; cooler and warmer need the AC on",
          f"on/off switch the AC; cooler/warmer move the set-point 1 degree ({TEMP_MIN}..{TEMP_MAX})",
          requires=lambda s, a: (Cond("at", "ac_panel"),) + ((Cond("ac_on"),) if a["action"] in ("cooler", "warmer") else ()),
          effect=_ac_effect,
          establishes=lambda a: frozenset({Cond("ac_on")}) if a["action"] == "on" else _NONE),
    Skill("control_curtains", (Param("state", "choice", ("open", "closed")),), "at curtains", "curtains move to state",
          requires=lambda s, a: (Cond("at", "curtains"),), effect=lambda s, a: replace(s, curtains=a["state"]),
          establishes=lambda a: _NONE),
    Skill("control_lights", (Param("state", "choice", ("on", "off")),), "at light_switch", "the lights switch to state",
          requires=lambda s, a: (Cond("at", "light_switch"),), effect=lambda s, a: replace(s, lights=a["state"]),
          establishes=lambda a: _NONE),
    Skill("straighten_chair", (_TARGET_TABLE,), "at target, hand empty", "that table's misplaced chairs are put back",
          requires=_at_target(_EMPTY),
          effect=lambda s, a: replace(s, misplaced_chairs=s.misplaced_chairs - {a["target"]}), establishes=lambda a: _NONE),
    Skill("say", (Param("text", "text", doc="what to say"),), "nothing", "shows the text in the robot's speech display",
          requires=lambda s, a: (), effect=lambda s, a: s, establishes=lambda a: _NONE),
)

SKILLS: dict[str, Skill] = {sk.name: sk for sk in _SKILL_LIST}
SKILL_NAMES: tuple[str, ...] = tuple(SKILLS)
"""The built-in skills (DESIGN section 3). Skills registered later are in `SKILLS` / `skill_names()`."""


def register_skill(skill: Skill, *, replace: bool = False) -> Skill:
    """Add `skill` to the domain's table: the validator, the prompts' skill list and the plan schema
    see it from now on. Use `meia.control.registry.register_skill` to give it a physical execution too."""
    if not isinstance(skill, Skill):
        raise TypeError(f"register_skill expects a Skill, got {type(skill).__name__}")
    if skill.name in SKILLS and not replace and SKILLS[skill.name] is not skill:
        raise BadInput(f"a skill named {skill.name!r} is already registered")
    SKILLS[skill.name] = skill
    return skill


def unregister_skill(name: str) -> None:
    """Remove a registered skill (the built-ins cannot be removed)."""
    if name in SKILL_NAMES:
        raise BadInput(f"{name!r} is a built-in skill")
    SKILLS.pop(name, None)


def skill_names() -> tuple[str, ...]:
    """Every registered skill's name, the built-ins first."""
    return tuple(SKILLS)


# ---- checking and running steps ----------------------------------------------------------------

def parse_step(domain: CafeDomain, step, known: Iterable[str] | None = None) -> Step:
    """Check one plan step's shape, skill, arguments and names; raise `StepError` with its type.

    `known` (default: the domain's names) is the set of object names a plan may mention; a name
    outside it is ``unknown_object``; a known name of the wrong kind is ``affordance``.
    """
    known_set = domain.known if known is None else frozenset(known)
    if isinstance(step, Step):
        step = step.to_dict()
    if not isinstance(step, Mapping) or "skill" not in step:
        raise StepError("bad_argument", f"a step must be an object {{'skill': ..., 'args': {{...}}}}, got {step!r}")
    bad_keys = [k for k in step if k not in ("skill", "args")]
    if bad_keys:
        raise StepError("bad_argument", f"unexpected step field {bad_keys[0]!r} (allowed: skill, args)")
    name = step["skill"]
    if not isinstance(name, str) or name not in SKILLS:
        raise StepError("unknown_skill", f"unknown skill {name!r} (skills: {', '.join(SKILLS)})")
    skill = SKILLS[name]
    args = step.get("args") or {}
    if not isinstance(args, Mapping):
        raise StepError("bad_argument", f"{name}: args must be an object, got {args!r}")
    expected = [p.name for p in skill.params]
    for key in args:
        if key not in expected:
            raise StepError("bad_argument", f"{name}: unexpected argument {key!r} (expects: {', '.join(expected) or 'none'})")
    out = {}
    for p in skill.params:
        if p.name not in args:
            raise StepError("bad_argument", f"{name}: missing argument {p.name!r}")
        value = args[p.name]
        if not isinstance(value, str):
            raise StepError("bad_argument", f"{name}: argument {p.name!r} must be a string, got {value!r}")
        if p.kind == "choice" and value not in p.choices:
            raise StepError("bad_argument", f"{name}: {p.name} must be one of {'/'.join(p.choices)}, got {value!r}")
        if p.kind in ("object", "table") and value not in known_set:
            raise StepError("unknown_object", f"{name}: {value!r} is not a known object")
        if p.kind == "table" and not domain.is_table(value):
            kind = domain.kind(value) or "object"
            raise StepError("affordance", f"{name} acts on a table; {value!r} is a {kind}, not a table")
        out[p.name] = value
    return Step(name, tuple(sorted(out.items())))


def unmet(s: CafeState, step: Step) -> list[Cond]:
    """The step's preconditions that do not hold in `s` (empty: it can execute)."""
    return [c for c in step.skill.requires(s, step.kw) if not c.holds(s)]


def apply(s: CafeState, step: Step) -> CafeState:
    """The step's effect on `s`, preconditions not checked."""
    return step.skill.effect(s, step.kw)


def execute(s: CafeState, step: Step) -> tuple[bool, CafeState, list[Cond]]:
    """Run `step`: (ok, next state, unmet preconditions); a failed step leaves the state unchanged."""
    missing = unmet(s, step)
    if missing:
        return False, s, missing
    return True, apply(s, step), []


def establishes(step: Step) -> frozenset[Cond]:
    """Conditions the step makes true whenever it executes (used to detect wrong order)."""
    return step.skill.establishes(step.kw)


def plan_steps(plan) -> list:
    """The list of steps of a plan given as a list, a ``{"steps": [...]}`` reply, or its JSON text."""
    if isinstance(plan, str):
        try:
            plan = json.loads(plan)
        except json.JSONDecodeError as exc:
            raise BadInput(f"plan is not valid JSON: {exc}") from None
    if isinstance(plan, Mapping):
        if "steps" not in plan:
            raise BadInput("a plan reply must have a 'steps' list")
        plan = plan["steps"]
    if not isinstance(plan, (list, tuple)):
        raise BadInput(f"a plan must be a list of steps, got {type(plan).__name__}")
    return list(plan)


def parse_plan(domain: CafeDomain, plan, known: Iterable[str] | None = None) -> list[Step | StepError]:
    """Each step checked by `parse_step`: a `Step`, or the `StepError` that rejects it."""
    known = None if known is None else frozenset(known)
    out: list[Step | StepError] = []
    for raw in plan_steps(plan):
        try:
            out.append(parse_step(domain, raw, known))
        except StepError as err:
            out.append(err)
    return out
