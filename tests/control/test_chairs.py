"""Chair geometry of `straighten_chair`: pose from seen points, and when a view is good enough to trust.

Points are sampled on the surfaces of the simulator's chair model (`meia.sim.layout.chair_parts`: a
0.42 m seat at 0.445-0.495 m, a 0.05 x 0.42 x 0.45 m back at local x = -0.19), as a camera standing
behind the chair sees them: the back's rear face, and the seat's top beyond it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from meia.control.chairs import back_span, chair_pose, pose_error, seat_slots, view_shows_chair
from meia.sim.layout import TableSpec, seat_poses


def _seen_from_behind(pose, keep_y=(-0.21, 0.21), n=3000, seed=0):
    """World points of a chair at `pose` (x, y, yaw) seen from behind; the back only for local y in `keep_y`."""
    rng = np.random.default_rng(seed)
    x, y, yaw = pose
    back = np.column_stack([np.full(n, -0.19 - 0.025), rng.uniform(*keep_y, n), rng.uniform(0.5, 0.94, n)])
    seat = np.column_stack([rng.uniform(-0.16, 0.21, n // 3), rng.uniform(-0.21, 0.21, n // 3), np.full(n // 3, 0.495)])
    local = np.vstack([back, seat])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack([x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1], local[:, 2]])


@pytest.mark.parametrize("pose", [(3.0, 2.0, math.pi / 2), (5.2, 7.1, -math.pi / 2 + 0.6), (1.0, 1.0, 2.5)])
def test_a_whole_back_gives_the_pose_to_a_centimetre(pose):
    pts = _seen_from_behind(pose)
    x, y, yaw = pose
    viewer = (x - 1.2 * math.cos(yaw), y - 1.2 * math.sin(yaw))
    assert view_shows_chair(pts)
    dm, dr = pose_error(chair_pose(pts, viewer, (x + math.cos(yaw), y + math.sin(yaw))), pose)
    assert dm < 0.01 and dr < 0.02


def test_a_back_cut_off_at_one_end_is_not_trusted():
    pose = (3.0, 2.0, math.pi / 2)
    half = _seen_from_behind(pose, keep_y=(-0.21, 0.02))  # the other half hidden (behind another chair)
    n, span = back_span(half)
    assert n > 1000 and span < 0.3
    assert not view_shows_chair(half)
    # the mean of what is seen is off by about a quarter of the back's width: why such views are not used
    x, y, yaw = pose
    dm, _ = pose_error(chair_pose(half, (x, y - 1.2), (x, y + 1.0)), pose)
    assert dm > 0.05
    assert not view_shows_chair(None)


def test_the_robots_seats_are_the_cafes_standard_seats():
    """`seat_slots` (what the robot knows of the cafe's seating) agrees with the layout's un-jittered seats."""
    for seats, size in ((2, (0.7, 0.7)), (4, (1.2, 0.8)), (6, (1.8, 0.9))):
        spec = TableSpec("t", seats, (6.0, 4.0), size)
        want = sorted(seat_poses(spec))
        got = sorted(seat_slots((6.0, 4.0), size, seats))
        assert len(got) == len(want) == seats
        for a, b in zip(got, want):
            dm, dr = pose_error(a, b)
            assert dm < 1e-9 and dr < 1e-9
