"""Each skill has a measurable effect in the physics world; failures come with reasons."""

import math

import numpy as np
import pytest

from meia.control.skills import AT_DISTANCE, SkillRunner
from meia.sim.goals import check_goals, items_on_table
from meia.sim.world import CafeWorld


@pytest.fixture()
def cafe(memory_copy):
    worlds = []

    def make(setup=None):
        w = CafeWorld(0)
        w.set_up(setup or {})
        worlds.append(w)
        return w, SkillRunner(w.robot_io(), memory_copy)

    yield make
    for w in worlds:
        w.close()


def run(sr, *steps):
    out = []
    for skill, args in steps:
        res = sr.run(skill, args)
        assert res.ok, f"{skill}{args}: {res.reason}"
        out.append(res)
    return out


def near(world, name, tol=AT_DISTANCE):
    lo, hi = world.aabb(name)
    x, y, _ = world.robot.pose
    return math.hypot(max(lo[0] - x, 0, x - hi[0]), max(lo[1] - y, 0, y - hi[1])) <= tol


def test_move_to_stands_next_to_the_target(cafe):
    w, sr = cafe()
    before = w.robot.path_length_m
    (res,) = run(sr, ("move_to", {"target": "table_7"}))
    assert near(w, "table_7") and res.data["length_m"] > 3 and w.robot.path_length_m > before


@pytest.mark.parametrize("skill,station,item", [
    ("make_coffee", "coffee_machine", "coffee"), ("pour_water", "kettle", "water"),
    ("grab_bread", "bread_cabinet", "bread"), ("grab_milk", "milk_station", "milk"),
])
def test_producers_make_and_hold_an_item_that_is_then_served(cafe, skill, station, item):
    w, sr = cafe()
    run(sr, ("move_to", {"target": station}), (skill, {}))
    assert w.held is not None and w.objects[w.held].attrs["item"] == item
    held = w.held
    p0 = w.position(held)
    run(sr, ("move_to", {"target": "table_3"}))
    assert np.linalg.norm(w.position(held)[:2] - p0[:2]) > 3  # carried across the room
    assert items_on_table(w, "table_3")[item] == 0
    run(sr, ("place", {"target": "table_3"}))
    assert w.held is None and items_on_table(w, "table_3")[item] == 1


def test_a_long_item_placed_on_a_set_table_rests_wholly_on_its_top(cafe):
    """table_1 holds two place settings; with a coffee served first, the free top left is narrow. The bread
    (18 cm long, seen cut by the image's edge at the cabinet unless the head re-aims) must be set down where
    all of it rests on the top, clear of the cups and the menu stand: before, it overhung and fell."""
    w, sr = cafe()
    run(sr, ("move_to", {"target": "coffee_machine"}), ("make_coffee", {}), ("move_to", {"target": "table_1"}),
        ("place", {"target": "table_1"}), ("move_to", {"target": "bread_cabinet"}), ("grab_bread", {}))
    bread = w.held
    run(sr, ("move_to", {"target": "table_1"}), ("place", {"target": "table_1"}))
    counts = items_on_table(w, "table_1")
    assert w.held is None and counts["coffee"] == 1 and counts["bread"] == 1
    (lo, hi), (tlo, thi) = w.aabb(bread), w.aabb("table_1")
    over = max(tlo[0] - lo[0], hi[0] - thi[0], tlo[1] - lo[1], hi[1] - thi[1])
    assert over < 0.01, f"the bread overhangs the edge by {over:.3f} m"
    assert abs(lo[2] - thi[2]) < 0.02  # lying flat on the top, not tipped onto the cutlery


def test_towel_wipes_the_dirt_off_and_goes_back(cafe):
    w, sr = cafe({"dirty_tables": ["table_6"]})
    goal = [{"predicate": "table_clean", "target": "table_6"}]
    assert check_goals(w, goal) == [False]
    run(sr, ("move_to", {"target": "towel_rack"}), ("take_towel", {}))
    assert w.held == "towel"
    run(sr, ("move_to", {"target": "table_6"}), ("wipe_table", {"target": "table_6"}))
    assert check_goals(w, goal) == [True]
    run(sr, ("move_to", {"target": "towel_rack"}), ("put_back", {}))
    assert w.held is None and near(w, "towel_rack") and np.linalg.norm(w.position("towel")[:2] - np.array([0.22, 9.6])) < 0.5


def test_mop_removes_the_spill(cafe):
    w, sr = cafe({"spills_near": ["table_8"]})
    goal = [{"predicate": "floor_clean", "target": "table_8"}]
    assert check_goals(w, goal) == [False]
    run(sr, ("move_to", {"target": "mop_station"}), ("take_mop", {}), ("move_to", {"target": "table_8"}),
        ("mop_floor", {"target": "table_8"}))
    assert check_goals(w, goal) == [True]
    run(sr, ("move_to", {"target": "mop_station"}), ("put_back", {}))
    assert w.held is None


def test_a_floor_mess_the_robot_stands_over_is_not_called_gone(cafe):
    """After a mop pass the robot may stand over the spill, which its cameras then cannot see: not seeing it
    there says nothing (bench_skills, seed 1, table_9: the spill was called removed and stayed). The check
    after a pass steps back and looks again; a spill that really went is called gone."""
    from meia.control.skills import VIEW_BACK_M

    w, sr = cafe({"spills_near": ["table_8"]})
    run(sr, ("move_to", {"target": "mop_station"}), ("take_mop", {}), ("move_to", {"target": "table_8"}))
    spill = next(n for n in w.objects if n.startswith("spill_"))
    (lo, hi) = w.aabb(spill)
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 8), np.linspace(lo[1], hi[1], 8))
    pts = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, hi[2])], axis=1)  # what a view had seen of it
    c = pts.mean(axis=0)
    w.robot.set_base_pose(float(c[0]), float(c[1]), -math.pi / 2)  # right over it
    assert sr._seen_at(spill, pts) == {}  # from here no look shows it: the old check called it gone
    still, gone = sr._after_pass(spill, pts)
    assert not gone and still is not None, "a spill under the robot was called gone"
    x, y, _ = w.robot.pose
    assert math.hypot(x - c[0], y - c[1]) >= VIEW_BACK_M - 0.05  # it stepped back to see it
    w.remove_object(spill)
    w.robot.set_base_pose(float(c[0]), float(c[1]), -math.pi / 2)
    still, gone = sr._after_pass(spill, pts)
    assert gone and still is None


def test_a_mess_hidden_behind_seated_guests_is_found_by_walking_round_the_table(cafe):
    """Garbage on the far side of table_1, two guests seated at it: from where the robot first stands the table
    and the guests hide it (before, it looked from one more spot, saw nothing and called the floor clean)."""
    from meia.sim import guests as G

    w, sr = cafe()
    G.seated_group(w, "table_1", 2, "regular")
    name = w.make_spill("table_1", kind="garbage")
    run(sr, ("move_to", {"target": "mop_station"}), ("take_mop", {}), ("move_to", {"target": "table_1"}))
    (res,) = run(sr, ("mop_floor", {"target": "table_1"}))
    assert res.data["removed"] == [name] and name not in w.objects


@pytest.mark.slow
@pytest.mark.parametrize("table", ["table_10", "table_6", "table_3"])
def test_chairs_are_carried_back_to_their_places(cafe, monkeypatch, table):
    w, sr = cafe({"misplaced_chairs_at": [table]})
    assert not w.chairs_straight(table)
    before = {c: w.position(c)[:2].copy() for c in w.chairs_of(table)}
    misplaced = sorted(c for c in w.chairs_of(table)
                       if math.dist(before[c], w.objects[c].attrs["home"][:2]) > 0.1)
    assert len(misplaced) == 2
    # no teleporting: the chair moves only while the hand holds it, along with the base
    monkeypatch.setattr(w, "straighten_chair", lambda name: pytest.fail("chair teleported home"))
    carried = {}
    carry = w.robot._carry

    def spy():
        carry()
        g = w.robot.grip
        if g is not None:
            carried.setdefault(g.name, []).append(w.position(g.name)[:2].copy())

    monkeypatch.setattr(w.robot, "_carry", spy)
    _, res = run(sr, ("move_to", {"target": table}), ("straighten_chair", {"target": table}))
    assert w.chairs_straight(table)
    assert set(misplaced) <= set(res.data["moved"])  # (a straight chair seen askew may be moved too)
    assert w.held is None and w.robot.grip is None
    for c in misplaced:
        path = np.array([before[c]] + carried[c] + [w.position(c)[:2]])
        assert len(carried[c]) >= 4, f"{c} was not carried"
        assert np.max(np.linalg.norm(np.diff(path, axis=0), axis=1)) < 0.1, f"{c} jumped"


def test_ac_panel_buttons_are_found_in_the_image_and_pressed(cafe):
    w, sr = cafe({"ac": {"power": "on", "temperature": 25}})
    run(sr, ("move_to", {"target": "ac_panel"}))
    (res,) = run(sr, ("control_ac", {"action": "cooler"}))
    assert res.data["pressed"] == ["ac_button_temp_down"] and w.devices.ac.temperature == 24
    run(sr, ("control_ac", {"action": "warmer"}), ("control_ac", {"action": "warmer"}))
    assert w.devices.ac.temperature == 26
    run(sr, ("control_ac", {"action": "off"}))
    assert w.devices.ac.power == "off"
    (res,) = run(sr, ("control_ac", {"action": "on"}))
    assert w.devices.ac.power == "on" and res.data["pressed"] == ["ac_button_power"]


def test_lights_and_curtains_switch(cafe):
    w, sr = cafe({"lights": "on", "curtains": "open"})
    run(sr, ("move_to", {"target": "light_switch"}), ("control_lights", {"state": "off"}))
    assert w.devices.lights == "off"
    _, res = run(sr, ("move_to", {"target": "curtains"}), ("control_curtains", {"state": "closed"}))
    assert w.devices.curtains_cover_windows() > 0.9
    assert res.data["seen"] == "closed"  # the robot looked and saw them close (so it need not re-plan)


def test_say_shows_on_the_display(cafe):
    w, sr = cafe()
    run(sr, ("say", {"text": "Your coffee is on its way."}))
    assert w.robot.speech_log[-1]["text"] == "Your coffee is on its way."


def test_failing_skills_give_reasons(cafe):
    w, sr = cafe()
    assert "not at coffee_machine" in sr.run("make_coffee", {}).reason
    assert "not at ac_panel" in sr.run("control_ac", {"action": "cooler"}).reason
    assert "not in memory" in sr.run("move_to", {"target": "unicorn_1"}).reason
    run(sr, ("move_to", {"target": "kettle"}), ("pour_water", {}))
    assert "hand full" in sr.run("pour_water", {}).reason
    assert "not at table_1" in sr.run("wipe_table", {"target": "table_1"}).reason
    assert "not holding a tool" in sr.run("put_back", {}).reason


def test_ac_state_is_read_from_the_panel_image_in_the_dark(cafe):
    from meia.control.skills import display_is_off

    w, sr = cafe({"lights": "off", "ac": {"power": "on", "temperature": 26}})
    run(sr, ("move_to", {"target": "ac_panel"}))
    obs = w.robot.observe("head")
    ids = w.objects["ac_display"].id, w.objects["ac_panel"].id
    assert not display_is_off(obs, *ids)
    (res,) = run(sr, ("control_ac", {"action": "cooler"}))
    assert res.data["pressed"] == ["ac_button_temp_down"] and w.devices.ac.as_dict()["temperature"] == 25
    w.devices.press("ac_button_power")
    assert display_is_off(w.robot.observe("head"), *ids)
