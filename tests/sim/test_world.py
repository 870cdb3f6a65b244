"""The cafe: size, categories, determinism, add/remove, bad input."""

import numpy as np
import pytest

from meia.errors import BadInput
from meia.sim.layout import CATEGORIES, STATIONS
from meia.sim.world import CafeWorld


def test_cafe_has_about_800_objects_in_13_categories(world):
    assert 700 <= len(world.objects) <= 900
    cats = set(world.categories())
    assert len(cats) >= 13 and set(CATEGORIES) <= cats
    tables = world.table_names()
    assert len(tables) >= 10 and tables[:2] == ["table_1", "table_2"]
    assert {t.seats for t in world.tables.values()} == {2, 4, 6}
    for name in STATIONS:
        assert name in world.objects, name
    for t in tables:
        assert len(world.chairs_of(t)) == world.tables[t].seats


def test_room_is_about_20_by_14_metres(world):
    lo, hi = world.aabb("floor")
    assert 19.5 <= hi[0] - lo[0] <= 21 and 13.5 <= hi[1] - lo[1] <= 15


def _snapshot(w):
    return [(o.name, o.category, tuple(np.round(w.position(o.name), 6))) for o in w.objects.values()]


def test_same_seed_same_objects_and_images():
    a, b = CafeWorld(3), CafeWorld(3)
    try:
        assert _snapshot(a) == _snapshot(b)
        for w in (a, b):
            w.move_robot(6.5, 4.6, 0.3)
        oa, ob = a.robot.observe("head"), b.robot.observe("head")
        assert np.array_equal(oa.rgb, ob.rgb)
        assert np.array_equal(oa.depth, ob.depth)
        assert np.array_equal(oa.segmentation, ob.segmentation)
    finally:
        a.close()
        b.close()


def test_different_seed_moves_movable_things_only():
    a, b = CafeWorld(0), CafeWorld(1)
    try:
        movable = [n for n, o in a.objects.items() if o.kind == "movable" and n in b.objects]
        moved = [n for n in movable if np.linalg.norm(a.position(n) - b.position(n)) > 1e-4]
        assert len(moved) > 0.5 * len(movable)
        for t in a.table_names() + ["bar", "coffee_machine", "ac_panel"]:
            assert np.allclose(a.position(t), b.position(t))
    finally:
        a.close()
        b.close()


def test_add_and_remove_catalogue_object(fresh_world):
    w = fresh_world
    t = w.tables["table_1"]
    obj = w.add_object("teapot", (t.center[0], t.center[1] - 0.2, t.height))
    assert obj.name == "teapot_1" and w.describe_id(obj.id) == ("teapot_1", "teapot")
    assert "affordance" in obj.attrs
    w.move_robot(t.center[0], t.center[1] - 1.3, np.pi / 2)
    assert obj.id in np.unique(w.robot.observe("head").segmentation)
    w.remove_object("teapot_1")
    assert "teapot_1" not in w.objects and w.describe_id(obj.id) is None
    assert obj.id not in np.unique(w.robot.observe("head").segmentation)


@pytest.mark.parametrize("bad", [-1, 2**32, 1.5, "x", True])
def test_bad_seed_is_named(bad):
    with pytest.raises(BadInput, match="bad seed"):
        CafeWorld(bad)


def test_unknown_names_are_named(world):
    with pytest.raises(BadInput, match="'coffe_machine'.*coffee_machine"):
        world.object("coffe_machine")
    with pytest.raises(BadInput, match="'table_99'"):
        world.check_table("table_99")
    with pytest.raises(BadInput, match="unknown category 'unicorn'|'unicorn'"):
        world.add_object("unicorn", (1, 1, 0))
    with pytest.raises(BadInput, match="'kitchen_sink'"):
        world.devices.dispense("kitchen_sink")


def test_bad_setup_is_named(fresh_world):
    with pytest.raises(BadInput, match="'dirty_chairs'"):
        fresh_world.set_up({"dirty_chairs": ["table_1"]})
    with pytest.raises(BadInput, match="'table_42'"):
        fresh_world.set_up({"spills_near": ["table_42"]})
    with pytest.raises(BadInput, match="'dim'"):
        fresh_world.set_up({"lights": "dim"})
    with pytest.raises(BadInput, match="temperature"):
        fresh_world.set_up({"ac": {"temperature": 99}})
