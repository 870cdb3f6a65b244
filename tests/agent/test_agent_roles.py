"""Prompt templates, role parsing and the built-in reasoner, without a world."""

from __future__ import annotations

import json
import re

import pytest

from meia.agent.builtin import BuiltinModel, plan_from_payload, state_from_dict
from meia.agent.roles import PlanReply, PlanRole, RoleError, SummaryRole, accepts_payload, ask
from meia.agent.templates import TemplateError, fields_of, fill, load_template, render
from meia.domain import CafeDomain, STATIONS, describe_skills, oracle_plan, parse_goals, validate_plan
from meia.errors import BadInput
from meia.models import ModelError, ScriptedModel, Transcript, make_model

DOMAIN = CafeDomain.default(12)
KNOWN = sorted(set(STATIONS) | set(DOMAIN.tables))


def plan_inputs(goals, setup=None, known=KNOWN, feedback=()):
    state = DOMAIN.initial_state(setup)
    return {"instruction": "test", "goals": goals, "status": "- robot: at door, hand empty", "state": state.to_dict(),
            "object_table": "id name\n1 coffee_machine", "known": list(known), "floor_plan": None,
            "feedback": list(feedback)}


# ------------------------------------------------------------------ templates


def test_templates_have_their_fields_and_fill_safely():
    assert fields_of("summary") == {"goal_spec", "tables", "guest_table", "dialogue"}
    assert {"skills", "object_table", "requests", "status", "feedback", "floor_plan"} <= fields_of("plan")
    assert [role for role, _ in load_template("plan")] == ["system", "user"]
    msgs = SummaryRole(DOMAIN).messages({"dialogue": "costs $5, ${tables} and {braces}", "guest_table": "table_3"})[0]
    assert "costs $5, ${tables} and {braces}" in msgs[-1]["content"]  # values are not re-substituted
    with pytest.raises(TemplateError, match="needs field 'problems'"):
        render("repair", what="plan")
    with pytest.raises(TemplateError):
        load_template("../secrets")
    assert fill("a $x b", {"x": 1}) == "a 1 b"


def test_plan_prompt_has_skills_memory_cot_examples_and_feedback():
    role = PlanRole(DOMAIN)
    messages, images = role.messages({**plan_inputs([{"predicate": "lights", "state": "off"}]),
                                      "floor_plan": b"\x89PNG\r\n\x1a\nfake", "feedback": ["step 0 failed: blocked"]})
    system, user = messages[0]["content"], messages[1]["content"]
    assert describe_skills(DOMAIN) in system and "step by step" in system and "Examples" in system
    assert "1 coffee_machine" in user and "step 0 failed: blocked" in user and "attached image" in user
    assert images == [b"\x89PNG\r\n\x1a\nfake"]
    assert role.schema()["required"] == ["thoughts", "steps", "cannot"]


def _examples(name):
    """(request line or guest line, JSON answer) pairs of a template's in-context examples."""
    text = load_template(name)[0][1]
    lines = text.splitlines()
    return [(lines[i - 1], json.loads(line)) for i, line in enumerate(lines)
            if line.startswith('{"thoughts"') and lines[i - 1].startswith(("Requests: ", "Guest at "))]


def test_in_context_plan_examples_are_valid_optimal_plans():
    examples = _examples("plan")
    assert len(examples) == 3
    for head, answer in examples:
        goals = json.loads(head.removeprefix("Requests: "))
        state = DOMAIN.initial_state({"dirty_tables": ["table_5"], "spills_near": ["table_2"],
                                      "misplaced_chairs_at": ["table_5"]})
        report = validate_plan(DOMAIN, state, answer["steps"], goals)
        assert report.success and not report.errors, (head, report.errors)
        assert len(answer["steps"]) == len(oracle_plan(DOMAIN, state, goals))


def test_in_context_summary_examples_are_valid_goals():
    examples = _examples("summary")
    assert len(examples) == 3
    for head, answer in examples:
        assert re.match(r'Guest at table_\d+ said: ".+"', head)
        assert parse_goals(DOMAIN, answer["goals"])


# ------------------------------------------------------------------ parsing


@pytest.mark.parametrize("text", [
    '```json\n{"thoughts": "t", "steps": [{"skill": "say", "args": {"text": "hi"}}], "cannot": null}\n```',
    'Here is my plan:\n{"steps": [{"skill": "say", "args": {"text": "hi"}}]}\nDone.',
    '[{"skill": "say", "args": {"text": "hi"}}]',
])
def test_plan_parse_tolerates_fences_and_prose(text):
    reply = PlanRole(DOMAIN).parse(text)
    assert isinstance(reply, PlanReply) and reply.steps == [{"skill": "say", "args": {"text": "hi"}}]


@pytest.mark.parametrize("text,needle", [
    ("", "empty"),
    ("{steps: [move_to]}", "not valid JSON"),
    ('{"steps": "move_to coffee_machine"}', "'steps' must be a list"),
    ('{"steps": [["move_to", "bar"]]}', "step 0 must be an object"),
    ('{"steps": [{"skill": 3}]}', "string 'skill'"),
    ('{"steps": [{"skill": "say", "args": "hi"}]}', "'args' must be an object"),
    ('{"steps": [], "thoughts": 5}', "'thoughts' must be a string"),
    ('"just a string"', "expected an object"),
    ("[" * 100000 + "]" * 100000, "nested too deeply"),
    ("[" + "9" * 5000 + "]", "unusable JSON"),
    (json.dumps({"steps": [{"skill": "say", "args": {"text": "x"}}] * 61}), "at most 60"),
])
def test_plan_parse_errors_are_role_errors(text, needle):
    with pytest.raises(RoleError, match=needle):
        PlanRole(DOMAIN).parse(text)


def test_summary_parse_checks_goals_against_the_domain():
    role = SummaryRole(DOMAIN)
    s = role.parse('{"thoughts": "x", "goals": [{"predicate": "lights", "state": "off"}], "unknown": ["sing"]}')
    assert s.goals == [{"predicate": "lights", "state": "off"}] and s.unknown == ["sing"]
    assert role.parse('[{"predicate": "ac", "change": "cooler"}]').goals == [{"predicate": "ac", "change": "cooler"}]
    for bad in ('{"goals": [{"predicate": "served", "item": "tea", "target": "table_3"}]}',
                '{"goals": [{"predicate": "table_clean", "target": "table_99"}]}',
                '{"goals": {"predicate": "lights"}}', '{"goals": [], "unknown": "x"}', "nope"):
        with pytest.raises(RoleError):
            role.parse(bad)


# ------------------------------------------------------------------ the builtin reasoner


def test_builtin_is_reported_as_builtin_and_deterministic():
    model = make_model("builtin")
    assert isinstance(model, BuiltinModel) and model.name == "builtin" and accepts_payload(model)
    assert accepts_payload(Transcript().wrap(model, role="plan")) and not accepts_payload(ScriptedModel())
    goals = [{"predicate": "served", "item": "coffee", "target": "table_3"}, {"predicate": "lights", "state": "off"}]
    role = PlanRole(DOMAIN)
    replies = [ask(role, model, plan_inputs(goals))[0] for _ in range(2)]
    assert replies[0].text == replies[1].text and replies[0].model == "builtin"
    assert replies[0].usage == {"prompt_tokens": 0, "completion_tokens": 0, "total_tokens": 0}
    steps = role.parse(replies[0].text).steps
    assert steps == oracle_plan(DOMAIN, DOMAIN.initial_state(), goals)


def test_builtin_plans_only_with_objects_in_memory():
    goals = [{"predicate": "served", "item": "water", "target": "table_3"}]
    no_kettle = [n for n in KNOWN if n != "kettle"]
    out = plan_from_payload(PlanRole(DOMAIN).payload(plan_inputs(goals, known=no_kettle)))
    assert out["steps"] == [] and "kettle" in out["cannot"] and "not in memory" in out["cannot"]
    unseen_table = [n for n in KNOWN if n != "table_3"]
    out = plan_from_payload(PlanRole(DOMAIN).payload(plan_inputs(goals, known=unseen_table)))
    assert out["steps"] == [] and "table_3" in out["cannot"]
    both = [{"predicate": "lights", "state": "off"}, {"predicate": "lights", "state": "on"}]
    out = plan_from_payload(PlanRole(DOMAIN).payload(plan_inputs(both)))
    assert out["steps"] == [] and "contradictory" in out["cannot"]


def test_builtin_replans_from_the_state_it_is_given():
    state = DOMAIN.initial_state({"dirty_tables": ["table_4"]})
    from dataclasses import replace

    mid = replace(state, place="towel_rack", held="towel")
    assert state_from_dict(DOMAIN, mid.to_dict()) == mid
    inputs = {**plan_inputs([{"predicate": "table_clean", "target": "table_4"}]), "state": mid.to_dict()}
    out = plan_from_payload(PlanRole(DOMAIN).payload(inputs))
    assert [s["skill"] for s in out["steps"]] == ["move_to", "wipe_table"]


def test_builtin_summary_uses_the_nlu():
    role = SummaryRole(DOMAIN)
    reply, _, _ = ask(role, BuiltinModel(), {"dialogue": "Could I get a latte here? It's way too bright.",
                                             "guest_table": "table_3"})
    s = role.parse(reply.text)
    assert s.goals == [{"predicate": "served", "item": "coffee", "target": "table_3"},
                       {"predicate": "lights", "state": "off"}]


def test_builtin_refuses_what_it_cannot_answer():
    model = BuiltinModel()
    msgs = [{"role": "user", "content": "hello"}]
    with pytest.raises(ModelError, match="answers only MEIA roles"):
        model.chat(msgs)
    with pytest.raises(ModelError, match="without a payload"):
        model.chat(msgs, role="plan")
    with pytest.raises(BadInput, match="frobnicate"):
        model.chat(msgs, role="plan", payload={}, frobnicate=1)
    with pytest.raises(BadInput, match="base_url"):
        make_model("builtin", base_url="http://127.0.0.1:1/v1")
    with pytest.raises(ModelError, match="bad payload"):
        model.chat(msgs, role="plan", payload={"tables": ["table_1"], "goals": [{"predicate": "nope"}]})
