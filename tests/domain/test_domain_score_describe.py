"""SSL helpers (DESIGN section 5), skill descriptions and the plan JSON schema."""

from __future__ import annotations

import json

import pytest

from meia.domain import (
    SKILL_NAMES, CafeDomain, correct_steps, count_correct_steps, describe_skills, oracle_plan, plan_schema,
    score_plan, skill_specs, ssl_case,
)
from meia.errors import BadInput

DOMAIN = CafeDomain.default(12, objects=["plant_3"])
STATE = DOMAIN.initial_state({"lights": "on", "misplaced_chairs_at": ["table_2"]})
GOALS = [{"predicate": "served", "item": "bread", "target": "table_2"}, {"predicate": "lights", "state": "off"},
         {"predicate": "chairs_straight", "target": "table_2"}]
PLAN = oracle_plan(DOMAIN, STATE, GOALS)


def test_ssl_case_formula():
    assert ssl_case(1.0, 5, 5, 5) == 1.0
    assert ssl_case(1.0, 5, 5, 8) == pytest.approx(5 / 8)
    assert ssl_case(0.5, 7, 5, 7) == pytest.approx(0.5 * 5 / 7)  # l_c capped at l_g
    assert ssl_case(1.0, 3, 5, 4) == pytest.approx(3 / 5)
    assert ssl_case(1.0, 0, 0, 0) == 1.0 and ssl_case(0.0, 0, 4, 0) == 0.0
    for bad in ((1.5, 1, 1, 1), (1.0, -1, 1, 1), (1.0, 1.5, 1, 2), (1.0, 3, 3, 2), ("1", 1, 1, 1)):
        with pytest.raises(BadInput):
            ssl_case(*bad)


def test_optimal_plan_scores_one():
    assert count_correct_steps(DOMAIN, STATE, PLAN, GOALS) == len(PLAN)
    score = score_plan(DOMAIN, STATE, PLAN, GOALS)
    assert score["ssl"] == 1.0 and score["l_g"] == score["l_p"] == score["l_c"] == len(PLAN) and score["success"]


def test_padded_plan_scores_lg_over_lp():
    padded = [{"skill": "move_to", "args": {"target": "plant_3"}}] + PLAN[:1] + PLAN
    padded.append({"skill": "say", "args": {"text": "Enjoy your bread."}})
    score = score_plan(DOMAIN, STATE, padded, GOALS)
    assert score["l_c"] == len(PLAN) and score["l_p"] == len(PLAN) + 3
    assert score["ssl"] == pytest.approx(len(PLAN) / (len(PLAN) + 3))


def test_doubled_effective_step_counts_once_sequentially_or_zero_literally():
    state = DOMAIN.initial_state({"ac": {"power": "on", "temperature": 26}})
    goals = [{"predicate": "ac", "change": "cooler"}]
    plan = [{"skill": "move_to", "args": {"target": "ac_panel"}}] + [{"skill": "control_ac", "args": {"action": "cooler"}}] * 2
    assert correct_steps(DOMAIN, state, plan, goals) == [0, 1]
    assert correct_steps(DOMAIN, state, plan, goals, sequential=False) == [0]


def test_broken_plan_scores():
    no_bread = [s for s in PLAN if s["skill"] != "grab_bread"]
    score = score_plan(DOMAIN, STATE, no_bread, GOALS)
    assert score["goals_met"] == 2 and score["s"] == pytest.approx(2 / 3) and not score["success"]
    # only the steps that still matter for the two met goals are correct
    assert score["l_c"] == 4  # move_to light_switch, control_lights, move_to table_2, straighten_chair
    assert score["ssl"] == pytest.approx(2 / 3 * 4 / len(PLAN))


def test_describe_lists_every_skill_with_values():
    text = describe_skills(DOMAIN)
    for name in SKILL_NAMES:
        assert f"- {name}(" in text
    assert "cooler | warmer | on | off" in text and "open | closed" in text
    assert "table_1 ... table_12" in text and "plant_3" in text
    assert "Needs: at towel_rack, hand empty." in text
    assert "cooler and warmer need the AC on" in text
    assert "table_1 ... table_N" in describe_skills()
    specs = {s["name"]: s for s in skill_specs(DOMAIN)}
    assert specs["place"]["args"][0]["allowed"] == list(DOMAIN.tables)
    assert specs["control_ac"]["args"][0]["allowed"] == ["cooler", "warmer", "on", "off"]


def _matches(schema: dict, value) -> bool:
    """A tiny JSON-schema check for the subset the plan schema uses."""
    if "anyOf" in schema:
        return any(_matches(s, value) for s in schema["anyOf"])
    t = schema.get("type")
    if t == "object":
        if not isinstance(value, dict):
            return False
        props = schema.get("properties", {})
        if any(k not in value for k in schema.get("required", [])):
            return False
        if schema.get("additionalProperties") is False and any(k not in props for k in value):
            return False
        return all(_matches(props[k], v) for k, v in value.items() if k in props)
    if t == "array":
        return isinstance(value, list) and all(_matches(schema["items"], v) for v in value)
    if t == "string":
        return isinstance(value, str) and value == schema.get("const", value) and value in schema.get("enum", [value])
    return True


def test_plan_schema_accepts_oracle_plans_and_rejects_bad_steps():
    schema = plan_schema(DOMAIN)
    json.dumps(schema)
    assert _matches(schema, {"steps": PLAN})
    assert not _matches(schema, {"steps": [{"skill": "control_ac", "args": {"action": "freeze"}}]})
    assert not _matches(schema, {"steps": [{"skill": "place", "args": {"target": "bar"}}]})
    assert not _matches(schema, {"steps": [{"skill": "fly", "args": {}}]})
    assert not _matches(schema, {"plan": []})
    assert _matches(plan_schema(), {"steps": [{"skill": "move_to", "args": {"target": "anything"}}]})
    assert len(schema["properties"]["steps"]["items"]["anyOf"]) == len(SKILL_NAMES)
