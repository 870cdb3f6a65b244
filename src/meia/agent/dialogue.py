"""Dialogue with guests: a conversation of turns, one clarifying question, a summary over all of it.

A conversation is a list of turns ``{"speaker": "robot" | "guest_3", "text": str}`` (a turn may carry
``"t"``, seconds since the round began). The summary role reads the *whole* conversation (paper: "the
agent conducts a conversation with customers and summarises the conversation content to extract their
needs"): an LLM gets the transcript with the speakers named; the built-in reasoner, which reads only
guests' words, gets the guests' turns in order.

When a summary has ``unknown`` items or no goals at all, the robot asks ONE clarifying question
(`clarifying_question`), says it (``say``, the chest display) and gets the guest's reply through the
``listen(question) -> str`` callback (in the pipeline the scenario's guest answers from its profile);
the summary then runs again over the whole conversation. `Clarifier` is that callback for
`meia.agent.instruct.InstructionAgent.handle` (``clarify=``); `converse` wires the two::

    result = converse(agent, "guest_3", "I could do with something, no idea what", "table_4",
                      listen=lambda q: "A glass of water, please.")
    result["dialogue"]   # the three turns; result["goals"]: the water, summarised over all of them

Nothing here reads the simulator: the robot's side is its speech (``say``) and what it hears.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from meia.agent.roles import Summary, SummaryRole
from meia.agent.templates import render
from meia.errors import BadInput
from meia.models.base import one_line

ROBOT = "robot"
MAX_TURNS = 40
MAX_TURN_CHARS = 2000

Turn = dict
"""``{"speaker": str, "text": str}`` (+ optional ``"t"``)."""


def turn(speaker: str, text: str, t: float | None = None) -> Turn:
    """One checked turn; `BadInput` for an empty speaker or text."""
    if not isinstance(speaker, str) or not speaker.strip():
        raise BadInput(f"a dialogue turn needs a speaker, got {speaker!r}")
    if not isinstance(text, str) or not text.strip():
        raise BadInput(f"a dialogue turn of {speaker} has no words")
    out = {"speaker": speaker.strip(), "text": " ".join(text.split())[:MAX_TURN_CHARS]}
    if t is not None:
        out["t"] = round(float(t), 2)
    return out


def check_turns(turns: Sequence[Mapping[str, Any]]) -> list[Turn]:
    """The turns as plain checked dicts; `BadInput` if empty, too long, or without a guest turn."""
    if not isinstance(turns, (list, tuple)) or not turns:
        raise BadInput("the conversation is empty: it needs at least one guest turn")
    if len(turns) > MAX_TURNS:
        raise BadInput(f"the conversation has {len(turns)} turns; at most {MAX_TURNS} are summarised")
    out = []
    for k, tr in enumerate(turns):
        if not isinstance(tr, Mapping):
            raise BadInput(f"dialogue turn {k} must be an object with speaker and text")
        out.append(turn(tr.get("speaker"), tr.get("text"), tr.get("t")))
    if not any(t["speaker"] != ROBOT for t in out):
        raise BadInput("the conversation has no guest turn: nothing to summarise")
    return out


def guest_words(turns: Sequence[Turn]) -> str:
    """What the guests said, in order, one sentence run (what the built-in summary reads)."""
    parts = []
    for t in turns:
        if t["speaker"] == ROBOT:
            continue
        text = t["text"].strip()
        parts.append(text if text[-1:] in ".!?" else text + ".")
    return " ".join(parts)


def transcript_text(turns: Sequence[Turn]) -> str:
    """The conversation as lines ``speaker: text`` (what an LLM summary reads)."""
    return "\n".join(f"{t['speaker']}: {t['text']}" for t in turns)


class ConversationSummaryRole(SummaryRole):
    """`SummaryRole` over a whole conversation.

    Inputs: ``turns`` (the conversation), ``guest_table``, and ``dialogue`` (set here to the guests'
    words). The prompt is the summary prompt (its request types, rules and examples) with the user
    message replaced by the conversation, speakers named; the built-in payload is the guests' words.
    """

    name = "summary"

    def fields(self, inputs):
        turns = check_turns(inputs["turns"])
        return super().fields({**inputs, "dialogue": guest_words(turns)})

    def messages(self, inputs):
        turns = check_turns(inputs["turns"])
        messages = [m for m in render(self.template, **self.fields(inputs)) if m["role"] != "user"]
        table = inputs.get("guest_table") or "an unknown table"
        conversation = transcript_text(turns).replace('"', "'")
        messages.append({"role": "user", "content": (
            f"The conversation with the guests at {table} so far (\"robot\" is you; every other speaker is a guest "
            f"of that table). Summarise what the guests want over the WHOLE conversation: a later answer makes an "
            f"earlier vague wish concrete; the robot's own questions ask for nothing.\n{conversation}")})
        return messages, self.images(inputs)

    def payload(self, inputs):
        turns = check_turns(inputs["turns"])
        return super().payload({**inputs, "dialogue": guest_words(turns)})


def needs_clarifying(summary: Summary) -> bool:
    """A summary the robot should ask about: something not understood, or nothing understood at all."""
    return bool(summary.unknown) or not summary.goals


def clarifying_question(summary: Summary) -> str:
    """The one question the robot asks about `summary` (deterministic wording)."""
    unknown = [one_line(u, 80).strip(" .!?") for u in summary.unknown if u and u.strip()]
    if unknown:
        quoted = "; ".join(f'"{u}"' for u in unknown[:2])
        if summary.goals:
            return (f"I have noted the rest. Sorry, I did not quite understand {quoted}: "
                    "what exactly would you like me to do about it?")
        return f"Sorry, I did not quite understand {quoted}. What exactly would you like me to get or do for you?"
    return "Sorry, I did not catch a request there. What can I get or do for you?"


@dataclass
class Clarifier:
    """The ``clarify`` callback of `InstructionAgent.handle`: asks one question, hears the answer.

    Args:
        say: the robot's speech (``RobotIO.say``), shown on the chest display.
        listen: ``listen(question) -> str``, the guest's reply (an empty reply ends the dialogue).
        speaker: the guest's name in the conversation (``guest_3``).
        clock: seconds for the turns' ``t`` (None: no times).
        max_questions: questions per request (the contract: one).
    """

    say: Callable[[str], Any]
    listen: Callable[[str], str]
    speaker: str = "guest"
    clock: Callable[[], float] | None = None
    max_questions: int = 1
    asked: list = field(default_factory=list)

    def _t(self):
        return None if self.clock is None else self.clock()

    def __call__(self, summary: Summary, turns: Sequence[Turn]) -> list[Turn] | None:
        """The conversation with the question and the answer added, or None (nothing more to ask)."""
        if len(self.asked) >= self.max_questions or not needs_clarifying(summary):
            return None
        question = clarifying_question(summary)
        self.asked.append(question)
        self.say(question)
        out = [*turns, turn(ROBOT, question, self._t())]
        answer = self.listen(question)
        if not isinstance(answer, str) or not answer.strip():
            return out  # the guest said nothing more
        return [*out, turn(self.speaker, answer, self._t())]


def converse(agent, speaker: str, text: str, guest_table: str | None, listen: Callable[[str], str],
             say: Callable[[str], Any] | None = None, clock: Callable[[], float] | None = None) -> dict:
    """The guest `speaker` says `text`; the agent summarises (asking once if unclear), plans and executes.

    One request is one conversation (the words, the question, the answer): earlier requests are not
    in it, so they are not summarised (and served) again. Returns `InstructionAgent.handle`'s result,
    with ``dialogue`` (the turns) and ``questions`` (what the robot asked).
    """
    t0 = time.perf_counter()
    clock = clock or (lambda: time.perf_counter() - t0)
    say = say or agent.robot.say
    clarifier = Clarifier(say=say, listen=listen, speaker=speaker, clock=clock)
    turns = [turn(speaker, text, clock())]
    result = agent.handle(text, guest_table, conversation=turns, clarify=clarifier)
    result["questions"] = list(clarifier.asked)
    return result


__all__ = ["Clarifier", "ConversationSummaryRole", "ROBOT", "check_turns", "clarifying_question", "converse",
           "guest_words", "needs_clarifying", "transcript_text", "turn"]
