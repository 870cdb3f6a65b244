"""Devices change state and show it in the cameras; goal predicates read the world."""

import math

import numpy as np
import pytest

from meia.errors import BadInput
from meia.sim.goals import check_goals, validate_goal


def _look(w, pose, camera="head"):
    w.robot.set_base_pose(*pose)
    return w.robot.observe(camera)


def test_lights_change_what_every_camera_sees(fresh_world):
    w = fresh_world
    pose = (6.5, 4.6, 0.0)
    before = {c: _look(w, pose, c).rgb.astype(float).mean() for c in ("head", "chest", "waist")}
    w.devices.set_lights("off")
    after = {c: _look(w, pose, c).rgb.astype(float).mean() for c in ("head", "chest", "waist")}
    for c in before:
        assert after[c] < 0.7 * before[c], c


def test_curtains_geometry_opens_and_closes(fresh_world):
    w = fresh_world
    pose = (10.0, 2.2, -math.pi / 2)  # facing the south windows
    seg_open = _look(w, pose).segmentation
    curtain_ids = {o.id for o in w.objects.values() if o.name.startswith("curtain_")}
    window_ids = {o.id for o in w.objects.values() if o.name.startswith("window_")}
    share = lambda seg, ids: np.isin(seg, list(ids)).mean()  # noqa: E731
    assert w.devices.curtains_cover_windows() < 0.1
    w.devices.set_curtains("closed")
    seg_closed = _look(w, pose).segmentation
    assert w.devices.curtains_cover_windows() > 0.9
    assert share(seg_closed, window_ids) < 0.5 * share(seg_open, window_ids)
    assert share(seg_closed, curtain_ids) > share(seg_open, curtain_ids) + 0.05
    w.devices.set_curtains("open")
    assert np.array_equal(_look(w, pose).segmentation, seg_open)


def _panel_view(w):
    obs = _look(w, (19.3, 6.4, 0.0))
    mask = obs.segmentation == w.objects["ac_display"].id
    assert mask.sum() > 50
    return obs.rgb[mask].astype(float).mean(axis=0)


def test_ac_panel_buttons_change_state_and_display(fresh_world):
    w = fresh_world
    obs = _look(w, (19.3, 6.4, 0.0))
    for b in ("ac_button_power", "ac_button_temp_up", "ac_button_temp_down", "ac_button_mode"):
        assert (obs.segmentation == w.objects[b].id).sum() > 20, b  # each button separately segmented
    c0 = _panel_view(w)
    t0 = w.devices.ac.temperature
    w.devices.press("ac_button_temp_down")
    w.devices.press("ac_button_temp_down")
    assert w.devices.ac.temperature == t0 - 2
    c1 = _panel_view(w)
    assert np.abs(c1 - c0).max() > 5
    w.devices.press("ac_button_mode")
    assert w.devices.ac.mode == "heat"
    w.devices.press("ac_button_power")
    assert w.devices.ac.power == "off"
    c2 = _panel_view(w)
    assert c2.mean() < 0.5 * c1.mean()
    w.devices.press("ac_button_temp_up")  # ignored while off
    assert w.devices.ac.temperature == t0 - 2
    with pytest.raises(BadInput):
        w.devices.press("ac_unit")


@pytest.mark.parametrize("station,item,pose", [
    ("coffee_machine", "coffee", (3.0, 11.8, math.pi / 2)),
    ("kettle", "water", (4.6, 11.8, math.pi / 2)),
    ("milk_station", "milk", (6.2, 11.8, math.pi / 2)),
    ("bread_cabinet", "bread", (11.0, 12.4, math.pi / 2)),
])
def test_dispensers_make_a_visible_item(fresh_world, station, item, pose):
    w = fresh_world
    name = w.devices.dispense(station)
    assert name.startswith(item + "_") and w.objects[name].attrs["item"] == item
    seg = _look(w, pose).segmentation
    assert (seg == w.objects[name].id).sum() > 10


def test_goal_predicates_false_before_true_after(fresh_world):
    w = fresh_world
    w.set_up({"dirty_tables": ["table_2"], "spills_near": ["table_3"], "garbage_near": ["table_6"],
              "misplaced_chairs_at": ["table_4"], "lights": "on", "curtains": "open", "ac": {"power": "on", "temperature": 25}})
    goals = [
        {"predicate": "served", "item": "coffee", "target": "table_5"},
        {"predicate": "served", "item": "coffee", "target": "table_5"},
        {"predicate": "served", "item": "coffee", "target": "table_5"},
        {"predicate": "lights", "state": "off"},
        {"predicate": "curtains", "state": "closed"},
        {"predicate": "ac", "change": "cooler"},
        {"predicate": "table_clean", "target": "table_2"},
        {"predicate": "floor_clean", "target": "table_3"},
        {"predicate": "floor_clean", "target": "table_6"},
        {"predicate": "chairs_straight", "target": "table_4"},
    ]
    assert check_goals(w, goals) == [False] * len(goals)
    t = w.tables["table_5"]
    for k in range(2):  # two coffees meet two of the three identical goals
        name = w.devices.dispense("coffee_machine")
        w.client.resetBasePositionAndOrientation(w.objects[name].body, [t.center[0] - 0.3 + 0.3 * k, t.center[1], t.height], [0, 0, 0, 1])
    w.step(60)
    assert check_goals(w, goals[:3]) == [True, True, False]
    name = w.devices.dispense("coffee_machine")
    w.client.resetBasePositionAndOrientation(w.objects[name].body, [t.center[0] + 0.3, t.center[1], t.height], [0, 0, 0, 1])
    w.devices.set_lights("off")
    w.devices.set_curtains("closed")
    w.devices.press("ac_button_temp_down")
    for o in [o.name for o in w.objects.values() if o.kind in ("dirt", "spill", "garbage")]:
        w.remove_object(o)
    for c in w.chairs_of("table_4"):
        w.straighten_chair(c)
    w.step(60)
    assert check_goals(w, goals) == [True] * len(goals)


def test_ac_goals_on_off_warmer(fresh_world):
    w = fresh_world
    w.set_up({"ac": {"power": "off", "temperature": 22}})
    assert check_goals(w, [{"predicate": "ac", "change": "on"}, {"predicate": "ac", "change": "off"},
                           {"predicate": "ac", "change": "warmer"}]) == [False, True, False]
    w.devices.press("ac_button_power")
    w.devices.press("ac_button_temp_up")
    assert check_goals(w, [{"predicate": "ac", "change": "on"}, {"predicate": "ac", "change": "warmer"},
                           {"predicate": "ac", "change": "cooler"}]) == [True, True, False]


def test_a_held_item_is_not_served(fresh_world):
    w = fresh_world
    t = w.tables["table_1"]
    name = w.devices.dispense("coffee_machine")
    w.client.resetBasePositionAndOrientation(w.objects[name].body, [t.center[0], t.center[1], t.height], [0, 0, 0, 1])
    goal = [{"predicate": "served", "item": "coffee", "target": "table_1"}]
    assert check_goals(w, goal) == [True]
    w.held = name
    assert check_goals(w, goal) == [False]


@pytest.mark.parametrize("goal,match", [
    ({"predicate": "levitate"}, "levitate"),
    ({"predicate": "served", "item": "tea", "target": "table_1"}, "'tea'"),
    ({"predicate": "served", "item": "coffee", "target": "table_77"}, "'table_77'"),
    ({"predicate": "lights", "state": "dim"}, "'dim'"),
    ({"predicate": "ac"}, "change"),
    ("served", "predicate"),
])
def test_bad_goals_are_named(world, goal, match):
    with pytest.raises(BadInput, match=match):
        validate_goal(goal, world.tables)
