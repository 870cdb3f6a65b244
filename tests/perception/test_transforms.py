"""Paper Eqs. 1-6: conventions, round trips and agreement of the 4x4 with the chain."""

import numpy as np
import pytest

from meia.errors import BadInput
from meia.perception.transforms import (
    FLIP_Y, apply_matrix, camera_to_ginger, camera_to_pixel, camera_to_world_matrix, euler_to_matrix,
    ginger_to_camera, ginger_to_world, pixel_to_camera, pixel_to_world, rot_x, rot_y, rot_z,
    valid_depth_mask, world_to_camera_matrix, world_to_ginger, world_to_pixel,
)

from meia.perception.synthetic import K320, extrinsics, render

POSES = [  # (robot x, y, euler (alpha, beta, gamma), camera pitch)
    ((2.0, 3.0), (0.0, 0.0, 0.0), 0.0),
    ((5.5, 1.2), (0.0, 0.0, 0.8), 0.5),
    ((10.0, 7.0), (0.0, 0.0, -2.6), 0.3),
    ((1.0, 12.0), (0.03, -0.02, 3.1), 0.7),
]


def _obs(xy, euler, pitch):
    o = render([], xy, euler[2], pitch=pitch, euler_xy=euler[:2], floor=False)
    return o


def test_euler_order_is_rz_ry_rx():
    a, b, g = 0.3, -0.2, 1.1
    np.testing.assert_allclose(euler_to_matrix((a, b, g)), rot_z(g) @ rot_y(b) @ rot_x(a))
    np.testing.assert_allclose(rot_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rot_y(np.pi / 2) @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(rot_x(np.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-12)


def test_axis_conventions_forward_right_and_up():
    cam_R, cam_T = extrinsics(pitch=0.0, height=1.2, forward=0.0)
    assert np.linalg.det(cam_R) == pytest.approx(-1.0)
    for yaw, fwd, right in ((0.0, [1, 0], [0, -1]), (np.pi / 2, [0, 1], [1, 0])):
        args = (cam_R, cam_T, (0.0, 0.0, yaw), (2.0, 3.0, 0.0))
        M = camera_to_world_matrix(*args)
        centre = apply_matrix(M, pixel_to_camera(K320.cx, K320.cy, 2.0, K320))
        np.testing.assert_allclose(centre, [2 + 2 * fwd[0], 3 + 2 * fwd[1], 1.2], atol=1e-9)
        # a pixel right of the centre lies to the robot's right; a pixel below it lies lower
        right_pt = apply_matrix(M, pixel_to_camera(K320.cx + 50, K320.cy, 2.0, K320))
        assert np.dot(right_pt[:2] - centre[:2], right) > 0.3
        low_pt = apply_matrix(M, pixel_to_camera(K320.cx, K320.cy + 50, 2.0, K320))
        assert low_pt[2] < 1.2 - 0.3


@pytest.mark.parametrize("xy,euler,pitch", POSES)
def test_world_pixel_world_round_trip(xy, euler, pitch):
    obs = _obs(xy, euler, pitch)
    rng = np.random.default_rng(0)
    i = rng.uniform(0, 319, 500)
    j = rng.uniform(0, 239, 500)
    d = rng.uniform(0.3, 12.0, 500)
    pw = pixel_to_world(i, j, d, obs)
    i2, j2, d2 = world_to_pixel(pw, obs)
    np.testing.assert_allclose(np.stack([i2, j2, d2], 1), np.stack([i, j, d], 1), atol=1e-8)
    np.testing.assert_allclose(pixel_to_world(i2, j2, d2, obs), pw, atol=1e-9)


@pytest.mark.parametrize("xy,euler,pitch", POSES)
def test_matrix_agrees_with_the_equation_chain(xy, euler, pitch):
    obs = _obs(xy, euler, pitch)
    M = camera_to_world_matrix(obs)
    R = M[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    p_c = np.random.default_rng(1).normal(size=(200, 3)) * 3
    chain = ginger_to_world(camera_to_ginger(p_c, obs.cam_R, obs.cam_T), obs.robot_euler, obs.robot_T)
    np.testing.assert_allclose(apply_matrix(M, p_c), chain, atol=1e-12)
    np.testing.assert_allclose(apply_matrix(world_to_camera_matrix(obs), chain), p_c, atol=1e-9)
    # the explicit Eq. 6 with the reflection
    p_g = camera_to_ginger(p_c, obs.cam_R, obs.cam_T)
    eq6 = (euler_to_matrix(obs.robot_euler) @ (FLIP_Y @ p_g.T)).T + obs.robot_T
    np.testing.assert_allclose(chain, eq6, atol=1e-12)


def test_inverse_steps():
    cam_R, cam_T = extrinsics(0.4)
    p = np.random.default_rng(2).normal(size=(50, 3))
    np.testing.assert_allclose(ginger_to_camera(camera_to_ginger(p, cam_R, cam_T), cam_R, cam_T), p, atol=1e-12)
    e, T = (0.1, -0.05, 2.0), (4.0, 5.0, 0.0)
    np.testing.assert_allclose(world_to_ginger(ginger_to_world(p, e, T), e, T), p, atol=1e-12)
    single = pixel_to_camera(10.0, 20.0, 3.0, K320.K)
    assert single.shape == (3,)
    i, j, d = camera_to_pixel(single, K320)
    assert (i, j, d) == pytest.approx((10.0, 20.0, 3.0))
    i, j, d = camera_to_pixel(np.array([[0.0, 0.0, -1.0]]), K320)
    assert np.isnan(i[0]) and d[0] < 0


def test_improper_or_non_finite_pose_is_rejected():
    cam_R, cam_T = extrinsics(0.2)
    with pytest.raises(BadInput, match="determinant"):
        camera_to_world_matrix(FLIP_Y @ cam_R, cam_T, (0, 0, 0), (0, 0, 0))
    with pytest.raises(BadInput, match="robot_T"):
        camera_to_world_matrix(cam_R, cam_T, (0, 0, 0), (np.nan, 0, 0))
    with pytest.raises(BadInput):
        camera_to_world_matrix(cam_R)


def test_valid_depth_mask_skips_holes():
    d = np.array([0.0, np.nan, np.inf, -1.0, 2.0, 11.0], dtype=np.float32)
    assert valid_depth_mask(d, max_depth=10.0).tolist() == [False, False, False, False, True, False]
