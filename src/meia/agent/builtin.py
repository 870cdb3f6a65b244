"""`BuiltinModel`: the offline, deterministic reasoner behind the model string ``builtin``.

It is a `ChatModel`, so the agent calls it exactly as it calls an LLM, but it is not one and is
always reported as ``builtin``. It ignores the prompt prose and answers from the structured inputs
each role sends with ``role=<name>`` and ``payload={...}`` (see `meia.agent.roles.ask`):

* ``summary``: `meia.agent.nlu.understand` (lexicon plus MiniLM sentence embeddings) maps the guest's
  words to DESIGN goal dicts; what it cannot map is returned under ``unknown``.
* ``ac_panel``, ``seating``, ``spatial``: registered by `meia.agent.ac_panel`, `meia.agent.seating` and
  `meia.agent.spatial` (imported on first use, see `ROLE_MODULES`): the AC panel read from pixels, a table
  chosen from MEM geometry and the guests seen, a question about the space answered from MEM geometry.
* ``plan``: the symbolic domain's oracle (`meia.domain.oracle_plan`, optimal A*) plans from the
  current state to the goals, grounded in MEM: only names in the memory (``payload["known"]``) are
  known. A goal or a step that needs an object the robot has not seen is not guessed: the reply
  has no steps and says why under ``cannot``; so do contradictory or unreachable goals.

The reply text is the JSON document the role's parser reads; usage is 0 tokens; ``model`` is
"builtin". More roles can be added with `BuiltinModel.register_role`.
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from typing import Any, Callable, Mapping, Sequence

from meia.domain import FOOD, HELD_ITEMS, CafeDomain, CafeState, oracle_plan, parse_goals, state_from_setup
from meia.errors import BadInput
from meia.models.base import ChatModel, Message, ModelError, Reply, check_messages, empty_usage

KNOWN_OPTIONS = ("temperature", "top_p", "max_tokens", "max_completion_tokens", "seed", "stop",
                 "frequency_penalty", "presence_penalty", "timeout")
"""Generation options an LLM would take; the builtin accepts and ignores them (it is deterministic)."""

Handler = Callable[[Mapping[str, Any]], dict]

ROLE_MODULES = {"ac_panel": "meia.agent.ac_panel", "seating": "meia.agent.seating", "spatial": "meia.agent.spatial"}
"""Roles whose built-in handlers live in their own module, registered there on import (`register_role`);
`BuiltinModel.chat` imports the module on first use, so the role answers however the caller built its messages."""


def state_from_dict(domain: CafeDomain, d: Mapping[str, Any]) -> CafeState:
    """Rebuild a `CafeState` from its ``to_dict()`` form (the plan role's payload)."""
    if not isinstance(d, Mapping):
        raise BadInput(f"state must be an object, got {type(d).__name__}")
    initial = d.get("ac_initial") or d.get("ac") or {}
    setup = {
        "dirty_tables": list(d.get("dirty_tables", [])), "spills_near": list(d.get("spills_near", [])),
        "misplaced_chairs_at": list(d.get("misplaced_chairs_at", [])),
        "lights": d.get("lights", "on"), "curtains": d.get("curtains", "open"),
        "ac": {k: initial[k] for k in ("power", "temperature") if k in initial},
    }
    place = d.get("place", "door")
    s = state_from_setup(domain, setup, at=place if isinstance(place, str) and domain.kind(place) else "door")
    ac = d.get("ac") or {}
    held = d.get("held")
    if held is not None and held not in HELD_ITEMS:
        raise BadInput(f"state.held must be one of {', '.join(HELD_ITEMS)} or null, got {held!r}")
    served = []
    for entry in d.get("served", []):
        item, target, count = entry.get("item"), entry.get("target"), entry.get("count", 1)
        if item not in FOOD or not domain.is_table(target) or not isinstance(count, int) or count < 1:
            raise BadInput(f"bad served entry {entry!r} in state")
        served.append((item, target, count))
    return replace(s, held=held, ac_power=ac.get("power", s.ac_power), temperature=ac.get("temperature", s.temperature),
                   served=tuple(sorted(served)))


def _names_in(step: Mapping[str, Any]) -> list[str]:
    args = step.get("args") or {}
    return [v for k, v in args.items() if k == "target"]


def plan_from_payload(payload: Mapping[str, Any]) -> dict:
    """The plan reply for `payload` (see `meia.agent.roles.PlanRole.payload`)."""
    known = set(payload.get("known") or ())
    tables = [t for t in payload.get("tables") or () if isinstance(t, str)]
    if not tables:
        raise BadInput("plan payload needs the cafe's tables")
    domain = CafeDomain(tables, objects=known)
    goals = parse_goals(domain, payload.get("goals") or [])
    if not goals:
        return {"thoughts": "No requests: nothing to do.", "steps": [], "cannot": None}
    unseen = sorted({g.target for g in goals if g.target is not None and g.target not in known})
    if unseen:
        return {"thoughts": "Some requests name places the robot has not seen.", "steps": [],
                "cannot": f"not in memory (never seen while exploring): {', '.join(unseen)}"}
    state = state_from_dict(domain, payload.get("state") or {})
    try:
        steps = oracle_plan(domain, state, goals)
    except BadInput as exc:
        return {"thoughts": "The symbolic domain finds no plan for these requests.", "steps": [], "cannot": str(exc)}
    missing = sorted({n for step in steps for n in _names_in(step) if n not in known})
    if missing:
        return {"thoughts": "A shortest plan needs objects the robot has not seen.", "steps": [],
                "cannot": f"the plan needs {', '.join(missing)}, not in memory (never seen while exploring)"}
    reasons = [f"{g} is open" for g in goals]
    thoughts = (f"From the current state (at {state.place}, {'holding ' + state.held if state.held else 'hand empty'}): "
                + "; ".join(reasons) + f". Shortest plan by A* over the symbolic domain: {len(steps)} steps,"
                " every target checked against the memory.")
    feedback = payload.get("feedback") or []
    if feedback:
        thoughts += f" Re-planned from the current state after {len(feedback)} feedback item(s)."
    return {"thoughts": thoughts, "steps": steps, "cannot": None}


def summary_from_payload(payload: Mapping[str, Any]) -> dict:
    """The summary reply for `payload` (see `meia.agent.roles.SummaryRole.payload`)."""
    from meia.agent.nlu import understand  # noqa: PLC0415 - loads the sentence model on first use

    text = payload.get("text")
    if not isinstance(text, str):
        raise BadInput("summary payload needs the guest's words as 'text'")
    guest_table = payload.get("guest_table")
    context = {"guest_table": guest_table} if guest_table else None
    tables = payload.get("tables") or None
    u = understand(text, context=context, tables=tables)
    goals = list(u.goals)
    thoughts = f"Understood {len(goals)} request(s)"
    if u.requests:
        thoughts += ": " + "; ".join(str(r) for r in u.requests)
    if u.unknown:
        thoughts += f". Not understood: {'; '.join(str(x) for x in u.unknown)}"
    return {"thoughts": thoughts + ".", "goals": goals, "unknown": [str(x) for x in u.unknown],
            "requests": [str(r) for r in u.requests]}


class BuiltinModel(ChatModel):
    """The offline reasoner as a `ChatModel` (``name == "builtin"``); see the module docstring."""

    name = "builtin"
    accepts_payload = True
    handlers: dict[str, Handler] = {"summary": summary_from_payload, "plan": plan_from_payload}

    def __init__(self, **kwargs: Any):
        if kwargs:
            raise BadInput(f"the builtin model takes no settings, got {', '.join(sorted(kwargs))} "
                           "(base_url, api keys and time-outs are for openai:<model>)")

    @classmethod
    def register_role(cls, role: str, handler: Handler) -> None:
        """Answer `role` with ``handler(payload) -> reply dict`` (serialised as the reply JSON)."""
        cls.handlers = {**cls.handlers, role: handler}

    def chat(self, messages: Sequence[Message], images: Sequence[Any] | None = None,
             schema: Mapping[str, Any] | None = None, *, role: str | None = None,
             payload: Mapping[str, Any] | None = None, **opts: Any) -> Reply:
        unknown = sorted(set(opts) - set(KNOWN_OPTIONS))
        if unknown:
            raise BadInput(f"unknown option(s) {', '.join(unknown)} for builtin")
        check_messages(messages, images)
        if role in ROLE_MODULES and role not in self.handlers:
            import importlib  # noqa: PLC0415

            importlib.import_module(ROLE_MODULES[role])
        if role not in self.handlers or not isinstance(payload, Mapping):
            raise ModelError(f"the builtin reasoner answers only MEIA roles ({', '.join(sorted(self.handlers))}) "
                             f"from their structured payload; got role={role!r}"
                             + ("" if isinstance(payload, Mapping) else " without a payload"))
        started = time.perf_counter()
        try:
            answer = self.handlers[role](payload)
        except BadInput as exc:
            raise ModelError(f"builtin {role}: bad payload: {exc}") from None
        return Reply(text=json.dumps(answer), model=self.name, usage=empty_usage(),
                     latency_s=time.perf_counter() - started, finish_reason="stop", attempts=1)

    def __repr__(self) -> str:
        return "BuiltinModel(name='builtin', offline, deterministic)"


__all__ = ["BuiltinModel", "plan_from_payload", "state_from_dict", "summary_from_payload"]
