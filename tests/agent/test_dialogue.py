"""Dialogue: the summary over a whole conversation, one clarifying question, the guest's answer by callback."""

from __future__ import annotations

import pytest

from meia.agent.dialogue import (Clarifier, ConversationSummaryRole, check_turns, clarifying_question, converse,
                                 guest_words, needs_clarifying, turn)
from meia.agent.roles import Summary, ask
from meia.domain import CafeDomain
from meia.errors import BadInput
from meia.models import ScriptedModel, make_model

DOMAIN = CafeDomain.default(12)
VAGUE = "Hmm, I am not sure, could you sort out that thing for us?"


def test_turns_are_checked():
    assert turn("guest_3", "  two   waters ", 1.234) == {"speaker": "guest_3", "text": "two waters", "t": 1.23}
    for bad in ([], [{"speaker": "robot", "text": "Hello!"}], [{"speaker": "", "text": "x"}],
                [{"speaker": "guest_1", "text": "  "}], ["hello"]):
        with pytest.raises(BadInput):
            check_turns(bad)


def test_llm_prompt_has_the_whole_conversation_and_the_builtin_reads_the_guests_words():
    turns = [turn("guest_1", VAGUE), turn("robot", "Sorry, what exactly?"), turn("guest_1", "Two waters, please")]
    role = ConversationSummaryRole(DOMAIN)
    messages, _ = role.messages({"turns": turns, "guest_table": "table_4"})
    assert messages[0]["role"] == "system" and "Request types" in messages[0]["content"]
    user = messages[-1]["content"]
    assert "table_4" in user and "robot: Sorry, what exactly?" in user and "guest_1: Two waters, please" in user
    payload = role.payload({"turns": turns, "guest_table": "table_4"})
    assert payload["text"] == guest_words(turns) and "Sorry" not in payload["text"]
    reply, _, _ = ask(role, make_model("builtin"), {"turns": turns, "guest_table": "table_4"})
    summary = role.parse(reply.text)
    assert summary.goals == [{"predicate": "served", "item": "water", "target": "table_4"}] * 2


def test_builtin_summary_of_the_vague_words_alone_asks_for_clarification():
    role = ConversationSummaryRole(DOMAIN)
    reply, _, _ = ask(role, make_model("builtin"), {"turns": [turn("guest_1", VAGUE)], "guest_table": "table_4"})
    summary = role.parse(reply.text)
    assert needs_clarifying(summary) and not summary.goals and summary.unknown
    q = clarifying_question(summary)
    assert "sort out that thing" in q and q.endswith("?")
    assert "catch a request" in clarifying_question(Summary([]))
    noted = clarifying_question(Summary([{"predicate": "lights", "state": "off"}], unknown=["a song"]))
    assert noted.startswith("I have noted the rest") and '"a song"' in noted


def test_clarifier_asks_once_says_it_and_adds_the_answer():
    said, heard = [], []
    c = Clarifier(say=said.append, listen=lambda q: heard.append(q) or "A coffee, please.", speaker="guest_2")
    turns = [turn("guest_2", VAGUE)]
    clear = Summary([{"predicate": "lights", "state": "off"}])
    assert c(clear, turns) is None and not said  # nothing to ask
    out = c(Summary([], unknown=["sort out that thing"]), turns)
    assert [t["speaker"] for t in out] == ["guest_2", "robot", "guest_2"] and out[-1]["text"] == "A coffee, please."
    assert said == heard == [out[1]["text"]]
    assert c(Summary([], unknown=["still unclear"]), out) is None  # one question per request
    silent = Clarifier(say=said.append, listen=lambda q: "  ")
    assert [t["speaker"] for t in silent(Summary([]), turns)] == ["guest_2", "robot"]


@pytest.fixture(scope="module")
def cafe(agent_memory):
    """One world for the end-to-end tests of this module (each test takes its own memory copy)."""
    from meia.sim.world import CafeWorld

    with CafeWorld(0) as world:
        yield world


def test_builtin_agent_asks_once_then_plans_from_the_whole_conversation(cafe, memory):
    from meia.agent.instruct import InstructionAgent

    robot = cafe.robot_io()
    agent = InstructionAgent(make_model("builtin"), robot, memory)
    heard = []
    res = converse(agent, "guest_5", VAGUE, "table_2",
                   listen=lambda q: heard.append(q) or "Oh, I meant please switch the lights off.")
    assert res["error"] is None and res["believed_success"], res
    assert res["goals"] == [{"predicate": "lights", "state": "off"}]
    assert [t["speaker"] for t in res["dialogue"]] == ["guest_5", "robot", "guest_5"]
    assert all("t" in t for t in res["dialogue"]) and res["questions"] == heard
    assert heard[0] in [s["text"] for s in robot.speech_log]  # asked through the robot's speech (chest display)
    assert len(res["summary_attempts"]) == 2  # before and after the question
    assert cafe.devices.lights == "off"  # carried out in the world


def test_scripted_llm_sees_the_answer_in_the_second_summary_call(cafe, memory):
    from meia.agent.instruct import InstructionAgent

    robot = cafe.robot_io()
    seen = {}

    def second_summary(messages, images, schema):
        seen["user"] = messages[-1]["content"]
        return {"thoughts": "the answer makes it concrete", "goals": [{"predicate": "lights", "state": "on"}],
                "unknown": []}

    chat = ScriptedModel([
        {"thoughts": "vague", "goals": [], "unknown": ["that thing"]},
        second_summary,
        {"thoughts": "go and switch", "steps": [{"skill": "move_to", "args": {"target": "light_switch"}},
                                                {"skill": "control_lights", "args": {"state": "on"}}],
         "cannot": None},
    ], name="dialogue")
    agent = InstructionAgent(chat, robot, memory)
    res = converse(agent, "guest_1", "Could you deal with that thing?", "table_2", listen=lambda q: "The lights, on please.")
    assert res["error"] is None and res["goals"] == [{"predicate": "lights", "state": "on"}], res
    assert "guest_1: Could you deal with that thing?" in seen["user"] and "guest_1: The lights, on please." in seen["user"]
    assert "robot: Sorry, I did not quite understand \"that thing\"" in seen["user"].replace("'", '"')
    assert res["calls"]["count"] == 3 and res["calls"]["total_tokens"] > 0
    assert cafe.devices.lights == "on"
