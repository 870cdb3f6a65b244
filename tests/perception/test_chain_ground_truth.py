"""Paper Eqs. 1-6 against the simulator's ground truth, for every camera and several robot poses.

Depth pixels of box-shaped objects (walls, tables, the bar, shelves, cabinets...) are lifted to the
world with the perception chain and must land on their object's true box; the inverse chain must
give the pixel and depth back. The poses turn the base, the waist and the head.
"""

import math

import numpy as np
import pytest

from meia.perception.transforms import pixel_to_world, world_to_pixel
from meia.sim.types import CAMERAS

POSES = [((6.5, 4.6, 0.0), {}), ((14.5, 8.1, -2.2), {"neck_yaw": 0.5, "neck_pitch": 0.5}),
         ((10.5, 11.6, math.pi), {"waist_yaw": -0.3, "neck_pitch": -0.1}), ((2.0, 1.0, math.pi / 2), {"waist_pitch": 0.3})]


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("pose,joints", POSES)
def test_pixels_land_on_their_objects_and_round_trip(fresh_world, camera, pose, joints):
    w = fresh_world
    w.robot.set_base_pose(*pose)
    w.robot.set_joint_positions(joints)
    obs = w.robot.observe(camera, 160, 120, ground_truth_labels=True)
    boxes = [o for o in w.objects.values() if all(part[0] == "box" for part in o.attrs["parts"])]
    checked = 0
    for o in boxes:
        jj, ii = np.nonzero((obs.segmentation == o.id) & (obs.depth > 0))
        if len(ii) < 20:
            continue
        p = pixel_to_world(ii.astype(float), jj.astype(float), obs.depth[jj, ii].astype(float), obs)
        lo, hi = w.aabb(o.name)
        outside = np.linalg.norm(np.maximum(0.0, np.maximum(lo - p, p - hi)), axis=1)
        assert np.mean(outside < 0.02) >= 0.99, (o.name, np.sort(outside)[-5:])
        bi, bj, bd = world_to_pixel(p, obs)
        assert np.allclose(bi, ii, atol=1e-6) and np.allclose(bj, jj, atol=1e-6)
        assert np.allclose(bd, obs.depth[jj, ii], atol=1e-4)
        checked += len(ii)
    assert checked > 2000
