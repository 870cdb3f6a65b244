"""The perception chain against the simulator's ground truth (PyBullet, DIRECT mode).

Uses the module-scoped ``world`` fixture of ``tests/conftest.py`` (seed 0, robot at its
start pose). Ground truth (AABBs, true occupancy) is read here only to score perception.
"""

import numpy as np
import pytest
from scipy import ndimage

from meia.perception import MultimodalMemory, camera_to_world_matrix
from meia.perception.image_memory import FREE, OCCUPIED
from meia.perception.transforms import pixel_to_world


@pytest.fixture(scope="module")
def views(world):
    return world.robot.look_around("head")  # four headings: nonzero yaw


@pytest.fixture(scope="module")
def memory(world, views):
    mem = MultimodalMemory()
    mem.update(views, world.describe_id)
    return mem


def test_simulator_extrinsics_follow_the_stated_conventions(views):
    for obs in views:
        assert np.linalg.det(obs.cam_R) == pytest.approx(-1.0, abs=1e-6)
        assert np.linalg.det(camera_to_world_matrix(obs)[:3, :3]) == pytest.approx(1.0, abs=1e-6)
    yaws = sorted(float(o.robot_euler[2]) % (2 * np.pi) for o in views)
    assert np.ptp(yaws) > 3.0


def test_every_object_pixel_lands_on_its_object(world, views):
    for obs in views:
        seg, depth = obs.segmentation, obs.depth
        jj, ii = np.nonzero((seg >= 0) & (depth > 0))
        assert len(jj) > 10000
        pw = pixel_to_world(ii, jj, depth[jj, ii], obs)
        ids = seg[jj, ii]
        dist = np.empty(len(pw))
        for oid in np.unique(ids):
            lo, hi = world.aabb(world.describe_id(int(oid))[0])
            m = ids == oid
            dist[m] = np.linalg.norm(np.maximum(0.0, np.maximum(lo - pw[m], pw[m] - hi)), axis=1)
        assert np.mean(dist < 0.02) > 0.95
        assert dist.max() < 0.08


def test_language_memory_positions_match_ground_truth(world, memory):
    entries = [e for e in memory.language if e.category not in ("structure",)]
    assert len(entries) > 40
    surface, paper = [], []
    for e in entries:
        c = world.center_of(e.name)
        surface.append(np.hypot(*(np.asarray(e.position_surface[:2]) - c[:2])))
        paper.append(np.hypot(*(np.asarray(e.position_paper[:2]) - c[:2])))
    assert np.median(surface) < 0.06
    assert np.median(surface) < np.median(paper)
    assert all(np.isfinite(e.position).all() for e in memory.language)


def test_image_memory_obstacles_are_real(world, memory):
    eim = memory.image
    (x0, y0), (rows, cols), res = eim.origin, eim.shape, eim.resolution
    true = world.occupancy(res, band=eim.obstacle_band, bounds=((x0, x0 + cols * res), (y0, y0 + rows * res)))
    assert true.shape == eim.shape
    occ = eim.occupancy()
    assert (occ == OCCUPIED).sum() > 500 and (occ == FREE).sum() > 5000
    assert ndimage.binary_dilation(true)[occ == OCCUPIED].mean() > 0.98
    assert (~true[occ == FREE]).mean() > 0.85  # AABBs also cover the floor between chair and table legs
