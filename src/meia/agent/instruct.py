"""`InstructionAgent`: one guest instruction from words to a checked, executed plan.

    agent = InstructionAgent(make_model("builtin"), world.robot_io(), memory)
    result = agent.handle("Could I get a latte here? It's way too bright.", "table_3")

The loop (paper: summary by a fast LLM, decomposition and planning by a strong LLM, grounded in MEM):

1. summary role: guest words + table -> goal dicts (checked by `meia.domain.parse_goals`);
2. plan role: goals + MEM (object table, labelled floor plan) + skills + current state + feedback
   -> steps;
3. domain validation from the current state with the memory's names as the known names; an
   unparsable reply, an invalid plan, or a valid plan that misses goals gets ONE repair call with the
   problems sent back; a reply still unparsable or invalid is reported and never executed;
4. execution with `Executor` (which validates again before anything moves); on a failed step or
   goals the robot does not see met after re-perceiving (the table it served, the panel it pressed,
   the place it cleaned), the agent re-plans from the state it perceives with the failure as
   feedback, at most ``max_replans`` times.

The agent decides only from what the robot perceives (`meia.control.belief`) and what the guest
said; it never reads the simulator. Grading a result against the goals written in a case is the
evaluation layer's business (`meia.eval.cases`).

Every model call goes through a `Transcript` (``role`` = "summary" or "plan"). The result dict:
``{instruction, guest_table, model, summary_model, goals, unknown, summary_attempts, plan, attempts,
steps, goals_believed, believed_success, error, calls}`` (``attempts``: one entry per planning call,
with its plan, parse error, validator errors, and what ran; ``goals``: the understood goals;
``believed_met``: one flag per understood goal, as the robot sees it after its last look; ``dialogue``:
the conversation's turns, when the summary read a conversation, see `meia.agent.dialogue`).
Every string in it is passed through secret redaction.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any, Sequence

from meia.agent.roles import PlanRole, RoleError, SummaryRole, accepts_payload, ask
from meia.control.executor import Executor
from meia.domain import CafeDomain, CafeState, classify_goal_failures, validate_plan
from meia.errors import BadInput
from meia.models.base import ChatModel, ModelError, one_line, redact_obj
from meia.models.transcript import Transcript

MAX_ERRORS_SHOWN = 12


def floor_plan_png(memory) -> bytes | None:
    """The memory's labelled floor plan (object ids and names drawn on it) as PNG bytes."""
    image = memory.image
    if getattr(image, "color", None) is None:
        return None
    fd, path = tempfile.mkstemp(suffix=".png", prefix="meia-plan-")
    os.close(fd)
    try:
        image.save_labeled_floor_plan(path, memory.landmarks())
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.unlink(path)


def status_text(s: CafeState) -> str:
    """The current state as the planner reads it."""
    hand = f"holding {s.held}" if s.held else "hand empty"
    served = ", ".join(f"{n} x {it} on {tb}" for it, tb, n in s.served) or "nothing"
    return "\n".join([
        f"- robot: at {s.place}, {hand}",
        f"- lights {s.lights}; curtains {s.curtains}; AC {s.ac_power} at {s.temperature} degrees "
        f"(it was {s.ac_initial[0]} at {s.ac_initial[1]} when the guest spoke)",
        f"- dirty tables: {', '.join(sorted(s.dirty_tables)) or 'none'}; spills near: "
        f"{', '.join(sorted(s.spills)) or 'none'}; misplaced chairs at: {', '.join(sorted(s.misplaced_chairs)) or 'none'}",
        f"- already served: {served}",
    ])


CLEANING_GOALS = {"table_clean": "dirty_tables", "floor_clean": "spills", "chairs_straight": "misplaced_chairs"}
CLEANING_SKILLS = {"wipe_table": "dirty_tables", "mop_floor": "spills", "straighten_chair": "misplaced_chairs"}
DEVICE_GOALS = {"lights": ("lights", {"on": "off", "off": "on"}), "curtains": ("curtains", {"open": "closed", "closed": "open"})}


def belief_state(perceived, goals, done=()) -> CafeState:
    """What the robot believes when it plans: what it perceives (`meia.control.belief`), plus what the
    guest reported (the tables of the cleaning goals), less what it has cleaned since (`done`: executed
    ``(skill, target)`` pairs). A device it has not perceived is taken to need the change the guest
    asked for, so the plan goes to it (and the skill reads the device there)."""
    from dataclasses import replace

    s = perceived.state
    believed = {f: set(getattr(s, f)) for f in CLEANING_GOALS.values()}
    for g in goals:
        if g.get("predicate") in CLEANING_GOALS:
            believed[CLEANING_GOALS[g["predicate"]]].add(g["target"])
    for skill, target in done:
        if skill in CLEANING_SKILLS:
            believed[CLEANING_SKILLS[skill]].discard(target)
    fill = {k: frozenset(v) for k, v in believed.items()}
    for g in goals:
        pred = g.get("predicate")
        if pred in DEVICE_GOALS and pred in perceived.unknown:
            field, opposite = DEVICE_GOALS[pred]
            fill[field] = opposite[g["state"]]
        elif pred == "ac" and "ac" in perceived.unknown and g["change"] in ("on", "off"):
            fill["ac_power"] = "off" if g["change"] == "on" else "on"
    return replace(s, **fill)


def plan_problems(domain: CafeDomain, state: CafeState, steps, goals, known) -> tuple[list[str], list[str], list[dict]]:
    """The gate between a model's plan and the robot: (blocking problems, goal shortfalls, validator errors).

    Blocking: the plan does not execute symbolically from `state` with only the `known` names (unknown
    skill or object, bad argument, missing step, wrong order); such a plan is never executed.
    Shortfalls: every step executes but some goals stay unmet (the plan is safe; it gets one repair).
    """
    report = validate_plan(domain, state, steps, goals, known=known)
    if not report.valid:
        blocking = [e for e in report.errors if e["type"] != "redundant_step"] or report.errors
        return [f"step {e['step']}: {e['type']}: {e['detail']}" for e in blocking], [], report.errors
    shortfall = [f"goal {f['goal']} not met: {f['detail']}"
                 for f in classify_goal_failures(domain, state, steps, goals, known=known)]
    return [], shortfall, report.errors


def _cut(errors: Sequence[dict]) -> list[dict]:
    return [{**e, "detail": one_line(str(e.get("detail", "")), 300)} for e in errors[:MAX_ERRORS_SHOWN]]


class InstructionAgent:
    """Summary -> plan -> validate (one repair) -> execute -> bounded re-planning; see the module doc.

    Args:
        model: the `ChatModel` of the plan role (and of the summary role unless `summary_model`).
        robot, memory: the robot (`RobotIO`) and its explored `MultimodalMemory`.
        transcript: records every call (an in-memory one is made when None).
        max_replans: re-planning rounds after an execution failure.
        summary_model: a separate (e.g. faster) model for the dialogue summary.
        executor: the `Executor` to use (one is built on `robot` and `memory` when None).
        send_floor_plan: attach the labelled floor plan image to planning calls (of models that read
            prompts; the payload-driven builtin gets none).
    """

    def __init__(self, model: ChatModel, robot, memory, transcript: Transcript | None = None, max_replans: int = 2,
                 *, summary_model: ChatModel | None = None, executor: Executor | None = None,
                 send_floor_plan: bool = True):
        if not isinstance(max_replans, int) or isinstance(max_replans, bool) or max_replans < 0:
            raise BadInput(f"max_replans must be an integer >= 0, got {max_replans!r}")
        self.robot = robot
        self.memory = memory
        self.transcript = transcript if transcript is not None else Transcript()
        self.model = model
        self.summary_model = summary_model or model
        self.planner = self.transcript.wrap(model, role="plan")
        self.summariser = self.transcript.wrap(self.summary_model, role="summary")
        if executor is None:
            from meia.agent.ac_panel import ACPanelGuide  # noqa: PLC0415
            from meia.control.skills import SkillRunner  # noqa: PLC0415

            # the AC-panel control guidance (the paper's VQA role) is asked of the same model, from the panel image
            self.panel_guide = ACPanelGuide(self.transcript.wrap(model, role="ac_panel"))
            executor = Executor(robot, memory, runner=SkillRunner(robot, memory, ac_guide=self.panel_guide))
        self.executor = executor
        self.max_replans = max_replans
        self.send_floor_plan = send_floor_plan
        self._png: bytes | None = None
        self._png_key: tuple | None = None

    # ------------------------------------------------------------------ public
    def handle(self, instruction: str, guest_table: str | None = None, *, conversation=None, clarify=None,
               goals=None) -> dict:
        """Understand, plan, check and carry out `instruction` said by the guest at `guest_table`.

        `conversation`: the whole exchange as turns ``[{"speaker", "text"}]`` (`meia.agent.dialogue`); the
        summary then reads all of it (`instruction` is still what the planner is shown). `clarify`:
        ``clarify(summary, turns) -> turns | None``, called when the summary has unknown items or no goals;
        a longer conversation it returns is summarised again (``dialogue.Clarifier`` asks one question).
        `goals`: requests the robot set itself (e.g. a mess it saw): no summary call, `instruction` says why.
        """
        if not isinstance(instruction, str) or not instruction.strip():
            raise BadInput("the instruction is empty: say what the guest wants")
        if conversation is None and clarify is not None:
            conversation = [{"speaker": "guest", "text": instruction}]
        domain = self.executor.domain()
        if guest_table is not None:
            domain.require_table(guest_table, "guest table")
        self.executor.note_request()
        calls_before = len(self.transcript)
        result: dict[str, Any] = {
            "instruction": instruction, "guest_table": guest_table, "model": self.model.name,
            "summary_model": self.summary_model.name, "goals": [], "unknown": [], "summary_attempts": [], "plan": [],
            "attempts": [],
            "steps": [], "believed_met": [], "goals_believed": 0, "believed_success": False, "error": None,
        }
        if conversation is not None:
            result["dialogue"] = [dict(t) for t in conversation]
        try:
            self._run(instruction, guest_table, domain, result, clarify, goals)
        except ModelError as exc:
            result["error"] = f"{exc.__class__.__name__}: {exc}"
        entries = self.transcript.entries[calls_before:]
        result["calls"] = {"count": len(entries), "errors": sum(e["error"] is not None for e in entries),
                           "total_tokens": sum(int(e["usage"].get("total_tokens", 0)) for e in entries)}
        secrets = [*self.model.secrets(), *self.summary_model.secrets()]
        return redact_obj(result, extra=secrets)

    def _floor_plan(self) -> bytes | None:
        """The labelled floor plan for the planner, re-drawn only after the memory changed.

        Not drawn for a payload-driven planner (the builtin reasoner never looks at images)."""
        if not self.send_floor_plan or accepts_payload(self.planner):
            return None
        key = (len(self.memory.update_ms), len(self.memory.language))
        if self._png_key != key:
            self._png, self._png_key = floor_plan_png(self.memory), key
        return self._png

    # ------------------------------------------------------------------ stages
    def _summarise(self, instruction: str, guest_table: str | None, domain: CafeDomain, result: dict, clarify):
        """The summary role over the words (or the whole conversation), with one clarifying exchange."""
        if "dialogue" not in result:
            return self._call_with_repair(SummaryRole(domain), self.summariser,
                                          {"dialogue": instruction, "guest_table": guest_table}, result, None)
        from meia.agent.dialogue import ConversationSummaryRole, needs_clarifying  # noqa: PLC0415

        role = ConversationSummaryRole(domain)
        summary, problem = self._call_with_repair(role, self.summariser, {"turns": result["dialogue"],
                                                                          "guest_table": guest_table}, result, None)
        if clarify is not None and summary is not None and needs_clarifying(summary):
            longer = clarify(summary, list(result["dialogue"]))
            if longer and len(longer) > len(result["dialogue"]):
                result["dialogue"] = [dict(t) for t in longer]
                summary, problem = self._call_with_repair(role, self.summariser, {"turns": result["dialogue"],
                                                                                  "guest_table": guest_table}, result, None)
        return summary, problem

    def _run(self, instruction: str, guest_table: str | None, domain: CafeDomain, result: dict, clarify=None,
             goals=None) -> None:
        if goals is not None:
            from meia.agent.roles import Summary  # noqa: PLC0415
            from meia.domain import parse_goals  # noqa: PLC0415

            summary, problem = Summary([g.to_dict() for g in parse_goals(domain, goals)], "set by the robot"), None
        else:
            summary, problem = self._summarise(instruction, guest_table, domain, result, clarify)
        if summary is None:
            result["error"] = f"the summary could not be used after one repair: {problem}"
            return
        result["goals"], result["unknown"] = summary.goals, summary.unknown
        if not summary.goals:
            extra = f" (not understood: {'; '.join(summary.unknown)})" if summary.unknown else ""
            result["error"] = "no request the robot can carry out was understood" + extra
            return
        feedback: list[str] = []
        for round_ in range(self.max_replans + 1):
            steps, problem = self._plan(summary.goals, instruction, feedback, result, round_)
            if steps is None:
                result["error"] = problem
                return
            result["plan"] = steps
            rep = self.executor.run(steps, summary.goals, state=self._belief(summary.goals, result))
            attempt = result["attempts"][-1]
            attempt.update(executed=rep.executed, steps=rep.steps, goals_believed=rep.goals_believed)
            result["believed_met"] = [g["believed_met"] for g in rep.goals]
            result["goals_believed"] = rep.goals_believed
            result["steps"] += [{"skill": s["skill"], "args": dict(steps[i].get("args") or {}) if i < len(steps) else {},
                                 "ok": s["ok"], "reason": s["reason"], "attempt": attempt["attempt"]}
                                for i, s in enumerate(rep.steps)]
            if not rep.executed:
                result["error"] = "the executor refused the plan: " + "; ".join(
                    f"step {e['step']}: {e['type']}" for e in rep.validation["errors"][:5])
                return
            if rep.believed_success:
                result["believed_success"] = True
                return
            failure = self._failure(rep, steps)
            feedback.append(f"attempt {attempt['attempt']}: {failure}")
            if round_ == self.max_replans:
                result["error"] = f"execution failed after {self.max_replans} re-plan(s): {failure}"

    def _belief(self, goals, result) -> CafeState:
        done = [(s["skill"], (s.get("args") or {}).get("target")) for s in result.get("steps", []) if s.get("ok")]
        return belief_state(self.executor.perceived(), goals, done)

    def _plan(self, goals: list[dict], instruction: str, feedback: list[str], result: dict, round_: int):
        """One planning call (+ one repair): (validated steps, None) or (None, why not)."""
        domain = self.executor.domain()
        state = self._belief(goals, result)
        remembered = {e.name for e in self.memory.language.entries()}
        known = sorted(n for n in domain.known if n in remembered)
        inputs = {"instruction": instruction, "goals": goals, "status": status_text(state), "state": state.to_dict(),
                  "object_table": self.memory.object_table(), "known": known, "feedback": list(feedback),
                  "floor_plan": self._floor_plan()}

        def check(reply) -> tuple[list[str], list[str], list[dict]]:
            if reply.cannot and not reply.steps:
                return [], [], []
            return plan_problems(domain, state, reply.steps, goals, known)

        plan, problem = self._call_with_repair(PlanRole(domain), self.planner, inputs, result, check,
                                               kind="plan" if round_ == 0 else "replan")
        if plan is None:
            return None, f"the plan was rejected after one repair round and not executed: {problem}"
        if plan.cannot and not plan.steps:
            return None, f"the planner cannot carry out the requests: {plan.cannot}"
        return plan.steps, None

    def _call_with_repair(self, role, model, inputs, result, check=None, kind: str | None = None):
        """Ask, parse and check; on a problem ask once more, sending it back. Returns (object, None) or
        (None, problem). A plan whose steps all execute but that misses goals is repaired once and then
        accepted; an unparsable or invalid reply after the repair is rejected."""
        messages, images = role.messages(inputs)
        is_plan = role.name == "plan"
        reply_text, problems, accepted = "", [], None
        for call in range(2):
            if call == 1:
                messages = role.repair_messages(messages, reply_text, problems)
                if is_plan:
                    inputs = {**inputs, "feedback": [*inputs["feedback"], *problems]}
            bucket = result["attempts"] if is_plan else result["summary_attempts"]
            attempt = {"attempt": len(bucket) + 1, "role": role.name,
                       "kind": (kind or role.name) + ("-repair" if call else ""),
                       "parse_error": None, "valid": False, "problems": []}
            if is_plan:
                attempt.update(plan=None, errors=[], executed=False)
            bucket.append(attempt)
            reply, _, _ = ask(role, model, inputs, messages, images)
            reply_text = reply.text
            try:
                parsed = role.parse(reply_text)
            except RoleError as exc:
                problems = [str(exc)]
                attempt["parse_error"] = str(exc)
                continue
            blocking, shortfall, errors = check(parsed) if check is not None else ([], [], [])
            problems = blocking + shortfall
            attempt.update(valid=not blocking, problems=[one_line(p, 300) for p in problems[:MAX_ERRORS_SHOWN]])
            if is_plan:
                attempt.update(plan=parsed.steps, errors=_cut(errors), cannot=parsed.cannot)
            if not blocking:
                accepted = parsed
                if not shortfall:
                    return parsed, None
        if accepted is not None:
            return accepted, None
        return None, "; ".join(one_line(p, 200) for p in problems[:4])

    @staticmethod
    def _failure(rep, steps) -> str:
        """What went wrong in one execution, for the re-planning feedback."""
        for i, s in enumerate(rep.steps):
            if not s["ok"]:
                step = steps[i] if i < len(steps) else {}
                return (f"step {i} {s['skill']}({', '.join(f'{k}={v}' for k, v in (step.get('args') or {}).items())}) "
                        f"failed in the world: {s['reason']}; steps after it were not run")
        unmet = [g for g in rep.goals if not g["believed_met"]]
        shown = ", ".join(f"{g['predicate']}({', '.join(str(v) for k, v in g.items() if k not in ('predicate', 'believed_met'))})"
                          for g in unmet)
        return f"every step ran but the robot, looking again, does not see these goals met: {shown}"


__all__ = ["InstructionAgent", "floor_plan_png", "plan_problems", "status_text"]
