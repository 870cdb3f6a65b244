"""The LLM path end to end: `InstructionAgent` + ``openai:test-model`` against a real HTTP server on
127.0.0.1 speaking chat completions, in a real PyBullet cafe with the explored memory."""

from __future__ import annotations

import json

import pytest

from meia.agent.instruct import InstructionAgent
from meia.control.skills import SkillResult, SkillRunner
from meia.models import ScriptedModel, Transcript, make_model

LIGHTS_CURTAINS = [{"predicate": "lights", "state": "off"}, {"predicate": "curtains", "state": "closed"}]
GOOD_PLAN = {"thoughts": "light_switch and curtains are in the object table.", "cannot": None, "steps": [
    {"skill": "move_to", "args": {"target": "light_switch"}},
    {"skill": "control_lights", "args": {"state": "off"}},
    {"skill": "move_to", "args": {"target": "curtains"}},
    {"skill": "control_curtains", "args": {"state": "closed"}},
]}
SAID = "It's far too bright in here, and the sun is in my eyes."


def summary_reply(goals=LIGHTS_CURTAINS, thoughts="bright -> lights off; sun -> curtains closed"):
    return {"thoughts": thoughts, "goals": goals, "unknown": []}


@pytest.fixture()
def recorded(monkeypatch):
    """Every skill call that reaches the world, as (skill, args)."""
    calls = []
    original = SkillRunner.run

    def run(self, skill, args):
        calls.append((skill, dict(args)))
        return original(self, skill, args)

    monkeypatch.setattr(SkillRunner, "run", run)
    return calls


def agent_for(model, world, memory, tmp_path, **kw):
    transcript = Transcript(tmp_path / "transcript.jsonl")
    return InstructionAgent(model, world.robot_io(), memory, transcript, **kw), transcript


KEY = "sk-agent-SECRET-4b1d9e77c2a0f3"  # the value the `secret` fixture puts in the environment


def assert_no_key(result, tmp_path, capsys=None):
    assert KEY not in json.dumps(result)
    assert KEY not in (tmp_path / "transcript.jsonl").read_text()
    if capsys is not None:
        out, err = capsys.readouterr()
        assert KEY not in out and KEY not in err


def test_valid_llm_plan_is_executed_and_meets_the_goals(llm_server, llm, world, memory, tmp_path, recorded, capsys):
    llm_server.push(llm_server.reply(summary_reply()), llm_server.reply("```json\n" + json.dumps(GOOD_PLAN) + "\n```"))
    agent, transcript = agent_for(llm(), world, memory, tmp_path)
    result = agent.handle(SAID, "table_3")
    assert result["believed_success"] and result["error"] is None, result
    assert result["model"] == "openai:test-model" and result["goals"] == LIGHTS_CURTAINS
    assert world.devices.lights == "off" and world.devices.curtains == "closed"
    assert result["goals_believed"] == len(result["goals"]) == 2
    assert [s for s, _ in recorded] == [s["skill"] for s in GOOD_PLAN["steps"]]
    summary_req, plan_req = llm_server.requests
    assert summary_req["headers"]["authorization"] == f"Bearer {KEY}"  # the key is used, and only there
    for req in llm_server.requests:  # nothing but the chat-completions API reaches the server
        assert set(req["body"]) <= {"model", "messages", "response_format"}
    parts = plan_req["body"]["messages"][-1]["content"]
    assert [p["type"] for p in parts] == ["text", "image_url"]  # the labelled floor plan goes along
    assert "coffee_machine" in parts[0]["text"] and "move_to(target)" in plan_req["body"]["messages"][0]["content"]
    roles = [e["role"] for e in transcript.entries]
    assert roles == ["summary", "plan"] and transcript.entries[1]["usage"]["total_tokens"] == 1050
    assert_no_key(result, tmp_path, capsys)


def test_malformed_json_is_repaired_in_the_second_call(llm_server, llm, world, memory, tmp_path):
    broken = '{"steps": [{"skill": "move_to", "args": {"target": "light_switch"}}, {skill: control_lights'
    llm_server.push(llm_server.reply(summary_reply()), llm_server.reply(broken), llm_server.reply(GOOD_PLAN))
    agent, transcript = agent_for(llm(), world, memory, tmp_path)
    result = agent.handle(SAID, "table_3")
    assert result["believed_success"], result
    first, repair = result["attempts"]
    assert "not valid JSON" in first["parse_error"] and not first["executed"]
    assert repair["kind"] == "plan-repair" and repair["valid"] and repair["executed"]
    messages = llm_server.requests[2]["body"]["messages"]
    assert messages[-2] == {"role": "assistant", "content": broken}
    repair_text, image = messages[-1]["content"]  # the floor plan rides on the last user message
    assert "not valid JSON" in repair_text["text"] and image["type"] == "image_url"
    assert [e["role"] for e in transcript.entries] == ["summary", "plan", "plan"]
    assert_no_key(result, tmp_path)


def test_hallucinated_skill_and_object_are_rejected_and_nothing_moves(llm_server, llm, world, memory, tmp_path, recorded):
    coffee = [{"predicate": "served", "item": "coffee", "target": "table_3"}]
    teleport = {"steps": [{"skill": "teleport", "args": {"target": "table_3"}}, {"skill": "make_coffee", "args": {}}]}
    butler = {"steps": [{"skill": "move_to", "args": {"target": "light_switch"}},  # a valid first step ...
                        {"skill": "move_to", "args": {"target": "espresso_robot"}},  # ... then a hallucination
                        {"skill": "make_coffee", "args": {}}]}
    llm_server.push(llm_server.reply(summary_reply(coffee)), llm_server.reply(teleport), llm_server.reply(butler))
    pose, path, devices = world.robot.pose, world.robot.path_length_m, world.devices.state()
    agent, _ = agent_for(llm(), world, memory, tmp_path)
    result = agent.handle("A latte here please", "table_3")
    assert not result["believed_success"] and "not executed" in result["error"]
    assert result["steps"] == [] and recorded == []  # not even the valid first step ran
    assert [a["valid"] for a in result["attempts"]] == [False, False]
    types = [{e["type"] for e in a["errors"]} for a in result["attempts"]]
    assert "unknown_skill" in types[0] and "unknown_object" in types[1]
    assert "espresso_robot" in result["error"]
    assert world.robot.pose == pose and world.robot.path_length_m == path and world.devices.state() == devices
    assert result["goals_believed"] == 0 and len(result["goals"]) == 1


def test_rate_limit_429_is_retried_then_succeeds(llm_server, llm, world, memory, tmp_path):
    llm_server.push(llm_server.error(429, "rate limited", {"retry-after-ms": "20"}),
                    llm_server.reply(summary_reply()), llm_server.reply(GOOD_PLAN))
    agent, transcript = agent_for(llm(), world, memory, tmp_path)
    result = agent.handle(SAID, "table_3")
    assert result["believed_success"], result
    assert len(llm_server.requests) == 3 and transcript.entries[0]["attempts"] == 2
    assert_no_key(result, tmp_path)


def test_time_out_is_a_clear_failure_in_the_result(llm_server, llm, world, memory, tmp_path, recorded):
    llm_server.push(llm_server.reply(summary_reply()), llm_server.reply(GOOD_PLAN, delay=3.0))
    agent, transcript = agent_for(llm(timeout=0.4, max_retries=0), world, memory, tmp_path)
    result = agent.handle(SAID, "table_3")
    assert not result["believed_success"] and result["error"].startswith("ModelTimeout: no reply from")
    assert "within 0.4 s" in result["error"] and recorded == [] and result["steps"] == []
    assert [e["error"]["type"] if e["error"] else None for e in transcript.entries] == [None, "ModelTimeout"]
    assert_no_key(result, tmp_path)


def test_cli_run_with_an_llm_keeps_the_key_out_of_every_output(llm_server, secret, saved_memory, tmp_path, capsys):
    from meia.cli import main

    key_env, key = secret
    assert key == KEY
    llm_server.push(llm_server.reply(summary_reply(thoughts=f"my key is {KEY}")), llm_server.reply(GOOD_PLAN))
    out = tmp_path / "run"
    code = main(["run", SAID, "--table", "table_3", "--model", "openai:test-model", "--base-url", llm_server.url,
                 "--api-key-env", key_env, "--memory", str(saved_memory), "--out", str(out), "--json"])
    stdout, stderr = capsys.readouterr()
    assert code == 0, stderr
    data = json.loads(stdout)
    assert data["believed_success"] and data["model"] == "openai:test-model" and data["goals_believed"] == 2
    assert [g["met"] for g in data["understood_goals_in_world"]] == [True, True]
    for text in (stdout, stderr, (out / "transcript.jsonl").read_text(), (out / "result.json").read_text()):
        assert KEY not in text
    assert "[REDACTED]" in (out / "transcript.jsonl").read_text()
    assert llm_server.requests[0]["headers"]["authorization"] == f"Bearer {KEY}"


# ------------------------------------------------------------------ re-planning after execution failures


def _failing(monkeypatch, skill: str, times: int):
    """Make the first `times` calls of `skill` fail in the world (a stuck switch)."""
    original = SkillRunner.run
    seen = {"n": 0}

    def run(self, name, args):
        if name == skill and seen["n"] < times:
            seen["n"] += 1
            return SkillResult(name, False, "the switch is stuck")
        return original(self, name, args)

    monkeypatch.setattr(SkillRunner, "run", run)


def test_execution_failure_replans_from_the_current_state(monkeypatch, world, memory, tmp_path):
    _failing(monkeypatch, "control_lights", 1)
    summary = ScriptedModel([summary_reply(LIGHTS_CURTAINS[:1])])
    agent, transcript = agent_for(make_model("builtin"), world, memory, tmp_path, summary_model=summary)
    result = agent.handle("too bright", "table_3")
    assert result["believed_success"] and result["error"] is None, result
    assert [a["kind"] for a in result["attempts"]] == ["plan", "replan"]
    assert result["plan"] == [{"skill": "control_lights", "args": {"state": "off"}}]  # already at the switch
    payload = transcript.entries[-1]["options"]["payload"]
    assert "failed in the world: the switch is stuck" in payload["feedback"][0]
    assert "the switch is stuck" in transcript.entries[-1]["messages"][1]["content"]
    assert transcript.entries[-1]["model"] == "builtin" and world.devices.lights == "off"


def test_replanning_is_bounded(monkeypatch, world, memory, tmp_path):
    _failing(monkeypatch, "control_lights", 99)
    summary = ScriptedModel([summary_reply(LIGHTS_CURTAINS[:1])])
    agent, _ = agent_for(make_model("builtin"), world, memory, tmp_path, summary_model=summary, max_replans=2)
    result = agent.handle("too bright", "table_3")
    assert not result["believed_success"] and "after 2 re-plan(s)" in result["error"]
    assert [a["kind"] for a in result["attempts"]] == ["plan", "replan", "replan"]
    assert world.devices.lights == "on"


def test_malformed_summary_gets_one_repair_then_fails_clearly(llm_server, llm, world, memory, tmp_path, recorded):
    llm_server.push(llm_server.reply("Sure, lights off!"),
                    llm_server.reply({"goals": [{"predicate": "lights", "state": "dim"}]}))
    agent, transcript = agent_for(llm(), world, memory, tmp_path)
    result = agent.handle(SAID, "table_3")
    assert not result["believed_success"] and result["error"].startswith("the summary could not be used after one repair")
    assert "dim" in result["error"] and result["attempts"] == [] and recorded == []
    assert [a["kind"] for a in result["summary_attempts"]] == ["summary", "summary-repair"]
    assert "not valid JSON" in result["summary_attempts"][0]["parse_error"]
    assert [e["role"] for e in transcript.entries] == ["summary", "summary"]
