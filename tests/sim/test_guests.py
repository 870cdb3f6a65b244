"""Guests as bodies in the cafe: arrival, segmentation labels, following, seating, leaving, table truth."""

import math

import numpy as np
import pytest

from meia.errors import BadInput
from meia.sim import guests as G
from meia.sim import layout as L


def _labels_in_view(world):
    io = world.robot_io()
    seg = io.observe("head").segmentation
    out = {}
    for i in np.unique(seg):
        lab = io.label(int(i))
        if lab is not None and lab[1] == "guest":
            out[lab[0]] = int((seg == i).sum())
    return out


def test_group_arrives_is_seen_labelled_seated_and_leaves(fresh_world):
    w = fresh_world
    before = len(w.objects)
    group = G.arrive(w, 3, ["student", "tourist", "worker"], wish="window")
    assert group.guests == ["guest_1", "guest_2", "guest_3"] and group.wish == "window"
    assert len(w.objects) == before + 3
    rx, ry, _ = w.robot.pose
    for name, x, y in G.positions(w):
        o = w.objects[name]
        assert (o.category, o.kind) == ("guest", "guest")
        assert 0.2 < y < 2.5 and abs(x - 2.0) < 1.6, (name, x, y)  # just inside the door (south wall, x ~ 2)
        assert math.hypot(x - rx, y - ry) >= G.ROBOT_CLEARANCE - 1e-9
        lo, hi = w.aabb(name)
        assert 1.55 <= hi[2] <= 1.85  # standing height
    # the robot drives into the room and turns round to the door: its head segmentation labels the guests
    assert w.move_robot(2.0, 3.4, -math.pi / 2).ok
    seen = _labels_in_view(w)
    assert set(seen) == set(group.guests), seen
    assert all(px > 100 for px in seen.values()), seen
    # seated at table_2 (four seats): each guest on its own chair of that table, facing it, seated height
    chairs = G.seat(w, group, "table_2")
    assert len(set(chairs)) == 3 and set(chairs) <= set(w.chairs_of("table_2"))
    assert group.table == "table_2" and group.chairs == chairs
    t = w.tables["table_2"]
    for name, chair in zip(group.guests, chairs):
        gp, cp = w.position(name), w.position(chair)
        assert np.allclose(gp[:2], cp[:2], atol=1e-6)
        assert abs((w.yaw(name) - w.yaw(chair) + math.pi) % (2 * math.pi) - math.pi) < 1e-6
        lo, hi = w.aabb(name)
        assert 1.25 <= hi[2] <= 1.5, hi
        yaw = w.yaw(name)  # facing the table: its forward axis points at the table's centre line
        assert math.cos(yaw) * (t.center[0] - gp[0]) + math.sin(yaw) * (t.center[1] - gp[1]) > 0.3
    occ = G.occupied(w)
    assert occ["table_2"] == group.guests and all(not v for k, v in occ.items() if k != "table_2")
    assert "table_2" not in G.suitable_tables(w, 2, None)
    with pytest.raises(BadInput, match="free chairs"):
        G.seat(w, G.arrive(w, 2, "student"), "table_2")  # one chair left
    moved = G.seat(w, group, "table_3")  # moving to another table frees the old chairs
    assert set(moved) <= set(w.chairs_of("table_3")) and len(G.free_chairs(w, "table_2")) == 4
    G.leave(w, group)
    assert not any(n in w.objects for n in group.guests)
    assert G.occupied(w)["table_2"] == [] and G.occupied(w)["table_3"] == []


def test_seated_guests_stay_in_the_chair_footprint_and_leave_the_table_ends_free(fresh_world):
    w = fresh_world
    empty, _ = w.nav_grid()
    group = G.arrive(w, 6, "student")
    G.seat(w, group, "table_4")
    res = 0.05
    occ = w.occupancy(res, bounds=w.NAV_BOUNDS)
    occ0 = w.occupancy(res, bounds=w.NAV_BOUNDS, skip=group.guests)
    t = w.tables["table_4"]
    (cx, cy), (tw, td) = t.center, t.size
    x0, y0 = w.NAV_BOUNDS[0][0], w.NAV_BOUNDS[1][0]
    rows, cols = np.nonzero(occ & ~occ0)  # floor cells only a guest covers
    xs, ys = x0 + (cols + 0.5) * res, y0 + (rows + 0.5) * res
    assert len(xs) > 0
    # within the chairs' squares, or (shins, shoes) under the table top
    chairs = [w.position(c) for c in w.chairs_of("table_4")]
    for x, y in zip(xs, ys):
        in_chair = any(abs(x - c[0]) <= 0.21 + 2 * res and abs(y - c[1]) <= 0.21 + 2 * res for c in chairs)
        under = abs(x - cx) <= tw / 2 + res and abs(y - cy) <= td / 2 + res
        assert in_chair or under, (x, y)
    blocked, frame = w.nav_grid()
    for side in (-1, 1):  # the robot can still stand at either end of the table
        r, c = frame.to_cell(cx + side * (tw / 2 + 0.42), cy)
        assert not blocked[r, c] and not empty[r, c]


def test_follow_trails_the_path_outside_furniture(fresh_world):
    w = fresh_world
    group = G.arrive(w, 5, "tourist")
    path = [(2.0, 1.0), (2.0, 4.6), (6.5, 4.6), (6.5, 8.2)]
    placed = G.follow(w, group, path)
    assert [p[0] for p in placed] == group.guests
    free = w.occupancy(0.05, bounds=w.NAV_BOUNDS, skip=group.guests)
    from meia.common.gridpath import GridFrame, inflate

    frame = GridFrame(w.NAV_BOUNDS[0][0], w.NAV_BOUNDS[1][0], 0.05, free.shape)
    grown = inflate(free, G.GUEST_RADIUS - 0.05, 0.05)
    end = np.array(path[-1])
    for name, x, y in placed:
        d = float(np.linalg.norm(np.array([x, y]) - end))
        assert 0.7 <= d <= 2.8, (name, d)
        r, c = frame.to_cell(x, y)
        assert not grown[r, c], (name, x, y)
        assert abs(w.position(name)[0] - x) < 1e-9
    pts = np.array([[x, y] for _, x, y in placed])
    dists = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + np.eye(len(pts)) * 9
    assert dists.min() >= G.GUEST_SPACING - 1e-6
    with pytest.raises(BadInput):
        G.follow(w, group, [])


def test_bad_group_and_deterministic_looks(fresh_world):
    with pytest.raises(BadInput, match="group size"):
        G.arrive(fresh_world, 7, "student")
    with pytest.raises(BadInput, match="profile"):
        G.arrive(fresh_world, 2, ["student"])
    with pytest.raises(BadInput, match="wish"):
        G.arrive(fresh_world, 1, "student", wish="sofa")
    assert G.guest_look(3) == G.guest_look(3) and G.guest_look(3) != G.guest_look(4)
    assert len(G.seated_parts(G.guest_look(1))) <= G.MAX_PARTS and len(G.standing_parts(G.guest_look(1))) <= G.MAX_PARTS


def test_table_features_from_the_layout(world):
    f = G.table_features(world)
    assert {t for t, tags in f.items() if "window" in tags} == {"table_1", "table_2", "table_3", "table_4"}
    assert {t for t, tags in f.items() if "bar" in tags} == {"table_9", "table_10", "table_11"}
    assert {t for t, tags in f.items() if "door" in tags} == {"table_1"}
    assert {t for t, tags in f.items() if "quiet" in tags} == {"table_3", "table_4", "table_7", "table_8", "table_12"}
    assert L.DOOR_X[0] < G.DOOR_INSIDE[0] < L.DOOR_X[1]
