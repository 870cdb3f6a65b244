"""A Ginger-like humanoid: mobile base, 21 torso/arm joints, 10 hand joints, three cameras.

The body is built in code (``createMultiBody``): a round base that moves on the
floor, a waist (yaw, pitch, roll), a neck (yaw, pitch), two 8-joint arms
(shoulder pitch/roll/yaw, elbow pitch/yaw, wrist pitch/roll/yaw) and five one-joint
fingers per hand. Fixed links carry the head, chest and waist cameras, a palm frame
per hand (the IK end effector) and the chest speech display.

The base is kinematic: `Robot.set_base_pose` places it exactly and `drive_path`
moves it along a path in small steps; the caller checks the path for collisions.
Links have no collision shapes, so reaching never knocks the room about; grasped
objects hang on a fixed constraint at the palm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from meia.sim.types import CAMERAS, CameraIntrinsics

BODY_JOINTS = (
    "waist_yaw", "waist_pitch", "waist_roll", "neck_yaw", "neck_pitch",
    *(f"{s}_{j}" for s in ("left", "right") for j in (
        "shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow_pitch", "elbow_yaw",
        "wrist_pitch", "wrist_roll", "wrist_yaw")),
)
HAND_JOINTS = tuple(f"{s}_{f}" for s in ("left", "right") for f in ("thumb", "index", "middle", "ring", "little"))
LIMITS = {
    "waist_yaw": (-1.2, 1.2), "waist_pitch": (-0.3, 0.6), "waist_roll": (-0.3, 0.3),
    "neck_yaw": (-1.4, 1.4), "neck_pitch": (-0.5, 0.8),
    "shoulder_pitch": (-3.0, 1.2), "shoulder_roll": (-1.6, 1.6), "shoulder_yaw": (-1.6, 1.6),
    "elbow_pitch": (-2.4, 0.0), "elbow_yaw": (-1.6, 1.6), "wrist_pitch": (-1.2, 1.2),
    "wrist_roll": (-1.2, 1.2), "wrist_yaw": (-1.2, 1.2),
}
FINGER_CLOSED = 1.2
BASE_RADIUS = 0.3
HEAD_PITCH_DEFAULT = 0.25

GREY = (0.85, 0.86, 0.88, 1.0)
DARK = (0.15, 0.16, 0.2, 1.0)


@dataclass(frozen=True)
class CameraSpec:
    link: str
    vfov_deg: float
    near: float = 0.15
    far: float = 25.0


CAMERA_SPECS = {
    "head": CameraSpec("head_camera", 60.0),
    "chest": CameraSpec("chest_camera", 58.0),
    "waist": CameraSpec("waist_camera", 70.0),
}


def limit(joint: str) -> tuple[float, float]:
    if joint in LIMITS:
        return LIMITS[joint]
    for key, lim in LIMITS.items():
        if joint.endswith(key):
            return lim
    return (0.0, FINGER_CLOSED)  # fingers


def _quat_pitch(angle: float) -> list[float]:
    return [0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)]


class _LinkTable:
    """Collects link definitions for ``createMultiBody``."""

    def __init__(self, client):
        self.c = client
        self.names: list[str] = []
        self.kw = {k: [] for k in ("linkMasses", "linkCollisionShapeIndices", "linkVisualShapeIndices", "linkPositions",
                                   "linkOrientations", "linkInertialFramePositions", "linkInertialFrameOrientations",
                                   "linkParentIndices", "linkJointTypes", "linkJointAxis")}

    def add(self, name, parent, pos, axis=None, parts=(), mass=0.2, orn=(0, 0, 0, 1)) -> int:
        c = self.c
        vis = c.visual_shape(tuple(parts)) if parts else -1
        self.kw["linkMasses"].append(mass)
        self.kw["linkCollisionShapeIndices"].append(-1)
        self.kw["linkVisualShapeIndices"].append(vis)
        self.kw["linkPositions"].append(list(pos))
        self.kw["linkOrientations"].append(list(orn))
        self.kw["linkInertialFramePositions"].append([0, 0, 0])
        self.kw["linkInertialFrameOrientations"].append([0, 0, 0, 1])
        self.kw["linkParentIndices"].append(0 if parent is None else self.names.index(parent) + 1)
        self.kw["linkJointTypes"].append(c.JOINT_FIXED if axis is None else c.JOINT_REVOLUTE)
        self.kw["linkJointAxis"].append(list(axis or (0, 0, 1)))
        self.names.append(name)
        return len(self.names) - 1


def _box(size, offset, rgba):
    return ("box", tuple(size), tuple(offset), tuple(rgba))


def _cyl(d, h, offset, rgba):
    return ("cylinder", (d, d, h), tuple(offset), tuple(rgba))


def build_body(client) -> tuple[int, list[str]]:
    """Create the robot's multibody; returns (body id, link names in index order)."""
    t = _LinkTable(client)
    t.add("waist_yaw", None, (0, 0, 0.8), (0, 0, 1))
    t.add("waist_pitch", "waist_yaw", (0, 0, 0), (0, 1, 0))
    t.add("waist_roll", "waist_pitch", (0, 0, 0), (1, 0, 0), [_box((0.3, 0.34, 0.5), (0, 0, 0.25), GREY)], mass=5.0)
    t.add("neck_yaw", "waist_roll", (0, 0, 0.52), (0, 0, 1))
    t.add("neck_pitch", "neck_yaw", (0, 0, 0), (0, 1, 0), [_box((0.2, 0.22, 0.24), (0, 0, 0.12), GREY), _box((0.02, 0.16, 0.06), (0.1, 0, 0.14), DARK)], mass=1.0)
    for side, s in (("left", 1.0), ("right", -1.0)):
        p = f"{side}_"
        t.add(p + "shoulder_pitch", "waist_roll", (0, s * 0.22, 0.44), (0, 1, 0), [_cyl(0.09, 0.09, (0, 0, 0), GREY)])
        t.add(p + "shoulder_roll", p + "shoulder_pitch", (0, 0, 0), (1, 0, 0))
        t.add(p + "shoulder_yaw", p + "shoulder_roll", (0, 0, 0), (0, 0, 1), [_cyl(0.08, 0.28, (0, 0, -0.14), GREY)], mass=1.0)
        t.add(p + "elbow_pitch", p + "shoulder_yaw", (0, 0, -0.28), (0, 1, 0))
        t.add(p + "elbow_yaw", p + "elbow_pitch", (0, 0, 0), (0, 0, 1), [_cyl(0.07, 0.26, (0, 0, -0.13), GREY)], mass=0.8)
        t.add(p + "wrist_pitch", p + "elbow_yaw", (0, 0, -0.26), (0, 1, 0))
        t.add(p + "wrist_roll", p + "wrist_pitch", (0, 0, 0), (1, 0, 0))
        t.add(p + "wrist_yaw", p + "wrist_roll", (0, 0, 0), (0, 0, 1), [_box((0.04, 0.09, 0.1), (0, 0, -0.05), DARK)], mass=0.3)
        t.add(p + "palm", p + "wrist_yaw", (0, 0, -0.12))
        for k, f in enumerate(("thumb", "index", "middle", "ring", "little")):
            t.add(p + f, p + "wrist_yaw", (0.02, s * (k - 2) * 0.018, -0.1), (0, 1, 0), [_box((0.014, 0.014, 0.05), (0, 0, -0.025), DARK)], mass=0.02)
    t.add("head_camera", "neck_pitch", (0.115, 0, 0.14))
    t.add("chest_camera", "waist_roll", (0.155, 0, 0.3), orn=_quat_pitch(math.radians(20)))
    t.add("display", "waist_roll", (0.152, 0, 0.12), parts=[_box((0.01, 0.22, 0.14), (0, 0, 0), (0.05, 0.05, 0.08, 1))])
    t.add("waist_camera", None, (0.22, 0, 0.55), orn=_quat_pitch(math.radians(35)))
    base_parts = (_cyl(0.5, 0.3, (0, 0, 0.15), GREY), _box((0.22, 0.26, 0.5), (0, 0, 0.55), GREY), _cyl(0.3, 0.02, (0, 0, 0.31), DARK))
    body = client.createMultiBody(0, -1, client.visual_shape(base_parts), [0, 0, 0], useMaximalCoordinates=False, **t.kw)
    return body, t.names


LINK_ALIASES = {"torso": "waist_roll", "head": "neck_pitch"}
"""A joint's child link carries the joint's name; the torso and head are these links."""

OPTICAL_IN_LINK = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""Columns: the optical x (right), y (down), z (forward) axes in a camera link frame (x forward, z up)."""
FLIP_Y = np.diag([1.0, -1.0, 1.0])
"""Right-handed robot frame (y left) <-> the paper's ginger frame (y right)."""


def intrinsics_for(width: int, height: int, vfov_deg: float) -> CameraIntrinsics:
    """Pinhole intrinsics of an OpenGL camera; pixel (i, j) is sampled at its centre."""
    fy = (height / 2.0) / math.tan(math.radians(vfov_deg) / 2.0)
    return CameraIntrinsics(width, height, fy, fy, width / 2.0, height / 2.0 - 1.0)


def quat_yaw(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


__all__ = ["BODY_JOINTS", "HAND_JOINTS", "CAMERAS", "CAMERA_SPECS", "build_body", "intrinsics_for", "limit"]
