"""Model faults (issue 13): spoiled replies are caught by the roles' checks; a flaky server by the backend's retries."""

from __future__ import annotations

import json

import pytest

from meia.models.base import ModelRateLimited, ModelTimeout
from meia.models.faults import UNKNOWN_NAME, UNKNOWN_TABLE, FaultyModel, http_client, spoil_names
from meia.models.scripted import ScriptedModel

PLAN = {"steps": [{"skill": "move_to", "args": {"target": "coffee_machine"}}, {"skill": "make_coffee", "args": {}},
                  {"skill": "move_to", "args": {"target": "table_3"}}, {"skill": "place", "args": {"target": "table_3"}}],
        "thoughts": "go to table_4 later"}


def test_unknown_names_replace_a_table_and_an_object():
    out = json.loads(spoil_names(json.dumps(PLAN)))
    assert out["steps"][0]["args"]["target"] == UNKNOWN_NAME and out["steps"][2]["args"]["target"] == UNKNOWN_TABLE
    assert out["steps"][3]["args"]["target"] == "table_3" and out["steps"][1]["skill"] == "make_coffee"


def test_faulty_model_spoils_replies_at_its_rate_and_logs_them():
    log: list = []
    inner = ScriptedModel([json.dumps(PLAN)], cycle=True)
    model = FaultyModel(inner, {"model_malformed": 0.3, "model_unknown": 0.3}, seed=4, log=log)
    texts = [model.chat([{"role": "user", "content": "plan"}]).text for _ in range(60)]
    broken = sum(1 for t in texts if _not_json(t))
    spoiled = sum(1 for t in texts if UNKNOWN_TABLE in t)
    assert broken == sum(e["kind"] == "model_malformed" for e in log) and 8 < broken < 30
    assert spoiled == sum(e["kind"] == "model_unknown" for e in log) and 5 < spoiled < 30
    again = FaultyModel(ScriptedModel([json.dumps(PLAN)], cycle=True), model.rates, seed=4)
    assert [again.chat([{"role": "user", "content": "plan"}]).text for _ in range(60)] == texts  # seeded


def _not_json(text):
    try:
        json.loads(text)
        return False
    except ValueError:
        return True


def test_a_spoiled_plan_is_repaired_or_refused_and_never_executed(world, memory_copy):
    from meia.agent.instruct import InstructionAgent
    from meia.models import make_model

    log: list = []
    model = FaultyModel(make_model("builtin"), {"model_malformed": 1.0}, seed=0, log=log)
    agent = InstructionAgent(model, world.robot_io(), memory_copy)
    start = world.robot.pose
    result = agent.handle("A coffee please.", "table_3")
    assert result["error"] and not result["steps"] and world.robot.pose == start  # nothing moved
    assert log and all(e["kind"] == "model_malformed" for e in log)

    model = FaultyModel(make_model("builtin"), {"model_unknown": 1.0}, seed=0)
    result = InstructionAgent(model, world.robot_io(), memory_copy).handle("A coffee please.", "table_3")
    assert not result["steps"] and result["error"] and world.robot.pose == start
    assert any(e["type"] for a in result["attempts"] for e in a["errors"])  # the validator named what was wrong


def _backend(chat_server, rates, seed, log, **kw):
    from meia.models.openai_backend import OpenAIChatModel

    client = http_client(rates, seed, log)
    return OpenAIChatModel("test-model", base_url=chat_server.url, timeout=2.0, backoff_s=0.01, http_client=client, **kw)


def test_a_busy_server_is_retried_by_the_backend(chat_server, api_key):
    log: list = []
    with _backend(chat_server, {"model_rate_limit": 0.4, "model_timeout": 0.2}, 3, log, max_retries=6,
                  retry_timeouts=True) as model:
        replies = [model.chat([{"role": "user", "content": f"hi {k}"}]) for k in range(12)]
    assert [r.text for r in replies] == ["ok"] * 12
    assert len(chat_server.requests) == 12  # faulted attempts never reached the server
    assert sum(r.attempts for r in replies) == 12 + len(log) and {e["kind"] for e in log} == {"model_rate_limit",
                                                                                            "model_timeout"}


def test_a_server_that_stays_busy_is_a_clear_failure(chat_server, api_key):
    with _backend(chat_server, {"model_rate_limit": 1.0}, 0, [], max_retries=1) as model:
        with pytest.raises(ModelRateLimited):
            model.chat([{"role": "user", "content": "hi"}])
    with _backend(chat_server, {"model_timeout": 1.0}, 0, [], max_retries=1) as model:
        with pytest.raises(ModelTimeout):
            model.chat([{"role": "user", "content": "hi"}])
    assert not chat_server.requests
