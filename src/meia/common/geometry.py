"""Plane geometry shared by the robot's side (control, agent): angles."""

from __future__ import annotations

import math

__all__ = ["bearing", "wrap_angle"]


def wrap_angle(a: float) -> float:
    """`a` in radians wrapped to [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def bearing(pose, point) -> float:
    """The direction of the floor point `point` (x, y, ...) seen from `pose` (x, y, yaw), relative to the yaw,
    in [-pi, pi): positive to the left."""
    x, y, yaw = pose
    return wrap_angle(math.atan2(point[1] - y, point[0] - x) - yaw)
