"""Close-range perception for manipulation: where is this object, seen right now?

Manipulation skills locate what they act on in the head camera's image (segmentation +
depth, paper Eqs. 1-6), never from the simulator's poses. Every look also updates MEM.
"""

from __future__ import annotations

import numpy as np

from meia.perception.transforms import pixel_to_world, valid_depth_mask, world_to_pixel

HEAD_PITCHES = (0.25, 0.55, 0.0, 0.85)
"""Neck pitches (radians, down is positive) tried in turn when looking for something."""


def head_look(robot, memory, pitch: float | None = None, yaw: float = 0.0):
    """One head-camera image (optionally with the head pitched/yawed), fed into memory.

    `robot` is the `RobotIO`."""
    before = robot.joint_positions()
    if pitch is not None:
        robot.set_joints({"neck_pitch": pitch, "neck_yaw": yaw})
    obs = robot.observe("head")
    memory.update(obs, robot.label)
    if pitch is not None:
        robot.set_joints({"neck_pitch": before["neck_pitch"], "neck_yaw": before["neck_yaw"]})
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


def in_view_share(obs, points, tol: float = 0.05, most: int = 200) -> float:
    """The share of the world `points` that `obs` would show if they were there: in front of the camera,
    inside the image, and not hidden behind something nearer (the depth seen at their pixel is no more
    than `tol` metres short of theirs). A place the image cannot show says nothing about what is there."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        return 0.0
    if len(pts) > most:
        pts = pts[np.linspace(0, len(pts) - 1, most).astype(int)]
    i, j, d = world_to_pixel(pts, obs)
    h, w = np.asarray(obs.depth).shape[:2]
    with np.errstate(invalid="ignore"):
        ii, jj = np.round(i), np.round(j)
        inside = np.isfinite(ii) & np.isfinite(jj) & (d > 0) & (ii >= 0) & (ii < w) & (jj >= 0) & (jj < h)
    if not inside.any():
        return 0.0
    seen = np.asarray(obs.depth, dtype=float)[jj[inside].astype(int), ii[inside].astype(int)]
    with np.errstate(invalid="ignore"):
        shown = np.isfinite(seen) & (seen > 0) & (seen >= d[inside] - tol)
    return float(shown.sum()) / len(pts)


def locate(robot, memory, name: str, pitches=HEAD_PITCHES, yaws=(0.0, 0.5, -0.5), min_pixels: int = 6):
    """Find object `name` with the head camera (trying several head poses).

    Returns ``(points, obs)`` with the object's world points in the first view that shows
    it, or ``(None, None)``. The object's segmentation id comes from MEM (what the robot
    has seen), falling back to the labels in view.
    """
    entry = memory.language.find(name)
    for yaw in yaws:
        for pitch in pitches:
            obs = head_look(robot, memory, pitch, yaw)
            oid = entry.id if entry is not None else _id_in_view(robot, obs, name)
            if oid is None:
                entry = memory.language.find(name)
                oid = entry.id if entry is not None else None
            if oid is None:
                continue
            pts = object_points(obs, oid, min_pixels)
            if pts is not None:
                return pts, obs
    return None, None


def _id_in_view(robot, obs, name: str):
    for oid in np.unique(obs.segmentation):
        lab = robot.label(int(oid))
        if lab is not None and lab[0] == name:
            return int(oid)
    return None


def visible_names(robot, memory, prefix: tuple[str, ...], pitches=HEAD_PITCHES, yaws=(0.0, 0.6, -0.6)) -> dict[str, np.ndarray]:
    """Objects whose names start with one of `prefix` (e.g. ``("dirt_",)``) seen from here, with their points."""
    found: dict[str, np.ndarray] = {}
    for yaw in yaws:
        for pitch in pitches:
            obs = head_look(robot, memory, pitch, yaw)
            for name, pts in seen_with_prefix(robot, obs, prefix).items():
                found.setdefault(name, pts)
    return found


def labels_in_view(robot, obs) -> dict[str, int]:
    """``{name: segmentation id}`` of every labelled object in a head image."""
    out = {}
    if obs is None or obs.segmentation is None:
        return out
    for oid in np.unique(obs.segmentation):
        lab = robot.label(int(oid))
        if lab is not None:
            out[lab[0]] = int(oid)
    return out


def seen_with_prefix(robot, obs, prefix: tuple[str, ...], min_pixels: int = 3) -> dict[str, np.ndarray]:
    """Objects of one head image whose names start with `prefix`, with their world points."""
    found = {}
    for name, oid in labels_in_view(robot, obs).items():
        if name.startswith(prefix):
            pts = object_points(obs, oid, min_pixels)
            if pts is not None:
                found[name] = pts
    return found
