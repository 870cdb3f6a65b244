"""Analytic RGB-D + segmentation views of axis-aligned boxes on a floor (for tests and memory benchmarks).

Rays are cast from a pinhole camera mounted on the robot (conventions of `meia.sim.types`);
each pixel gets the nearest hit among the floor (z = 0, `NO_OBJECT`) and the boxes.
Depth is the optical-axis distance, exactly as the simulator reports it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meia.perception.transforms import FLIP_Y, camera_to_world_matrix, rot_y
from meia.sim.types import NO_OBJECT, CameraIntrinsics, Observation

K320 = CameraIntrinsics(width=320, height=240, fx=277.0, fy=277.0, cx=159.5, cy=119.5)
FLOOR_RGB = (200, 200, 200)


@dataclass
class Box:
    id: int
    lo: tuple
    hi: tuple
    rgb: tuple = (220, 30, 30)

    @property
    def center(self) -> np.ndarray:
        return (np.asarray(self.lo, float) + np.asarray(self.hi, float)) / 2


def box(oid, center, size, rgb=(220, 30, 30)) -> Box:
    c, s = np.asarray(center, float), np.asarray(size, float) / 2
    return Box(oid, tuple(c - s), tuple(c + s), rgb)


def extrinsics(pitch: float = 0.0, height: float = 1.4, forward: float = 0.1):
    """camera -> ginger ``(R, T)`` of a forward-looking camera pitched down by ``pitch``."""
    r_rh = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # camera in a right-handed robot frame
    return FLIP_Y @ rot_y(pitch) @ r_rh, np.array([forward, 0.0, height])


def render(boxes, robot_xy, yaw, *, pitch=0.5, height=1.4, K=K320, frame=0, camera="head", floor=True,
           segmentation=True, euler_xy=(0.0, 0.0)) -> Observation:
    """One view of ``boxes`` from a robot at ``robot_xy`` with heading ``yaw``."""
    cam_R, cam_T = extrinsics(pitch, height)
    euler = np.array([euler_xy[0], euler_xy[1], yaw])
    robot_T = np.array([robot_xy[0], robot_xy[1], 0.0])
    M = camera_to_world_matrix(cam_R, cam_T, euler, robot_T)
    jj, ii = np.mgrid[0:K.height, 0:K.width].astype(float)
    dirs_c = np.stack([(ii - K.cx) / K.fx, (jj - K.cy) / K.fy, np.ones_like(ii)], axis=-1).reshape(-1, 3)
    dirs = dirs_c @ M[:3, :3].T
    o = M[:3, 3]
    t_best = np.full(len(dirs), np.inf)
    ids = np.full(len(dirs), NO_OBJECT, dtype=np.int32)
    rgb = np.zeros((len(dirs), 3), dtype=np.uint8)
    if floor:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(dirs[:, 2] < 0, -o[2] / dirs[:, 2], np.inf)
        hit = t < t_best
        t_best[hit] = t[hit]
        rgb[hit] = FLOOR_RGB
    inv = np.linalg.inv(M)
    for b in boxes:
        if not _maybe_visible(b, inv, K):
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (np.asarray(b.lo) - o) / dirs
            t2 = (np.asarray(b.hi) - o) / dirs
        tmin = np.nanmax(np.minimum(t1, t2), axis=1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=1)
        hit = (tmin <= tmax) & (tmin > 0) & (tmin < t_best)
        t_best[hit] = tmin[hit]
        ids[hit] = b.id
        rgb[hit] = b.rgb
    depth = np.where(np.isfinite(t_best), t_best, 0.0).astype(np.float32)
    return Observation(
        camera=camera, rgb=rgb.reshape(K.height, K.width, 3), depth=depth.reshape(K.height, K.width),
        segmentation=ids.reshape(K.height, K.width) if segmentation else None, intrinsics=K,
        cam_R=cam_R, cam_T=cam_T, robot_euler=euler, robot_T=robot_T, frame=frame,
    )


def _maybe_visible(b: Box, world_to_cam: np.ndarray, K) -> bool:
    """False only when the box surely lies outside the image (a speed-up, never a wrong cull)."""
    corners = np.array([[x, y, z] for x in (b.lo[0], b.hi[0]) for y in (b.lo[1], b.hi[1]) for z in (b.lo[2], b.hi[2])])
    pc = corners @ world_to_cam[:3, :3].T + world_to_cam[:3, 3]
    if np.all(pc[:, 2] <= 0):
        return False
    if np.any(pc[:, 2] <= 1e-6):
        return True
    i = pc[:, 0] / pc[:, 2] * K.fx + K.cx
    j = pc[:, 1] / pc[:, 2] * K.fy + K.cy
    return not (np.all(i < -1) or np.all(i > K.width) or np.all(j < -1) or np.all(j > K.height))


def views_around(boxes, center, distance, angles, **kw) -> list[Observation]:
    """Views from robots placed ``distance`` from ``center`` at ``angles``, each facing it."""
    out = []
    for k, a in enumerate(angles):
        xy = np.asarray(center[:2], float) + distance * np.array([np.cos(a), np.sin(a)])
        out.append(render(boxes, xy, a + np.pi, frame=k, **kw))
    return out
