"""One vocabulary: the simulator uses the domain's names and numbers (the same objects), and they cannot drift."""

import inspect
import subprocess
import sys

import pytest

import meia.domain as domain
from meia.domain import vocabulary as V
from meia.domain import CafeDomain, oracle_plan, parse_goal, state_from_setup
from meia.errors import BadInput


def test_the_domain_exports_the_vocabulary_objects_themselves():
    from meia.domain import goals, state

    for name in ("STATIONS", "FOOD", "TOOLS", "HELD_ITEMS", "SOURCE", "SETUP_KEYS", "TEMP_MIN", "TEMP_MAX", "PREDICATES",
                 "AC_CHANGES", "NEAR_TABLE_RADIUS_M", "PREDICATE_ARGS", "DEFAULT_TABLES"):
        assert getattr(domain, name) is getattr(V, name), name
    assert state.STATIONS is V.STATIONS and state.SETUP_KEYS is V.SETUP_KEYS and state.FOOD is V.FOOD
    assert goals.PREDICATES is V.PREDICATES and goals.AC_CHANGES is V.AC_CHANGES
    assert set(V.__all__) <= set(dir(V))


def test_predicate_specs_are_consistent():
    assert set(V.PREDICATES) == {"served", "lights", "curtains", "ac", "table_clean", "floor_clean", "chairs_straight"}
    for pred, args in V.PREDICATE_ARGS.items():
        assert V.PREDICATES[pred] == tuple(args)
        for allowed in args.values():
            assert allowed == V.TABLE or (isinstance(allowed, tuple) and all(isinstance(a, str) for a in allowed))
    assert V.SETUP_KEYS == V.MESS_SETUP_KEYS + ("lights", "curtains", "ac") and "garbage_near" in V.SETUP_KEYS
    assert domain.AC_ACTIONS == V.AC_CHANGES  # control_ac's actions are the ac goal's changes
    assert set(V.SOURCE) == set(V.HELD_ITEMS) and all(station in V.STATIONS for _, station in V.SOURCE.values())


def test_sim_names_are_the_domain_objects():
    from meia.sim import goals as sim_goals
    from meia.sim import layout, world

    assert layout.STATIONS is V.STATIONS
    assert world.SETUP_KEYS is V.SETUP_KEYS
    assert not hasattr(sim_goals, "PREDICATES")  # the predicates are the domain's only
    assert sim_goals.parse_goals is domain.parse_goals
    assert inspect.signature(sim_goals.floor_clean).parameters["radius"].default == V.NEAR_TABLE_RADIUS_M
    assert tuple(t.name for t in layout.table_specs()) == V.DEFAULT_TABLES == CafeDomain.default().tables


def test_devices_items_dispensers_and_ac_range_equal_the_domain():
    # meia.sim.devices keeps its own ITEMS / AC_MIN / AC_MAX; these pins stop them drifting from the domain
    from meia.sim import devices

    assert devices.ITEMS == V.FOOD
    assert (devices.AC_MIN, devices.AC_MAX) == (V.TEMP_MIN, V.TEMP_MAX)
    assert devices.DISPENSERS == {station: item for item, (_, station) in V.SOURCE.items() if item in V.FOOD}
    assert devices.ACState().as_dict()["power"] == V.DEFAULT_AC_POWER and set(devices.LIGHTING) == set(V.ON_OFF)


def test_domain_does_not_import_sim():
    code = "import sys, meia.domain, meia.data.cases; bad = [m for m in sys.modules if m.startswith('meia.sim')]; print(bad)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_domain_takes_garbage_near_as_a_floor_mess():
    d = CafeDomain.default(12)
    s = state_from_setup(d, {"garbage_near": ["table_2"], "spills_near": ["table_5"]})
    assert s.spills == {"table_2", "table_5"}
    goal = parse_goal(d, {"predicate": "floor_clean", "target": "table_2"})
    assert not goal.holds(s)
    plan = oracle_plan(d, s, [goal.to_dict()])
    assert [(p["skill"], p.get("args", {}).get("target")) for p in plan][-1] == ("mop_floor", "table_2")
    with pytest.raises(BadInput, match="garbage_near.*'table_99'"):
        state_from_setup(d, {"garbage_near": ["table_99"]})


def test_sim_set_up_takes_garbage_near_and_the_domain_ac_range(fresh_world):
    from meia.sim.goals import check_goals

    w = fresh_world
    w.set_up({"garbage_near": ["table_6"], "ac": {"power": "on", "temperature": V.TEMP_MAX}})
    assert [o["table"] for o in w.anomalies() if o["kind"] == "garbage"] == ["table_6"]
    assert check_goals(w, [{"predicate": "floor_clean", "target": "table_6"}]) == [False]
    w.set_up({"ac": {"temperature": V.TEMP_MIN}})
    assert w.devices.ac.temperature == V.TEMP_MIN
    for bad, match in [({"ac": {"temperature": V.TEMP_MAX + 1}}, f"{V.TEMP_MIN}..{V.TEMP_MAX}"),
                       ({"ac": {"temperature": V.TEMP_MIN - 1}}, "temperature"),
                       ({"ac": {"power": "dim"}}, "'dim'"), ({"curtains": "ajar"}, "'ajar'"),
                       ({"ac": {"colour": "red"}}, "power, temperature"), ({"garbage_near": ["table_42"]}, "'table_42'")]:
        with pytest.raises(BadInput, match=match):
            w.set_up(bad)


@pytest.mark.parametrize("goal", [
    {"predicate": "levitate"},
    {"predicate": "served", "item": "tea", "target": "table_1"},
    {"predicate": "served", "item": "coffee", "target": "table_77"},
    {"predicate": "served", "item": "coffee"},
    {"predicate": "lights", "state": "dim", "colour": "blue"},
    {"predicate": ["lights"]},
    "served",
])
def test_sim_goal_checks_reject_what_the_domain_rejects_with_its_message(world, goal):
    from meia.sim.goals import check_goals

    with pytest.raises(BadInput) as domain_error:
        parse_goal(CafeDomain(list(world.tables)), goal)
    with pytest.raises(BadInput) as sim_error:
        check_goals(world, [goal])
    assert str(sim_error.value) == str(domain_error.value) and "\n" not in str(sim_error.value)
