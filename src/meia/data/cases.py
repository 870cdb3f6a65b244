"""Instruction cases (DESIGN section 4): the one model of what a valid case is, and the readers of case files.

A case is one JSON object a line of a ``.jsonl`` file::

    {"id": "s-001", "kind": "short", "instruction": "Could I get a latte here? And it's way too bright.",
     "context": {"guest_table": "table_3"},
     "setup": {"dirty_tables": [], "lights": "on", "ac": {"power": "on", "temperature": 26}},
     "goals": [{"predicate": "served", "item": "coffee", "target": "table_3"}, {"predicate": "lights", "state": "off"}]}

`id`, `kind`, `instruction` and `goals` are required; `context` and every `setup` key are optional. Unknown keys
are rejected at every level; the names and ranges are the domain's (`meia.domain.vocabulary`); table names are
checked against the cafe's tables (``tables=...``, by default the default cafe's ``table_1`` ... ``table_12``);
goals are parsed by the domain (`meia.domain.parse_goal`), and the domain must accept the setup and find the goals
not contradictory (`meia.domain.unreachable_reason`).

    >>> from meia.data.cases import load_case_set
    >>> case = load_case_set("instructions")[0]
    >>> case.id, case.guest_table, [g.predicate for g in case.goals]
    ('s-001', 'table_3', ['served', 'lights'])
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib.resources import as_file, files
from pathlib import Path
from typing import Iterable, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator, model_validator

from meia.domain import CafeDomain, CafeState, Goal, parse_goal, state_from_setup, unreachable_reason
from meia.domain.vocabulary import (
    DEFAULT_AC_POWER, DEFAULT_CURTAINS, DEFAULT_LIGHTS, DEFAULT_TABLES, DEFAULT_TEMPERATURE, ON_OFF, OPEN_CLOSED,
    TEMP_MAX, TEMP_MIN,
)
from meia.errors import BadInput

CASE_KINDS: tuple[str, ...] = ("short", "long")
"""``short``: 2-3 sub-tasks; ``long``: 3-5 (paper section 4.2). Results are reported per kind."""

CASE_SETS: tuple[str, ...] = ("instructions", "heldout")
"""The case files packaged in ``meia/data/cases/`` (see its README.md)."""


@lru_cache(maxsize=16)
def _domain_of(tables: tuple[str, ...]) -> CafeDomain:
    return CafeDomain(tables)


def case_domain(tables: Iterable[str] | None = None) -> CafeDomain:
    """The domain cases are checked against: `tables`, or the default cafe's tables."""
    return _domain_of(tuple(DEFAULT_TABLES if tables is None else tables))


def _domain(info: ValidationInfo) -> CafeDomain:
    return case_domain((info.context or {}).get("tables"))


def _table(name: str, info: ValidationInfo) -> str:
    domain = _domain(info)
    if not domain.is_table(name):
        raise ValueError(f"{name!r} is not a table of this cafe (tables: {domain.tables_text()})")
    return name


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class ACSetup(_Strict):
    """``setup.ac``: the AC's power and set-point when the case starts."""

    power: Literal[ON_OFF] = DEFAULT_AC_POWER
    temperature: int = DEFAULT_TEMPERATURE

    @field_validator("temperature")
    @classmethod
    def _in_range(cls, value: int) -> int:
        if not TEMP_MIN <= value <= TEMP_MAX:
            raise ValueError(f"must be a whole number of degrees in {TEMP_MIN}..{TEMP_MAX}, got {value!r}")
        return value


class Setup(_Strict):
    """``setup``: the messes and device states the case starts from (every key optional)."""

    dirty_tables: list[str] = []
    spills_near: list[str] = []
    garbage_near: list[str] = []
    misplaced_chairs_at: list[str] = []
    lights: Literal[ON_OFF] = DEFAULT_LIGHTS
    curtains: Literal[OPEN_CLOSED] = DEFAULT_CURTAINS
    ac: ACSetup = ACSetup()

    @field_validator("dirty_tables", "spills_near", "garbage_near", "misplaced_chairs_at")
    @classmethod
    def _tables(cls, value: list[str], info: ValidationInfo) -> list[str]:
        for name in value:
            _table(name, info)
        return value

    def to_dict(self) -> dict:
        """The keys the case wrote, as `CafeWorld.set_up` and `meia.domain.state_from_setup` take them."""
        return self.model_dump(exclude_unset=True)


class Context(_Strict):
    """``context``: who speaks. `guest_table` is what "here" and "my table" mean."""

    guest_table: str | None = None

    @field_validator("guest_table")
    @classmethod
    def _known(cls, value: str | None, info: ValidationInfo) -> str | None:
        return None if value is None else _table(value, info)


class CaseGoal(_Strict):
    """One goal (sub-task), parsed by the domain: only its predicate's fields are set."""

    predicate: str
    item: str | None = None
    target: str | None = None
    state: str | None = None
    change: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _by_domain(cls, data, info: ValidationInfo):
        return parse_goal(_domain(info), data).to_dict()

    def to_goal(self) -> Goal:
        return Goal(**self.model_dump(exclude_none=True))

    def to_dict(self) -> dict:
        return self.model_dump(exclude_none=True)


class Case(_Strict):
    """One instruction case; `Case.model_validate(obj, context={"tables": [...]})` or `parse_case`."""

    id: str = Field(min_length=1)
    kind: Literal[CASE_KINDS]
    instruction: str
    context: Context = Context()
    setup: Setup = Setup()
    goals: list[CaseGoal] = Field(min_length=1)

    @field_validator("instruction")
    @classmethod
    def _said(cls, value: str) -> str:
        if not value.strip():
            raise ValueError("must not be empty")
        return value

    @model_validator(mode="after")
    def _consistent(self, info: ValidationInfo) -> "Case":
        state = state_from_setup(_domain(info), self.setup.to_dict())
        reason = unreachable_reason(self.domain_goals(), state)
        if reason:
            raise ValueError(f"goals: {reason}")
        return self

    @property
    def guest_table(self) -> str | None:
        return self.context.guest_table

    def domain_goals(self) -> tuple[Goal, ...]:
        return tuple(g.to_goal() for g in self.goals)

    def goal_dicts(self) -> list[dict]:
        return [g.to_dict() for g in self.goals]

    def initial_state(self, tables: Iterable[str] | None = None) -> CafeState:
        """The domain state of this case's setup (robot at the door, hand empty)."""
        return state_from_setup(case_domain(tables), self.setup.to_dict())

    def to_dict(self) -> dict:
        """The case as written (keys left out stay out), ready for ``json.dumps``."""
        out = self.model_dump(exclude_unset=True)
        out["goals"] = self.goal_dicts()
        return out


# ---------------------------------------------------------------------------- errors as one line
def _where(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _allowed_keys(loc: tuple) -> list[str]:
    model: type[BaseModel] = Case
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        annotation = model.model_fields[part].annotation
        inner = getattr(annotation, "__args__", (annotation,))[0] if part == "goals" else annotation
        if not (isinstance(inner, type) and issubclass(inner, BaseModel)):
            return []
        model = inner
    return list(model.model_fields)


_TYPE_WORDS = {"string_type": "a string", "int_type": "a whole number", "list_type": "a list",
               "model_type": "an object", "dict_type": "an object"}


def error_line(exc: ValidationError) -> str:
    """The first problem of a `ValidationError` as one line a person can act on."""
    errors = exc.errors(include_url=False)
    e = errors[0]
    where, kind, given = _where(e["loc"]), e["type"], e.get("input")
    if kind == "missing":
        text = f"missing key {e['loc'][-1]!r}" + (f" in {_where(e['loc'][:-1])}" if len(e["loc"]) > 1 else "")
    elif kind == "extra_forbidden":
        allowed = _allowed_keys(e["loc"])
        parent = _where(e["loc"][:-1])
        text = (f"unknown key {e['loc'][-1]!r}" + (f" in {parent}" if parent else "")
                + (f" (allowed: {', '.join(allowed)})" if allowed else ""))
    elif kind == "literal_error":
        text = f"{where} must be one of {e['ctx']['expected'].replace(' or ', ', ')}, got {given!r}"
    elif kind in _TYPE_WORDS:
        text = f"{where} must be {_TYPE_WORDS[kind]}, got {given!r}"
    elif kind == "too_short":
        text = f"{where} must not be empty"
    elif kind == "string_too_short":
        text = f"{where} must be a non-empty string"
    elif kind == "value_error":
        msg = str(e["ctx"]["error"])
        text = (f"{where} {msg}" if msg.startswith("must ") else f"{where}: {msg}") if where else msg
    else:
        text = f"{where}: {e['msg']}" if where else e["msg"]
    more = len(errors) - 1
    return " ".join(text.split()) + (f" (and {more} more problem{'s' if more > 1 else ''})" if more else "")


# ---------------------------------------------------------------------------- parsing and reading
def parse_case(data, tables: Iterable[str] | None = None) -> Case:
    """`data` (a decoded JSON object) as a `Case`; `BadInput` with one line naming the first problem."""
    if not isinstance(data, dict):
        raise BadInput(f"a case must be a JSON object, got {type(data).__name__}")
    context = {"tables": tuple(case_domain(tables).tables)}
    try:
        return Case.model_validate(data, context=context)
    except ValidationError as exc:
        raise BadInput(error_line(exc)) from None
    except BadInput as exc:  # raised by the domain outside a field (its message is already one line)
        raise BadInput(" ".join(str(exc).split())) from None


def read_cases(path, tables: Iterable[str] | None = None) -> list[tuple[int, Case | None, str | None]]:
    """(line number, `Case` or None, error or None) for every non-empty line of a ``.jsonl`` file.

    A bad line (not JSON, not a valid case, an id used before) gets its error, ``"line N: ..."``, and the
    rest are still read. A file that cannot be read or decoded as UTF-8, or holds no cases, is `BadInput`.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BadInput(f"cannot read cases file {str(path)!r}: {getattr(exc, 'strerror', None) or exc}") from None
    case_domain(tables)  # bad table names are the caller's error, not a line's
    out: list[tuple[int, Case | None, str | None]] = []
    first_line: dict[str, int] = {}
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            data = json.loads(line)
        except json.JSONDecodeError as exc:
            out.append((n, None, f"line {n}: not valid JSON ({exc.msg} at column {exc.colno})"))
            continue
        try:
            case = parse_case(data, tables)
        except BadInput as exc:
            out.append((n, None, f"line {n}: {exc}"))
            continue
        if case.id in first_line:
            out.append((n, None, f"line {n}: duplicate id {case.id!r} (first used on line {first_line[case.id]})"))
            continue
        first_line[case.id] = n
        out.append((n, case, None))
    if not out:
        raise BadInput(f"cases file {str(path)!r} holds no cases")
    return out


def case_set_path(name: str):
    """The packaged file of case set `name` (a `Traversable`; see `CASE_SETS`)."""
    if name not in CASE_SETS:
        raise BadInput(f"unknown case set {name!r} (packaged sets: {', '.join(CASE_SETS)})")
    return files("meia.data") / "cases" / f"{name}.jsonl"


def load_case_set(name: str, tables: Iterable[str] | None = None) -> list[Case]:
    """Every case of a packaged set (``instructions``, ``heldout``); a bad line is `BadInput` naming it."""
    with as_file(case_set_path(name)) as path:
        rows = read_cases(path, tables)
    for _, _, error in rows:
        if error is not None:
            raise BadInput(f"case set {name!r}: {error}")
    return [case for _, case, _ in rows]


__all__ = ["ACSetup", "CASE_KINDS", "CASE_SETS", "Case", "CaseGoal", "Context", "Setup", "case_domain",
           "case_set_path", "error_line", "load_case_set", "parse_case", "read_cases"]
