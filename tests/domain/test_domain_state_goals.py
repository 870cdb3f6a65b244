"""State from setup, skill semantics, and goal parsing/evaluation."""

from __future__ import annotations

from dataclasses import replace

import pytest

from meia.domain import (
    STATIONS, TEMP_MAX, TEMP_MIN, CafeDomain, CafeState, Goal, execute, goals_met, make_step, parse_goal,
    parse_goals,
)
from meia.errors import BadInput

DOMAIN = CafeDomain.default(10)


def test_setup_builds_state():
    s = DOMAIN.initial_state({"dirty_tables": ["table_2"], "spills_near": ["table_4"], "misplaced_chairs_at": ["table_1"],
                              "lights": "off", "curtains": "closed", "ac": {"power": "off", "temperature": 27}})
    assert (s.place, s.held, s.lights, s.curtains, s.ac_power, s.temperature) == ("door", None, "off", "closed", "off", 27)
    assert s.ac_initial == ("off", 27)
    assert s.dirty_tables == {"table_2"} and s.spills == {"table_4"} and s.misplaced_chairs == {"table_1"}
    assert hash(s) == hash(DOMAIN.initial_state({"dirty_tables": ["table_2"], "spills_near": ["table_4"],
                                                  "misplaced_chairs_at": ["table_1"], "lights": "off",
                                                  "curtains": "closed", "ac": {"power": "off", "temperature": 27}}))
    default = DOMAIN.initial_state()
    assert (default.lights, default.curtains, default.ac_power, default.temperature) == ("on", "open", "on", 24)
    assert DOMAIN.initial_state({"ac": {"temperature": 20}}).ac_initial == ("on", 20)
    assert DOMAIN.initial_state(at="bar").place == "bar"
    assert s.to_dict()["ac"] == {"power": "off", "temperature": 27}


@pytest.mark.parametrize("setup, needle", [
    ({"weather": "rainy"}, "weather"),
    ({"dirty_tables": ["table_11"]}, "table_11"),
    ({"dirty_tables": "table_1"}, "dirty_tables"),
    ({"spills_near": ["bar"]}, "bar"),
    ({"lights": "dim"}, "dim"),
    ({"curtains": "half"}, "half"),
    ({"ac": {"power": "standby"}}, "standby"),
    ({"ac": {"temperature": 40}}, "40"),
    ({"ac": {"temperature": "cold"}}, "cold"),
    ({"ac": {"fan": "high"}}, "ac.fan"),
    ({"ac": "on"}, "setup.ac"),
    (["lights"], "setup"),
])
def test_bad_setup_raises_bad_input(setup, needle):
    with pytest.raises(BadInput, match=needle):
        DOMAIN.initial_state(setup)


def test_domain_construction():
    d = CafeDomain(["t_a", "t_b"], objects=["plant_3", "bar", "t_a"])
    assert d.objects == ("plant_3",) and d.kind("t_a") == "table" and d.kind("bar") == "station"
    assert d.kind("plant_3") == "object" and d.kind("unicorn") is None
    assert set(STATIONS) <= d.known
    for bad in ([], ["bar"], ["t", "t"], [""]):
        with pytest.raises(BadInput):
            CafeDomain(bad)
    with pytest.raises(BadInput):
        CafeDomain.default(0)
    with pytest.raises(BadInput):
        DOMAIN.initial_state(at="moon")


def run(s, *steps):
    for st in steps:
        ok, s, missing = execute(s, st)
        assert ok, (st, missing)
    return s


def test_skill_semantics():
    s = DOMAIN.initial_state({"ac": {"power": "on", "temperature": TEMP_MIN + 1}})
    s = run(s, make_step("move_to", target="ac_panel"), make_step("control_ac", action="cooler"),
            make_step("control_ac", action="cooler"))
    assert s.temperature == TEMP_MIN  # clamped
    s = run(s, make_step("control_ac", action="off"))
    ok, _, missing = execute(s, make_step("control_ac", action="warmer"))
    assert not ok and str(missing[0]) == "ac_on"
    s = replace(s, temperature=TEMP_MAX, ac_power="on")
    assert run(s, make_step("control_ac", action="warmer")).temperature == TEMP_MAX
    s = run(DOMAIN.initial_state(), make_step("move_to", target="kettle"), make_step("pour_water"),
            make_step("move_to", target="table_2"), make_step("place", target="table_2"))
    assert s.held is None and s.served_count("water", "table_2") == 1
    s = run(s, make_step("move_to", target="mop_station"), make_step("take_mop"))
    ok, _, missing = execute(replace(s, place="towel_rack"), make_step("put_back"))
    assert not ok and missing[0].value == "mop_station"
    ok, _, missing = execute(s, make_step("grab_milk"))
    assert not ok
    assert run(s, make_step("put_back")).held is None
    assert run(s, make_step("say", text="hello")) == s


def test_goal_parsing():
    g = parse_goal(DOMAIN, {"predicate": "served", "item": "milk", "target": "table_3"})
    assert g == Goal("served", item="milk", target="table_3") and g.to_dict()["item"] == "milk"
    assert parse_goal(DOMAIN, g) == g
    bad = [
        {"predicate": "happy"}, {"state": "on"}, "lights off",
        {"predicate": "served", "item": "tea", "target": "table_3"},
        {"predicate": "served", "item": "milk", "target": "table_33"},
        {"predicate": "served", "item": "milk"},
        {"predicate": "lights", "state": "dim"},
        {"predicate": "curtains", "state": "on"},
        {"predicate": "ac", "change": "freeze"},
        {"predicate": "table_clean", "target": "bar"},
        {"predicate": "lights", "state": "on", "target": "table_1"},
    ]
    for goal in bad:
        with pytest.raises(BadInput):
            parse_goal(DOMAIN, goal)
    with pytest.raises(BadInput):
        parse_goals(DOMAIN, {"predicate": "lights", "state": "on"})


def test_goal_evaluation_with_multiplicity_and_ac():
    goals = parse_goals(DOMAIN, [{"predicate": "served", "item": "coffee", "target": "table_1"}] * 3
                        + [{"predicate": "ac", "change": c} for c in ("cooler", "warmer", "on", "off")])
    s = CafeState(temperature=23, ac_initial=("on", 24))
    s = s.with_served("coffee", "table_1").with_served("coffee", "table_1").with_served("milk", "table_1")
    assert goals_met(goals, s) == [True, True, False, True, False, True, False]
    off = replace(s, ac_power="off")
    assert goals_met(goals, off)[3:] == [False, False, False, True]
    warm = replace(s, temperature=25)
    assert goals_met(goals, warm)[3:] == [False, True, True, False]
    clean = parse_goals(DOMAIN, [{"predicate": p, "target": "table_2"}
                                 for p in ("table_clean", "floor_clean", "chairs_straight")])
    dirty = CafeState(dirty_tables=frozenset({"table_2"}), spills=frozenset({"table_2"}),
                      misplaced_chairs=frozenset({"table_2"}))
    assert goals_met(clean, dirty) == [False, False, False] and goals_met(clean, CafeState()) == [True, True, True]


def test_functions_reject_a_setup_dict_in_place_of_a_state():
    from meia.domain import oracle_plan, score_plan, validate_plan

    for fn in (lambda: validate_plan(DOMAIN, {"lights": "on"}, []), lambda: oracle_plan(DOMAIN, {}, []),
               lambda: score_plan(DOMAIN, {}, [], [])):
        with pytest.raises(BadInput, match="CafeState"):
            fn()
