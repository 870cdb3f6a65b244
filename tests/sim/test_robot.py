"""The robot: joints, cameras, precise moves, IK, grasp/suction/release, speech."""

import math

import numpy as np
import pytest

from meia.errors import BadInput
from meia.sim.robot import BODY_JOINTS, HAND_JOINTS
from meia.sim.types import CAMERAS, NO_OBJECT


def test_joint_counts_match_the_paper(world):
    assert len(BODY_JOINTS) == 21 and len(HAND_JOINTS) == 10
    assert set(world.robot.joint_positions()) == set(BODY_JOINTS) | set(HAND_JOINTS)


@pytest.mark.parametrize("size", [(320, 240), (160, 120)])
@pytest.mark.parametrize("camera", CAMERAS)
def test_camera_shapes_and_dtypes(world, camera, size):
    w, h = size
    obs = world.robot.observe(camera, w, h)
    assert obs.rgb.shape == (h, w, 3) and obs.rgb.dtype == np.uint8
    assert obs.depth.shape == (h, w) and obs.depth.dtype == np.float32
    assert np.isfinite(obs.depth).all() and (obs.depth >= 0).all() and (obs.depth > 0).mean() > 0.9
    if camera == "head":
        assert obs.segmentation.shape == (h, w) and obs.segmentation.dtype == np.int32
    else:
        assert obs.segmentation is None
    assert obs.cam_R.shape == (3, 3) and obs.cam_T.shape == (3,)
    assert np.isclose(np.linalg.det(obs.cam_R), -1.0)  # the ginger frame is left-handed
    assert obs.intrinsics.width == w and obs.intrinsics.K.shape == (3, 3)
    assert obs.robot_T.shape == (3,) and obs.robot_euler.shape == (3,)


def test_every_visible_segment_has_a_name(world):
    for pose in [(2.0, 1.0, math.pi / 2), (6.5, 4.6, 0.0), (10.5, 11.6, math.pi), (14.5, 8.1, -math.pi / 2)]:
        world.robot.set_base_pose(*pose)
        seg = world.robot.observe("head").segmentation
        ids = [int(i) for i in np.unique(seg) if i != NO_OBJECT]
        assert len(ids) > 10
        for i in ids:
            name, category = world.describe_id(i)
            assert world.objects[name].id == i and category


def test_depth_matches_known_geometry(world):
    """Facing the east wall from 3 m away, the centre pixel's depth is the distance to the wall."""
    world.robot.set_joint_positions({"neck_pitch": 0.0})
    try:
        world.robot.set_base_pose(17.0, 7.0, 0.0)
        obs = world.robot.observe("head")
        eye, _ = world.robot.camera_pose_world("head")
        h, w = obs.depth.shape
        assert obs.depth[h // 2, w // 2] == pytest.approx(20.0 - eye[0], abs=0.02)
        assert world.describe_id(int(obs.segmentation[h // 2, w // 2]))[0] in ("wall_east", "ac_unit")
    finally:
        world.robot.set_joint_positions({"neck_pitch": 0.25})


@pytest.mark.parametrize("goal", [(6.5, 4.6, 0.0), (14.5, 8.1, -2.0), (4.5, 11.6, math.pi / 2), (19.2, 6.4, 0.0)])
def test_move_reaches_pose_within_1cm_and_1deg(fresh_world, goal):
    res = fresh_world.move_robot(*goal)
    assert res.ok, res.reason
    x, y, yaw = fresh_world.robot.pose
    assert math.hypot(x - goal[0], y - goal[1]) < 0.01
    assert abs((yaw - goal[2] + math.pi) % (2 * math.pi) - math.pi) < math.radians(1)
    assert res.data["length_m"] >= math.hypot(goal[0] - 2.0, goal[1] - 1.0) - 1e-6
    assert fresh_world.robot.path_length_m == pytest.approx(res.data["length_m"])


def test_move_into_an_obstacle_fails_cleanly(fresh_world):
    res = fresh_world.move_robot(4.5, 3.0, 0.0)  # the middle of table_1
    assert not res.ok and "no collision-free path" in res.reason
    assert fresh_world.robot.pose[:2] == pytest.approx((2.0, 1.0), abs=1e-6)
    with pytest.raises(BadInput):
        fresh_world.move_robot(float("nan"), 1.0, 0.0)


def test_drive_stops_at_an_obstacle(fresh_world):
    blocked, frame = fresh_world.nav_grid()

    def free(x, y):
        return not blocked[frame.to_cell(x, y)]

    res = fresh_world.robot.drive_path([(4.5, 1.0), (4.5, 3.0)], is_free=free)
    assert not res.ok and "blocked" in res.reason
    assert fresh_world.robot.pose[1] < 2.5


@pytest.mark.parametrize("arm", ["right", "left"])
def test_ik_reaches_points_within_2cm(fresh_world, arm):
    w = fresh_world
    w.robot.set_base_pose(3.8, 3.0, 0.0)
    side = -1 if arm == "right" else 1
    for dx, dy, z in [(0.45, 0.2, 0.85), (0.5, 0.1, 1.0), (0.6, 0.25, 0.8), (0.4, 0.3, 1.1)]:
        target = np.array([3.8 + dx, 3.0 + side * dy, z])
        res = w.robot.reach(target, arm=arm)
        assert res.ok, res.reason
        assert np.linalg.norm(w.robot.palm_position(arm) - target) < 0.02


def test_ik_out_of_reach_fails_and_restores(fresh_world):
    w = fresh_world
    w.robot.set_base_pose(3.8, 3.0, 0.0)
    before = w.robot.joint_positions()
    res = w.robot.reach([6.0, 3.0, 0.9])
    assert not res.ok and "out of reach" in res.reason
    assert w.robot.joint_positions() == pytest.approx(before, abs=1e-6)


@pytest.mark.parametrize("mode", ["grasp", "suction"])
def test_grasped_object_moves_with_hand_and_falls_when_released(fresh_world, mode):
    w = fresh_world
    w.robot.set_base_pose(3.8, 3.0, 0.0)
    cup = w.add_object("thermos", (4.3, 2.85, 0.75)).name
    assert w.robot.reach(w.center_of(cup)).ok
    assert w.robot.grasp(cup, mode=mode).ok
    fingers = w.robot.joint_positions()["right_index"]
    assert (fingers > 0.3) if mode == "grasp" else (fingers == pytest.approx(0.0))
    assert not w.robot.grasp(cup).ok  # hand full
    p0 = w.position(cup)
    assert w.robot.reach([4.2, 3.0, 1.15]).ok
    w.step(20)
    p1 = w.position(cup)
    assert p1[2] - p0[2] > 0.2  # lifted with the hand
    x, y, yaw = w.robot.pose
    w.robot.set_base_pose(x, y - 0.25, yaw)
    w.step(5)
    assert w.position(cup)[1] - p1[1] == pytest.approx(-0.25, abs=0.02)  # carried by the base
    high = w.position(cup)[2]
    assert w.robot.release().ok
    assert w.position(cup)[2] < high - 0.2  # fell onto the table
    assert w.position(cup)[2] == pytest.approx(0.75, abs=0.03)
    assert not w.robot.release().ok


def test_grasp_needs_the_object_in_reach(fresh_world):
    res = fresh_world.robot.grasp("cup_1")
    assert not res.ok and "reach it first" in res.reason


def test_speech_display_logs_and_shows(fresh_world):
    r = fresh_world.robot
    res = r.say("Welcome! A table for two?")
    assert res.ok and r.speech_log[-1]["text"] == "Welcome! A table for two?"
    assert not r.say("   ").ok
    with pytest.raises(BadInput):
        r.observe("tail")
    with pytest.raises(BadInput):
        r.set_joint_positions({"tail_wag": 1.0})
