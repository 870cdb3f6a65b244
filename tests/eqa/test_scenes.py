"""EQA scenes: generated from a seed or built from a file's objects, on table tops, clear of the setting, at rest."""

from __future__ import annotations

import copy

import pytest

from meia.errors import BadInput
from meia.sim import scenes as S
from meia.sim.catalogue import ADDABLE


def test_base_overlap_is_what_the_default_cafe_holds():
    # the brief's list, not the module's: book on the shelves, the table decoration
    assert set(S.BASE_OVERLAP) == {"book", "candle", "salt_shaker", "sugar_bowl", "vase"}
    assert {"knife", "fork", "napkin", "glass", "cup", "ac_unit", "towel"} <= S.base_things()
    assert len(S.base_objects_of("vase")) >= 5 and all(o["table"] for o in S.base_objects_of("vase"))
    assert not set(S.addable_on_tables()) & set(S.BASE_OVERLAP)
    assert all("table" in ADDABLE[c].surfaces for c in S.addable_on_tables())


@pytest.mark.parametrize("seed", [0, 1, 17, 4242])
def test_generated_objects_are_seeded_distinct_and_on_free_table_tops(seed):
    objs = S.generate_objects(seed)
    assert objs == S.generate_objects(seed)
    assert len(objs) == 10 and len({o["category"] for o in objs}) == 10
    per_table = {}
    for o in objs:
        per_table[o["table"]] = per_table.get(o["table"], 0) + 1
        assert o["name"] == f"{o['category']}_1" and o["category"] in S.addable_on_tables()
        t = S.tables()[o["table"]]
        assert o["position"][2] == pytest.approx(t.height)
    assert sorted(per_table.values()) == [1, 1, 2, 2, 2, 2]
    # the generated scene passes the strict validation (footprint inside the top, no overlap, gap 0)
    assert S.validate_scene({"id": "s", "objects": objs})["objects"] == [dict(o, yaw=float(o["yaw"])) for o in objs]


def test_different_seeds_give_different_scenes():
    assert S.generate_objects(0) != S.generate_objects(1)


def _scene():
    return {"id": "s", "seed": 0, "objects": copy.deepcopy(S.generate_objects(0))}


@pytest.mark.parametrize("edit,needle", [
    (lambda o: o.update(category="unicorn"), "unknown addable category 'unicorn'"),
    (lambda o: o.update(category="umbrella"), "does not stand on a table"),
    (lambda o: o.update(table="table_99"), "no table 'table_99'"),
    (lambda o: o.update(position=[o["position"][0], o["position"][1], 1.2]), "is not on the top"),
    (lambda o: o.update(position=[0.5, 0.5, 0.75]), "overhangs the edge"),
    (lambda o: o.update(position=[o["position"][0], o["position"][1]]), "position must be [x, y, z]"),
    (lambda o: o.update(name="vase_1"), "already taken"),
    (lambda o: o.pop("table"), "missing table"),
])
def test_bad_scene_objects_are_refused_with_a_clear_message(edit, needle):
    sc = _scene()
    edit(sc["objects"][0])
    with pytest.raises(BadInput) as exc:
        S.validate_scene(sc)
    assert needle in str(exc.value)


def test_an_object_on_the_tables_own_setting_is_refused():
    plate = next(s for s in S._base_layout()[0] if s.name.startswith("plate_") and s.table == "table_4")
    sc = {"id": "s", "objects": [{"name": "teapot_1", "category": "teapot", "table": "table_4",
                                  "position": [plate.position[0], plate.position[1], 0.75]}]}
    with pytest.raises(BadInput, match="overlaps something already on table_4"):
        S.validate_scene(sc)


def test_a_scene_needs_objects_or_a_seed():
    with pytest.raises(BadInput, match="neither objects nor a seed"):
        S.validate_scene({"id": "x"})
    with pytest.raises(BadInput, match="bad seed"):
        S.validate_scene({"id": "x", "seed": -1})


def test_build_from_objects_and_from_seed_in_one_world(cafe):
    base_count = len(cafe.objects)
    sc = _scene()
    w = S.build_scene(sc, world=cafe, settle=True)
    try:
        assert len(w.objects) == base_count + 10
        for o in sc["objects"]:
            assert w.objects[o["name"]].category == o["category"]
            assert list(w.position(o["name"])) == pytest.approx(o["position"], abs=1e-6)
        # the base cafe's own vases are still there: answers count them
        assert sum(1 for n in w.objects if S.name_prefix(n) == "vase") == len(S.base_objects_of("vase"))
    finally:
        S.clear_scene(cafe)
    assert len(cafe.objects) == base_count
    w = S.build_scene(7, world=cafe)  # a bare seed: generated
    try:
        assert [o["name"] for o in w.scene["objects"]] == [o["name"] for o in S.generate_objects(7)]
        assert all(n in w.objects for n in (o["name"] for o in S.generate_objects(7)))
    finally:
        S.clear_scene(cafe)


def test_generated_objects_rest_where_placed_and_a_loose_one_does_not(cafe):
    w = S.build_scene(3, world=cafe)
    try:
        names = [o["name"] for o in w.scene["objects"]]
        before = {n: list(w.position(n)) for n in names}
        drift = S.settle_drift(w, names)
        assert max(drift.values()) < 0.002, drift
        assert {n: list(w.position(n)) for n in names} == before  # put back exactly
        t = w.tables["table_2"]
        w.add_object("teapot", (t.center[0] + t.size[0] / 2 + 0.03, t.center[1], t.height), name="teapot_edge")
        assert S.settle_drift(w, ["teapot_edge"])["teapot_edge"] > 0.1  # half off the edge: it falls
    finally:
        S.clear_scene(cafe)


def test_views_find_each_object_from_a_reachable_pose(cafe):
    floor = S.StandingFloor(cafe)
    assert floor.ok(2.0, 1.0) and not floor.ok(4.5, 3.0)  # the start pose; the middle of table_1
    w = S.build_scene(0, world=cafe)
    try:
        names = [o["name"] for o in w.scene["objects"]][:3]
        pose0 = w.robot.pose
        views = S.object_views(w, names, floor, max_tries=4)
        assert w.robot.pose == pytest.approx(pose0)
        for n in names:
            v = views[n]
            assert v["visible"] and v["pixels"] >= 20 and floor.ok(v["pose"][0], v["pose"][1]), (n, v)
    finally:
        S.clear_scene(cafe)


def test_a_thin_object_between_cell_centres_still_has_a_footprint():
    # a part 8 mm deep with its centre halfway between two rows of 1 cm cell centres covers no centre; it
    # must still get a cell to be checked on (and a thermometer there is accepted on a free spot)
    top = S.TableTop(S.tables()["table_4"], pad=0.0)
    free = [(float(top.X[r, c]), float(top.Y[r, c])) for r, c in zip(*((top.inside & ~top.taken)).nonzero())]
    x, y = free[len(free) // 2]
    rs, cs, cells = top.footprint("box", 0.02, 0.008, x + 0.002, y + 0.005, 0.0)
    assert cells.sum() == 1
    assert not S._footprint(top.X[rs, cs], top.Y[rs, cs], "box", 0.02, 0.008, x + 0.002, y + 0.005, 0.0).any()
    assert top.fits("thermometer", x + 0.002, y + 0.005, 0.0)[0]
