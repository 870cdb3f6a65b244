"""Chair geometry for `straighten_chair`: the cafe's seating convention and chair poses from points.

The robot knows the cafe's standard seating (what the staff know): a table's chairs stand
along its two long sides (the table's -y and +y sides), each chair's centre `SEAT_OFFSET_M`
beyond the table edge, facing the table (its local +x towards the table), the seats of a
side `SEAT_SPACING_M` apart and centred on the table's x centre. The targets are computed
from the *perceived* table footprint and the number of perceived chairs, never from the
simulator's records.

A chair is a seat (0.42 m square, top at 0.495 m) with a back (0.05 m thick, up to 0.945 m)
at its local -x; its pose is estimated from the points the head camera sees of it.
"""

from __future__ import annotations

import math

import numpy as np

from meia.common.geometry import wrap_angle

SEAT_OFFSET_M = 0.32
"""A chair's centre stands this far beyond the table's long edge."""
SEAT_SPACING_M = 0.6
"""Seats along one side are this far apart, centred on the table's x centre."""
BACK_OFFSET_M = 0.19
"""The back's mid-plane is this far behind the chair's centre (local -x)."""
BACK_HALF_THICK_M = 0.025
BACK_MIN_Z = 0.6
"""Points above this height belong to the back (the seat's top is at 0.495 m)."""
BACK_WIDTH_M = 0.42
"""The back plate's width (the chair's local y)."""
WHOLE_BACK_M = 0.34
"""A view whose back points span at least this much along the back shows the back whole (both ends)."""
MIN_BACK_POINTS = 120
STRAIGHT_M, STRAIGHT_RAD = 0.045, 0.10
"""A chair this close to its slot (centre distance, heading difference) is left alone."""




def seat_slots(center, size, n_chairs: int) -> list[tuple[float, float, float]]:
    """The (x, y, yaw) slots of a table seen at `center` with footprint `size` (x, y), for `n_chairs` chairs.

    Slots of the -y side first (yaw +pi/2), then the +y side (yaw -pi/2), each in x order.
    """
    cx, cy = float(center[0]), float(center[1])
    d = float(size[1])
    per_side = max(1, n_chairs // 2)
    xs = [(k - (per_side - 1) / 2) * SEAT_SPACING_M for k in range(per_side)]
    out = []
    for side in (-1, 1):
        for ox in xs:
            out.append((cx + ox, cy + side * (d / 2 + SEAT_OFFSET_M), math.pi / 2 if side < 0 else -math.pi / 2))
    return out


def back_span(pts: np.ndarray) -> tuple[int, float]:
    """(number of back points, their extent along the back's long axis in metres)."""
    pts = np.asarray(pts, dtype=float)
    back = pts[pts[:, 2] > BACK_MIN_Z][:, :2]
    if len(back) < 8:
        return len(back), 0.0
    c = back - back.mean(axis=0)
    w, v = np.linalg.eigh(np.cov(c.T))
    u = v[:, int(np.argmax(w))]
    proj = c @ u
    lo, hi = np.percentile(proj, [1, 99])
    return len(back), float(hi - lo)


def view_shows_chair(pts) -> bool:
    """Whether a view shows enough of a chair's back (both its ends) to estimate its pose to a few centimetres."""
    if pts is None:
        return False
    n, span = back_span(pts)
    return n >= MIN_BACK_POINTS and span >= WHOLE_BACK_M


def chair_pose(pts: np.ndarray, viewer_xy, toward_xy) -> tuple[float, float, float] | None:
    """Estimate a chair's (x, y, yaw) from its seen world points.

    The back (points above `BACK_MIN_Z`) is a thin plate: its long horizontal axis is the
    chair's local y, the heading (local +x) is perpendicular to it, pointing to where the seat
    points lie (or, when the seat is hidden, towards `toward_xy`, the table). The centre is
    the back's mid-plane moved `BACK_OFFSET_M` forward; the face the viewer sees is half the
    back's thickness off the mid-plane. Without a visible back the points' centre and the
    heading towards `toward_xy` are returned.
    """
    pts = np.asarray(pts, dtype=float)
    back = pts[pts[:, 2] > BACK_MIN_Z]
    seat = pts[(pts[:, 2] > 0.3) & (pts[:, 2] <= 0.52)]
    toward = np.asarray(toward_xy, dtype=float)[:2]
    if len(back) < 8:
        c = pts[:, :2].mean(axis=0)
        t = toward - c
        return (float(c[0]), float(c[1]), math.atan2(t[1], t[0]))
    b = back[:, :2]
    bc = b.mean(axis=0)
    cov = np.cov((b - bc).T)
    w, v = np.linalg.eigh(cov)
    u = v[:, int(np.argmax(w))]  # along the back
    proj = (b - bc) @ u
    lo, hi = np.percentile(proj, [1, 99])
    if hi - lo >= WHOLE_BACK_M:  # both ends seen: the back's middle, however unevenly its pixels fall
        bc = bc + u * float(lo + hi) / 2
    f = np.array([-u[1], u[0]])
    ref = seat[:, :2].mean(axis=0) - bc if len(seat) >= 8 else toward - bc
    if float(np.dot(ref, f)) < 0:
        f = -f
    # the seen face: the rear face when the viewer stands behind the back, else the front face
    behind = float(np.dot(bc - np.asarray(viewer_xy, dtype=float)[:2], f)) > 0
    mid = bc + f * (BACK_HALF_THICK_M if behind else -BACK_HALF_THICK_M)
    c = mid + f * BACK_OFFSET_M
    return (float(c[0]), float(c[1]), math.atan2(f[1], f[0]))


def pose_error(a, b) -> tuple[float, float]:
    """(centre distance m, |heading difference| rad) of two (x, y, yaw) poses."""
    return math.hypot(a[0] - b[0], a[1] - b[1]), abs(wrap_angle(a[2] - b[2]))


def is_straight(pose, slot, tol_m: float = STRAIGHT_M, tol_rad: float = STRAIGHT_RAD) -> bool:
    dm, dr = pose_error(pose, slot)
    return dm <= tol_m and dr <= tol_rad


def assign_slots(poses: dict, center, slots) -> dict:
    """Chair name -> slot: by side of the table (the nearest long side), then by x order.

    When one side holds more chairs than it has slots, the nearest-slot assignment over all
    chairs (Hungarian) is used instead.
    """
    cy = float(center[1])
    per_side = len(slots) // 2
    sides = {-1: [], 1: []}
    for name, p in poses.items():
        sides[-1 if p[1] < cy else 1].append(name)
    if all(len(v) <= per_side for v in sides.values()):
        out = {}
        for side, names in sides.items():
            side_slots = slots[:per_side] if side < 0 else slots[per_side:]
            names = sorted(names, key=lambda n: poses[n][0])
            free = list(side_slots)
            # x order: with fewer chairs than slots, each takes the nearest free slot in x
            for n in names:
                k = int(np.argmin([abs(s[0] - poses[n][0]) for s in free]))
                out[n] = free.pop(k)
        return out
    from scipy.optimize import linear_sum_assignment  # noqa: PLC0415

    names = list(poses)
    cost = np.array([[pose_error(poses[n], s)[0] for s in slots] for n in names])
    r, c = linear_sum_assignment(cost)
    return {names[i]: slots[j] for i, j in zip(r, c)}


def carry_pose(robot_pose, chair_from, chair_to, t: float = 1.0) -> tuple[float, float, float]:
    """Where the base must be for a rigidly held chair to go a fraction `t` of the way `chair_from` -> `chair_to`.

    The chair turns about its own centre while its centre moves in a straight line; the base
    keeps its pose relative to the chair.
    """
    dth = wrap_angle(chair_to[2] - chair_from[2]) * t
    cx = chair_from[0] + (chair_to[0] - chair_from[0]) * t
    cy = chair_from[1] + (chair_to[1] - chair_from[1]) * t
    rx, ry = robot_pose[0] - chair_from[0], robot_pose[1] - chair_from[1]
    c, s = math.cos(dth), math.sin(dth)
    return (cx + c * rx - s * ry, cy + s * rx + c * ry, wrap_angle(robot_pose[2] + dth))


__all__ = ["seat_slots", "chair_pose", "back_span", "view_shows_chair", "pose_error", "is_straight", "assign_slots", "carry_pose",
           "SEAT_OFFSET_M", "SEAT_SPACING_M", "STRAIGHT_M", "STRAIGHT_RAD"]
