"""The language roles of instruction handling: dialogue summary and instruction planning.

A role turns structured inputs into chat messages (from a template in ``prompts/``) and a model's
reply text back into a typed object::

    role = PlanRole(domain)
    messages, images = role.messages(inputs)
    plan = role.parse(reply_text)          # PlanReply, or raises RoleError

`parse` tolerates code fences and prose around the JSON document, checks the shape and the types,
and raises `RoleError` (one line, says what is wrong) for anything else: malformed JSON is a
`RoleError`, never a crash. What the plan *means* (unknown skills, hallucinated objects, missing
steps) is left to the domain validator, whose typed errors are more useful as repair feedback.

`ask(role, model, inputs)` makes the call. The built-in reasoner answers from the structured inputs
rather than from the prose, so a model that says ``accepts_payload = True`` (directly or behind a
`RecordingModel`) also gets ``role=<name>`` and ``payload=role.payload(inputs)``; every other
backend gets only messages, images and the schema (the OpenAI backend rejects unknown options).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from meia.agent.templates import render
from meia.domain import AC_CHANGES, FOOD, PREDICATES, CafeDomain, describe_skills, parse_goals, plan_schema
from meia.errors import BadInput, MeiaError
from meia.models.base import ChatModel, ModelBadResponse, Reply, one_line, parse_json_text

MAX_STEPS = 60
"""A plan reply with more steps is rejected as a parse error (no cafe request needs that many)."""
MAX_GOALS = 20
MAX_FIELD_CHARS = 4000


class RoleError(MeiaError):
    """A reply the role cannot use: not JSON, or JSON of the wrong shape or types."""

    def __init__(self, role: str, message: str):
        super().__init__(one_line(f"{role} reply: {message}", 500))
        self.role = role


@dataclass
class Summary:
    """The dialogue summary: goal dicts (checked against the domain) and what was not understood."""

    goals: list[dict]
    thoughts: str = ""
    unknown: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"goals": self.goals, "thoughts": self.thoughts, "unknown": self.unknown, "requests": self.requests}


@dataclass
class PlanReply:
    """The planner's answer: step dicts (not yet validated), its reasoning, and what it cannot do."""

    steps: list[dict]
    thoughts: str = ""
    cannot: str | None = None

    def to_dict(self) -> dict:
        return {"steps": self.steps, "thoughts": self.thoughts, "cannot": self.cannot}


def _text(value: Any, role: str, what: str) -> str:
    if value is None:
        return ""
    if not isinstance(value, str):
        raise RoleError(role, f"{what} must be a string, got {type(value).__name__}")
    return value[:MAX_FIELD_CHARS]


def _strings(value: Any, role: str, what: str) -> list[str]:
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise RoleError(role, f"{what} must be a list of strings")
    return [v[:MAX_FIELD_CHARS] for v in value[:50]]


def _document(text: Any, role: str) -> Any:
    if not isinstance(text, str):
        raise RoleError(role, f"expected reply text, got {type(text).__name__}")
    if not text.strip():
        raise RoleError(role, "the reply is empty; expected one JSON object")
    try:
        return parse_json_text(text, source=role)
    except ModelBadResponse as exc:
        raise RoleError(role, str(exc).removeprefix(f"{role} reply ")) from None
    except RecursionError:
        raise RoleError(role, "the JSON is nested too deeply") from None
    except ValueError as exc:  # e.g. an integer literal beyond Python's digit limit
        raise RoleError(role, f"unusable JSON: {exc}") from None


def _listing(text: Any, role: str, key: str, limit: int, what: str) -> tuple[dict, list]:
    """A reply holding the list `key`: the reply's object (a bare list is taken as that list) and the list,
    at most `limit` long; `RoleError` saying what is wrong (`what`: what the list should hold)."""
    doc = _document(text, role)
    if isinstance(doc, list):
        doc = {key: doc}
    if not isinstance(doc, dict):
        raise RoleError(role, f"expected an object with '{key}', got {type(doc).__name__}")
    items = doc.get(key)
    if not isinstance(items, list):
        raise RoleError(role, f"'{key}' must be a list of {what}")
    if len(items) > limit:
        raise RoleError(role, f"{len(items)} items in '{key}'; at most {limit} are accepted")
    return doc, items


class Role:
    """Base class: a template name, a schema, and how to fill, call and parse."""

    name = "role"
    template = ""
    what = "answer"

    def __init__(self, domain: CafeDomain):
        self.domain = domain

    def fields(self, inputs: Mapping[str, Any]) -> dict[str, Any]:
        raise NotImplementedError

    def images(self, inputs: Mapping[str, Any]) -> list[Any]:
        return []

    def payload(self, inputs: Mapping[str, Any]) -> dict[str, Any]:
        raise NotImplementedError

    def schema(self) -> dict:
        raise NotImplementedError

    def messages(self, inputs: Mapping[str, Any]) -> tuple[list[dict[str, str]], list[Any]]:
        """The filled prompt messages and the images for the last (user) message."""
        return render(self.template, **self.fields(inputs)), self.images(inputs)

    def repair_messages(self, messages: Sequence[Mapping[str, str]], reply_text: str,
                        problems: Sequence[str]) -> list[dict[str, str]]:
        """The conversation so far plus the rejected answer and a request to fix `problems`."""
        listed = "\n".join(f"- {one_line(p, 600)}" for p in problems[:20]) or "- (no details)"
        return [dict(m) for m in messages] + [{"role": "assistant", "content": reply_text[:20000]}] + render(
            "repair", what=self.what, problems=listed)

    def parse(self, text: str):
        raise NotImplementedError


class SummaryRole(Role):
    """Guest words (+ the guest's table) -> concrete requests as DESIGN goal dicts.

    Inputs: ``dialogue`` (str), ``guest_table`` (str or None).
    """

    name = "summary"
    template = "summary"
    what = "summary of the guest's requests"

    def goal_spec(self) -> str:
        lines = []
        for pred, keys in PREDICATES.items():
            example = {"predicate": pred}
            for key in keys:
                example[key] = {"item": "|".join(FOOD), "target": "table_N", "change": "|".join(AC_CHANGES),
                                "state": "open|closed" if pred == "curtains" else "on|off"}[key]
            lines.append("  " + json.dumps(example))
        return "\n".join(lines)

    def fields(self, inputs):
        return {"goal_spec": self.goal_spec(), "tables": self.domain.tables_text(),
                "guest_table": inputs.get("guest_table") or "an unknown table",
                "dialogue": str(inputs["dialogue"]).replace('"', "'")}

    def payload(self, inputs):
        return {"text": inputs["dialogue"], "guest_table": inputs.get("guest_table"),
                "tables": list(self.domain.tables)}

    def schema(self) -> dict:
        return {"title": "summary", "type": "object",
                "properties": {"thoughts": {"type": "string"},
                               "goals": {"type": "array", "items": {"type": "object"}},
                               "unknown": {"type": "array", "items": {"type": "string"}}},
                "required": ["thoughts", "goals", "unknown"]}

    def parse(self, text: str) -> Summary:
        doc, goals = _listing(text, self.name, "goals", MAX_GOALS, "goal objects")
        try:
            checked = [g.to_dict() for g in parse_goals(self.domain, goals)]
        except BadInput as exc:
            raise RoleError(self.name, f"bad goal: {exc}") from None
        return Summary(checked, _text(doc.get("thoughts"), self.name, "'thoughts'"),
                       _strings(doc.get("unknown"), self.name, "'unknown'"),
                       _strings(doc.get("requests"), self.name, "'requests'"))


class PlanRole(Role):
    """Requests + MEM (object table, labelled floor plan) + skills + feedback -> plan steps.

    Inputs: ``instruction``, ``goals`` (goal dicts), ``status`` (text), ``state`` (a
    ``CafeState.to_dict()``), ``object_table`` (text), ``known`` (names in memory),
    ``floor_plan`` (PNG bytes or None), ``feedback`` (list of strings).
    """

    name = "plan"
    template = "plan"
    what = "plan"

    def fields(self, inputs):
        feedback = inputs.get("feedback") or []
        known = inputs.get("known") or ()
        plan_note = ("the attached image (labelled floor plan of the memory)." if inputs.get("floor_plan")
                     else "not available in this call; use the coordinates of the object table.")
        return {"skills": describe_skills(self.domain), "instruction": str(inputs.get("instruction", "")).replace('"', "'"),
                "requests": json.dumps(inputs["goals"]), "status": inputs.get("status") or "unknown",
                "object_table": inputs.get("object_table") or "(empty: nothing explored)",
                "object_count": len(known), "floor_plan": plan_note,
                "feedback": "\n".join(f"- {one_line(f, 800)}" for f in feedback) or "(none: first attempt)"}

    def images(self, inputs):
        return [inputs["floor_plan"]] if inputs.get("floor_plan") else []

    def payload(self, inputs):
        return {"goals": list(inputs["goals"]), "state": inputs["state"], "known": sorted(inputs.get("known") or ()),
                "tables": list(self.domain.tables), "feedback": list(inputs.get("feedback") or [])}

    def schema(self) -> dict:
        schema = plan_schema(self.domain)
        schema["properties"] = {"thoughts": {"type": "string"}, **schema["properties"],
                                "cannot": {"type": ["string", "null"]}}
        schema["required"] = ["thoughts", "steps", "cannot"]
        return schema

    def parse(self, text: str) -> PlanReply:
        doc, steps = _listing(text, self.name, "steps", MAX_STEPS, '{"skill": ..., "args": {...}} objects')
        for i, step in enumerate(steps):
            if not isinstance(step, dict):
                raise RoleError(self.name, f"step {i} must be an object, got {type(step).__name__}")
            if not isinstance(step.get("skill"), str):
                raise RoleError(self.name, f"step {i} needs a string 'skill'")
            if "args" in step and step["args"] is not None and not isinstance(step["args"], dict):
                raise RoleError(self.name, f"step {i}: 'args' must be an object")
        cannot = doc.get("cannot")
        return PlanReply([dict(s) for s in steps], _text(doc.get("thoughts"), self.name, "'thoughts'"),
                         _text(cannot, self.name, "'cannot'") or None)


def accepts_payload(model: ChatModel) -> bool:
    """Whether `model` (or the model a `RecordingModel` wraps) answers from structured payloads."""
    seen = 0
    while model is not None and seen < 8:
        if getattr(model, "accepts_payload", False):
            return True
        model, seen = getattr(model, "inner", None), seen + 1
    return False


def ask(role: Role, model: ChatModel, inputs: Mapping[str, Any],
        messages: list[dict[str, str]] | None = None, images: list[Any] | None = None) -> tuple[Reply, list, list]:
    """Call `model` for `role`; returns (reply, messages sent, images sent). Raises `ModelError`."""
    if messages is None:
        messages, images = role.messages(inputs)
    extra = {"role": role.name, "payload": role.payload(inputs)} if accepts_payload(model) else {}
    reply = model.chat(messages, images=images or None, schema=role.schema(), **extra)
    return reply, messages, images or []


__all__ = ["MAX_STEPS", "PlanReply", "PlanRole", "Role", "RoleError", "Summary", "SummaryRole", "accepts_payload", "ask"]
