"""The validator's error taxonomy and goal-failure classification on broken plans."""

from __future__ import annotations

import pytest

from meia.domain import CafeDomain, classify_goal_failures, oracle_plan, plan_steps, validate_plan
from meia.errors import BadInput

DOMAIN = CafeDomain.default(12, objects=["plant_3"])
STATE = DOMAIN.initial_state({"dirty_tables": ["table_3"], "lights": "on"})
GOALS = [{"predicate": "table_clean", "target": "table_3"}, {"predicate": "served", "item": "coffee", "target": "table_3"}]
PLAN = oracle_plan(DOMAIN, STATE, GOALS)
SKILLS = [s["skill"] for s in PLAN]


def step(skill, **args):
    return {"skill": skill, "args": args}


def types(report):
    return [(e["step"], e["type"]) for e in report.errors]


def test_oracle_plan_is_clean():
    report = validate_plan(DOMAIN, STATE, PLAN, GOALS)
    assert report.valid and report.success and report.errors == []
    assert report.goals_met == [True, True] and report.goals_met_fraction == 1.0
    assert report.final_state.dirty_tables == frozenset() and report.final_state.served_count("coffee", "table_3") == 1
    out = report.to_dict()
    assert out["valid"] and out["goals_met"] == 2 and out["final_state"]["dirty_tables"] == []


def test_removed_towel_step_is_missing_step_at_the_wipe():
    plan = [s for s in PLAN if s["skill"] != "take_towel"]
    wipe = [s["skill"] for s in plan].index("wipe_table")
    report = validate_plan(DOMAIN, STATE, plan, GOALS)
    assert not report.valid and not report.success
    missing = report.errors_of("missing_step")
    assert [e["step"] for e in missing] == [wipe]
    assert "not holding towel" in missing[0]["detail"]
    assert report.goals_met == [False, True]
    assert report.steps[wipe]["ok"] is False and "not holding towel" in report.steps[wipe]["reason"]


def test_swapped_steps_are_wrong_order():
    plan = list(PLAN)
    i = SKILLS.index("take_towel")
    plan[i - 1], plan[i] = plan[i], plan[i - 1]
    report = validate_plan(DOMAIN, STATE, plan, GOALS)
    assert types(report) == [(i - 1, "wrong_order")]  # reported once, not again at the wipe
    assert "not at towel_rack" in report.errors[0]["detail"] and f"step {i}" in report.errors[0]["detail"]
    assert not report.valid and report.goals_met == [False, True]


def test_wrong_order_for_hand_and_ac():
    state = DOMAIN.initial_state({"ac": {"power": "off", "temperature": 25}})
    plan = [step("move_to", target="ac_panel"), step("control_ac", action="cooler"), step("control_ac", action="on")]
    report = validate_plan(DOMAIN, state, plan, [{"predicate": "ac", "change": "cooler"}])
    assert types(report) == [(1, "wrong_order")] and "the AC is off" in report.errors[0]["detail"]
    plan = [step("move_to", target="ac_panel"), step("control_ac", action="cooler")]
    assert types(validate_plan(DOMAIN, state, plan)) == [(1, "missing_step")]


def test_nonexistent_object_is_unknown_object():
    plan = list(PLAN)
    plan[SKILLS.index("place")] = step("place", target="table_42")
    report = validate_plan(DOMAIN, STATE, plan, GOALS)
    assert (SKILLS.index("place"), "unknown_object") in types(report)
    assert "table_42" in report.errors_of("unknown_object")[0]["detail"]
    moved = [step("move_to", target="espresso_robot")] + PLAN
    assert types(validate_plan(DOMAIN, STATE, moved, GOALS))[0] == (0, "unknown_object")


def test_known_objects_can_be_restricted_or_extended():
    plan = [step("move_to", target="plant_3")]
    assert validate_plan(DOMAIN, STATE, plan).valid
    assert types(validate_plan(DOMAIN, STATE, plan, known=set(DOMAIN.known) - {"plant_3"})) == [(0, "unknown_object")]
    assert validate_plan(DOMAIN, STATE, [step("move_to", target="vase_9")], known=set(DOMAIN.known) | {"vase_9"}).valid


def test_doubled_steps_are_redundant():
    plan = list(PLAN)
    plan.insert(1, PLAN[0])  # move_to coffee_machine twice
    report = validate_plan(DOMAIN, STATE, plan, GOALS)
    assert types(report) == [(1, "redundant_step")] and report.valid and report.success
    plan = list(PLAN)
    plan.insert(2, PLAN[1])  # make_coffee twice: the second cannot run, it only repeats
    report = validate_plan(DOMAIN, STATE, plan, GOALS)
    assert types(report) == [(2, "redundant_step")] and not report.valid and all(report.goals_met)
    plan = PLAN + [PLAN[-1]]  # wiping a clean table again
    assert types(validate_plan(DOMAIN, STATE, plan, GOALS)) == [(len(PLAN), "redundant_step")]


def test_useless_detour_is_redundant_only_with_goals():
    plan = PLAN[:2] + [step("move_to", target="plant_3")] + PLAN[2:]
    assert validate_plan(DOMAIN, STATE, plan).errors == []
    report = validate_plan(DOMAIN, STATE, plan, GOALS)
    assert types(report) == [(2, "redundant_step")] and report.success
    talk = PLAN + [step("say", text="Here is your coffee.")]
    assert validate_plan(DOMAIN, STATE, talk, GOALS).errors == []


def test_unknown_skill_bad_argument_and_affordance():
    cases = [
        (step("fly_to", target="bar"), "unknown_skill"),
        (step("control_ac", action="freeze"), "bad_argument"),
        (step("control_lights"), "bad_argument"),
        (step("make_coffee", strength="double"), "bad_argument"),
        (step("move_to", target=3), "bad_argument"),
        ({"skill": "say", "args": {"text": "hi"}, "extra": 1}, "bad_argument"),
        ("move_to bar", "bad_argument"),
        (step("wipe_table", target="coffee_machine"), "affordance"),
        (step("place", target="bar"), "affordance"),
        (step("straighten_chair", target="plant_3"), "affordance"),
    ]
    for bad, expected in cases:
        report = validate_plan(DOMAIN, STATE, [bad] + PLAN, GOALS)
        assert types(report) == [(0, expected)], (bad, report.errors)
        assert not report.valid and not report.success
        assert all(report.goals_met)  # the rejected step is skipped; the rest runs and meets the goals


def test_errors_after_an_error_are_still_reported():
    plan = [step("fly"), step("move_to", target="kettle"), step("make_coffee"), step("wipe_table", target="bar")]
    assert types(validate_plan(DOMAIN, STATE, plan)) == [(0, "unknown_skill"), (2, "missing_step"), (3, "affordance")]


def test_place_and_put_back_preconditions():
    plan = [step("move_to", target="towel_rack"), step("take_towel"), step("move_to", target="table_3"),
            step("place", target="table_3")]
    report = validate_plan(DOMAIN, STATE, plan)
    assert types(report) == [(3, "missing_step")] and "not holding a food or drink item" in report.errors[0]["detail"]
    plan = [step("move_to", target="towel_rack"), step("take_towel"), step("move_to", target="mop_station"),
            step("put_back")]
    report = validate_plan(DOMAIN, STATE, plan)
    assert types(report) == [(3, "missing_step")]
    assert "not at towel_rack" in report.errors[0]["detail"]


def test_goal_failure_classification():
    state = DOMAIN.initial_state({"lights": "on", "dirty_tables": ["table_3", "table_5"]})
    goals = [{"predicate": "lights", "state": "off"},
             {"predicate": "served", "item": "coffee", "target": "table_1"},
             {"predicate": "served", "item": "coffee", "target": "table_1"},
             {"predicate": "table_clean", "target": "table_5"},
             {"predicate": "table_clean", "target": "table_3"}]
    plan = [step("move_to", target="light_switch"), step("control_lights", state="off"),
            step("control_lights", state="on"),
            step("move_to", target="coffee_machine"), step("make_coffee"), step("move_to", target="table_1"),
            step("place", target="table_1"),
            step("move_to", target="table_5"), step("wipe_table", target="table_5")]
    failures = {f["index"]: f for f in classify_goal_failures(DOMAIN, state, plan, goals)}
    assert failures[0]["type"] == "undone" and "step 2" in failures[0]["detail"]
    assert 1 not in failures and failures[2]["type"] == "insufficient" and "only 1 of 2" in failures[2]["detail"]
    assert failures[3]["type"] == "step_failed"
    assert failures[4]["type"] == "not_attempted"


def test_plan_forms_and_bad_plans():
    import json

    reply = json.dumps({"steps": PLAN})
    assert validate_plan(DOMAIN, STATE, reply, GOALS).success
    assert plan_steps({"steps": []}) == []
    for bad in ("not json", {"plan": []}, 42):
        with pytest.raises(BadInput):
            validate_plan(DOMAIN, STATE, bad)
    with pytest.raises(BadInput, match="predicate"):
        validate_plan(DOMAIN, STATE, PLAN, [{"predicate": "happy_guest"}])


def test_reported_types_are_the_documented_ones():
    from meia.domain import ERROR_TYPES, GOAL_FAILURE_TYPES

    plans = [[step("fly")], [step("control_ac", action="freeze")], [step("move_to", target="moon")],
             [step("wipe_table", target="bar")], [step("take_towel")], [step("take_towel"), step("move_to", target="towel_rack")],
             [step("move_to", target="bar")] * 2]
    seen = {e["type"] for plan in plans for e in validate_plan(DOMAIN, STATE, plan).errors}
    assert seen == set(ERROR_TYPES)
    assert set(GOAL_FAILURE_TYPES) == {"undone", "step_failed", "insufficient", "not_attempted"}
