"""The guests' profiles (issue 12): ``meia/data/guest_profiles.json`` read and checked.

The file (``{"version": 1, ...}``) holds

``needs``
    what a guest may ask for: ``id``, ``kind`` (order, temperature, lights, curtains, dirty_table, spill),
    ``goals`` in the domain goal format (DESIGN section 4) with ``"{table}"`` for the guests' table, an optional
    ``setup`` (case setup keys, ``"{table}"`` again) that makes the need real (the lights off before "it's too
    dark", the table dirty before "our table is dirty"), ``phrasings`` ``{"train": [...], "heldout": [...]}``
    and an optional ``vague`` ``{"train": [{"text", "answer"}], "heldout": [...]}``: an unclear first wording
    and the guest's answer when the robot asks what they mean;
``questions``
    about the space: ``id``, ``kind`` (where, free_window_table, how_far, direction), ``target`` (a station
    name or an addable catalogue category; null for free_window_table) and ``phrasings``;
``wishes``
    how a group asks for a kind of table: ``{"window" | "quiet" | "bar": {"train": [...], "heldout": [...]}}``;
``mentions``
    how a guest points out an anomaly (garbage, spill, chair) the robot has not dealt with:
    ``{kind: {"own_table": {train, heldout}, "other_table": {train, heldout}}}``, the latter with ``"{table}"``
    for the table where it is (filled as ``"table 7"``);
``profiles``
    kinds of guests: ``id``, ``description`` and the ids of the needs, questions and wishes they draw from.

Every need has at least 4 train and 2 held-out phrasings (questions and wishes too), train and held-out
phrasings never overlap, and every goal must validate in the domain once ``{table}`` is filled. The held-out
phrasings are written once and never used to tune anything.

    >>> from meia.data.guests import load_profiles
    >>> p = load_profiles()
    >>> p.need("coffee").goals[0]
    {'predicate': 'served', 'item': 'coffee', 'target': '{table}'}
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from importlib.resources import files
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from meia.domain import SETUP_KEYS, parse_goal
from meia.domain.vocabulary import DEFAULT_TABLES, MESS_SETUP_KEYS
from meia.errors import BadInput

PROFILES_FILE = "guest_profiles.json"
PROFILES_VERSION = 1
TABLE_SLOT = "{table}"
SPLITS = ("train", "heldout")
NEED_KINDS = ("order", "temperature", "lights", "curtains", "dirty_table", "spill")
QUESTION_KINDS = ("where", "free_window_table", "how_far", "direction")
WISHES = ("window", "quiet", "bar")
MIN_TRAIN, MIN_HELDOUT = 4, 2


def norm_text(text: str) -> str:
    """Lower case, words only: how phrasings are compared for overlap."""
    return " ".join(re.findall(r"[a-z0-9']+", text.lower()))


def fill_table(obj, table: str):
    """A copy of `obj` (goals, a setup) with every ``"{table}"`` replaced by `table`."""
    if isinstance(obj, str):
        return obj.replace(TABLE_SLOT, table)
    if isinstance(obj, list):
        return [fill_table(v, table) for v in obj]
    if isinstance(obj, dict):
        return {k: fill_table(v, table) for k, v in obj.items()}
    return obj


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Phrasings(_Strict):
    train: list[str] = Field(min_length=MIN_TRAIN)
    heldout: list[str] = Field(min_length=MIN_HELDOUT)

    @field_validator("train", "heldout")
    @classmethod
    def _texts(cls, v: list[str]) -> list[str]:
        for t in v:
            if not t.strip():
                raise ValueError("must hold non-empty phrasings")
        if len({norm_text(t) for t in v}) != len(v):
            raise ValueError("must not repeat a phrasing")
        return v

    @model_validator(mode="after")
    def _disjoint(self):
        both = {norm_text(t) for t in self.train} & {norm_text(t) for t in self.heldout}
        if both:
            raise ValueError(f"train and heldout share the phrasing {sorted(both)[0]!r}")
        return self

    def of(self, split: str) -> list[str]:
        return list(getattr(self, split))


class Clarification(_Strict):
    text: str = Field(min_length=1)
    answer: str = Field(min_length=1)


class Vague(_Strict):
    train: list[Clarification] = Field(min_length=1)
    heldout: list[Clarification] = Field(min_length=1)

    def of(self, split: str) -> list[Clarification]:
        return list(getattr(self, split))


def _check_setup(setup: dict) -> dict:
    for key, value in setup.items():
        if key not in SETUP_KEYS:
            raise ValueError(f"unknown setup key {key!r} (allowed: {', '.join(SETUP_KEYS)})")
        if key in MESS_SETUP_KEYS and value != [TABLE_SLOT]:
            raise ValueError(f"setup {key} must be [\"{TABLE_SLOT}\"] (a guest's own table), got {value!r}")
    from meia.domain import state_from_setup  # noqa: PLC0415
    from meia.domain.state import CafeDomain  # noqa: PLC0415

    try:
        state_from_setup(CafeDomain(DEFAULT_TABLES), fill_table(setup, DEFAULT_TABLES[0]))
    except BadInput as exc:
        raise ValueError(str(exc)) from None
    return setup


class Need(_Strict):
    id: str = Field(min_length=1)
    kind: Literal[NEED_KINDS]
    goals: list[dict] = Field(min_length=1)
    setup: dict = Field(default_factory=dict)
    phrasings: Phrasings
    vague: Vague | None = None

    @field_validator("goals")
    @classmethod
    def _goals(cls, v: list[dict]) -> list[dict]:
        from meia.domain.state import CafeDomain  # noqa: PLC0415

        domain = CafeDomain(DEFAULT_TABLES)
        for g in v:
            try:
                parse_goal(domain, fill_table(g, DEFAULT_TABLES[0]))
            except BadInput as exc:
                raise ValueError(str(exc)) from None
        return v

    @field_validator("setup")
    @classmethod
    def _setup(cls, v: dict) -> dict:
        return _check_setup(v)

    def goals_for(self, table: str) -> list[dict]:
        return fill_table(list(self.goals), table)


class Question(_Strict):
    id: str = Field(min_length=1)
    kind: Literal[QUESTION_KINDS]
    target: str | None
    phrasings: Phrasings

    @model_validator(mode="after")
    def _target(self):
        if (self.kind == "free_window_table") != (self.target is None):
            raise ValueError("target must be null exactly for a free_window_table question")
        return self


ANOMALY_KINDS = ("garbage", "spill", "chair")


class Mention(_Strict):
    """How a guest points out an anomaly: at the group's own table, or at another (``{table}`` in each phrasing)."""

    own_table: Phrasings
    other_table: Phrasings

    @model_validator(mode="after")
    def _slots(self):
        for split in SPLITS:
            for t in self.own_table.of(split):
                if TABLE_SLOT in t:
                    raise ValueError(f"own_table phrasing {t!r} must not name a table")
            for t in self.other_table.of(split):
                if TABLE_SLOT not in t:
                    raise ValueError(f"other_table phrasing {t!r} must say which table ({TABLE_SLOT})")
        return self


class Profile(_Strict):
    id: str = Field(min_length=1)
    description: str = ""
    needs: list[str] = Field(min_length=1)
    questions: list[str] = Field(min_length=1)
    wishes: list[Literal[WISHES]] = Field(default_factory=list)


class Profiles(_Strict):
    """The whole file: needs, questions, wishes and profiles, cross-checked."""

    version: Literal[PROFILES_VERSION]
    notes: str = ""
    needs: list[Need] = Field(min_length=1)
    questions: list[Question] = Field(min_length=1)
    wishes: dict[Literal[WISHES], Phrasings]
    mentions: dict[Literal[ANOMALY_KINDS], Mention]
    profiles: list[Profile] = Field(min_length=1)

    @model_validator(mode="after")
    def _references(self):
        for what, items in (("need", self.needs), ("question", self.questions), ("profile", self.profiles)):
            ids = [i.id for i in items]
            dup = sorted({i for i in ids if ids.count(i) > 1})
            if dup:
                raise ValueError(f"{what} id {dup[0]!r} is used twice")
        needs, questions = {n.id for n in self.needs}, {q.id for q in self.questions}
        for p in self.profiles:
            for n in p.needs:
                if n not in needs:
                    raise ValueError(f"profile {p.id!r} names an unknown need {n!r}")
            for q in p.questions:
                if q not in questions:
                    raise ValueError(f"profile {p.id!r} names an unknown question {q!r}")
            for w in p.wishes:
                if w not in self.wishes:
                    raise ValueError(f"profile {p.id!r} names a wish {w!r} with no phrasings")
        missing = [k for k in ANOMALY_KINDS if k not in self.mentions]
        if missing:
            raise ValueError(f"mentions has no phrasings for the anomaly {missing[0]!r}")
        train = {norm_text(t) for t in self.all_phrasings("train")}
        clash = train & {norm_text(t) for t in self.all_phrasings("heldout")}
        if clash:
            raise ValueError(f"the phrasing {sorted(clash)[0]!r} is both train and heldout")
        return self

    # lookups
    def need(self, need_id: str) -> Need:
        return _find(self.needs, need_id, "need")

    def question(self, question_id: str) -> Question:
        return _find(self.questions, question_id, "question")

    def profile(self, profile_id: str) -> Profile:
        return _find(self.profiles, profile_id, "profile")

    def all_phrasings(self, split: str) -> list[str]:
        """Every phrasing of `split`: needs (with the vague texts and answers), questions, wishes."""
        if split not in SPLITS:
            raise BadInput(f"unknown split {split!r}: use train or heldout")
        out = []
        for n in self.needs:
            out += n.phrasings.of(split)
            if n.vague is not None:
                for c in n.vague.of(split):
                    out += [c.text, c.answer]
        for q in self.questions:
            out += q.phrasings.of(split)
        for w in self.wishes.values():
            out += w.of(split)
        for m in self.mentions.values():
            out += m.own_table.of(split) + m.other_table.of(split)
        return out


def _find(items, key: str, what: str):
    for i in items:
        if i.id == key:
            return i
    raise BadInput(f"unknown {what} {key!r} (known: {', '.join(i.id for i in items)})")


def _error_line(exc: ValidationError) -> str:
    errors = exc.errors(include_url=False)
    e = errors[0]
    where = ".".join(str(p) for p in e["loc"])
    msg = e["msg"].removeprefix("Value error, ")
    if e["type"] == "missing":
        msg = "missing"
    elif e["type"] == "extra_forbidden":
        msg = "unknown key"
    more = len(errors) - 1
    text = f"{where}: {msg}" if where else msg
    return " ".join(text.split()) + (f" (and {more} more problem{'s' if more > 1 else ''})" if more else "")


def parse_profiles(data, source: str = PROFILES_FILE) -> Profiles:
    """`data` (decoded JSON) as `Profiles`; `BadInput` with one line naming the first problem."""
    if not isinstance(data, dict):
        raise BadInput(f"guest profiles {source}: expected a JSON object, got {type(data).__name__}")
    if data.get("version") != PROFILES_VERSION:
        raise BadInput(f"guest profiles {source}: version {data.get('version')!r}, this code reads {PROFILES_VERSION}")
    try:
        return Profiles.model_validate(data)
    except ValidationError as exc:
        raise BadInput(f"guest profiles {source}: {_error_line(exc)}") from None


@lru_cache(maxsize=1)
def _packaged() -> Profiles:
    text = (files("meia.data") / PROFILES_FILE).read_text(encoding="utf-8")
    return parse_profiles(json.loads(text), f"meia/data/{PROFILES_FILE}")


def load_profiles(path=None) -> Profiles:
    """The guest profiles: the packaged file, or the file at `path`.

    Raises:
        BadInput: the file is missing or unreadable, not JSON, or not a valid profiles file (one line).
    """
    if path is None:
        return _packaged()
    from meia.common.inputs import load_json  # noqa: PLC0415 - the one checked path for input files

    return parse_profiles(load_json(path, "guest profiles"), repr(str(path)))


__all__ = ["ANOMALY_KINDS", "Clarification", "Mention", "NEED_KINDS", "Need", "PROFILES_FILE", "Phrasings", "Profile", "Profiles", "QUESTION_KINDS",
           "Question", "SPLITS", "TABLE_SLOT", "Vague", "WISHES", "fill_table", "load_profiles", "norm_text",
           "parse_profiles"]
