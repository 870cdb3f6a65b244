"""Close-range perception for manipulation: where is this object, seen right now?

Manipulation skills locate what they act on in the head camera's image (segmentation +
depth, paper Eqs. 1-6), never from the simulator's poses. Every look also updates MEM.
"""

from __future__ import annotations

import numpy as np

from meia.perception.transforms import pixel_to_world, valid_depth_mask

HEAD_PITCHES = (0.25, 0.55, 0.0, 0.85)
"""Neck pitches (radians, down is positive) tried in turn when looking for something."""


def head_look(world, memory, pitch: float | None = None, yaw: float = 0.0):
    """One head-camera image (optionally with the head pitched/yawed), fed into memory."""
    robot = world.robot
    before = robot.joint_positions()
    if pitch is not None:
        robot.set_joint_positions({"neck_pitch": pitch, "neck_yaw": yaw})
    obs = robot.observe("head")
    memory.update(obs, world.describe_id)
    if pitch is not None:
        robot.set_joint_positions({"neck_pitch": before["neck_pitch"], "neck_yaw": before["neck_yaw"]})
    return obs


def object_points(obs, object_id: int, min_pixels: int = 6) -> np.ndarray | None:
    """World points of one object's valid pixels in `obs`, or None when too few are seen."""
    if obs.segmentation is None:
        return None
    mask = (obs.segmentation == object_id) & valid_depth_mask(obs.depth, 8.0)
    if mask.sum() < min_pixels:
        return None
    j, i = np.nonzero(mask)
    return pixel_to_world(i.astype(float), j.astype(float), obs.depth[j, i].astype(float), obs)


def locate(world, memory, name: str, pitches=HEAD_PITCHES, yaws=(0.0, 0.5, -0.5), min_pixels: int = 6):
    """Find object `name` with the head camera (trying several head poses).

    Returns ``(points, obs)`` with the object's world points in the first view that shows
    it, or ``(None, None)``. The object's segmentation id comes from MEM (what the robot
    has seen), falling back to the labels in view.
    """
    entry = memory.language.find(name)
    for yaw in yaws:
        for pitch in pitches:
            obs = head_look(world, memory, pitch, yaw)
            oid = entry.id if entry is not None else _id_in_view(world, obs, name)
            if oid is None:
                entry = memory.language.find(name)
                oid = entry.id if entry is not None else None
            if oid is None:
                continue
            pts = object_points(obs, oid, min_pixels)
            if pts is not None:
                return pts, obs
    return None, None


def _id_in_view(world, obs, name: str):
    for oid in np.unique(obs.segmentation):
        lab = world.describe_id(int(oid))
        if lab is not None and lab[0] == name:
            return int(oid)
    return None


def visible_names(world, memory, prefix: tuple[str, ...], pitches=HEAD_PITCHES, yaws=(0.0, 0.6, -0.6)) -> dict[str, np.ndarray]:
    """Objects whose names start with one of `prefix` (e.g. ``("dirt_",)``) seen from here, with their points."""
    found: dict[str, np.ndarray] = {}
    for yaw in yaws:
        for pitch in pitches:
            obs = head_look(world, memory, pitch, yaw)
            for oid in np.unique(obs.segmentation):
                lab = world.describe_id(int(oid))
                if lab is None or not lab[0].startswith(prefix) or lab[0] in found:
                    continue
                pts = object_points(obs, int(oid), min_pixels=3)
                if pts is not None:
                    found[lab[0]] = pts
    return found
