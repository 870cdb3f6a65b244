"""Navigation over the robot's own map: the EIM occupancy grid, never the simulator's layout.

`Navigator.move_to(name)` looks the target up in MEM, picks a standing pose beside it
(free, reachable on the map, close enough to act on it), plans a shortest path on the
occupancy grid inflated by the robot's radius and drives it. The robot's bumper stops the
drive where the map was wrong and reports where the body touched; that spot is marked
blocked, the robot looks, updates its memory and re-plans, a bounded number of times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from meia.common.gridpath import GridFrame, plan_path
from meia.sim.robot_api import BASE_RADIUS

CONTACT_BLOCK_RADIUS = 0.12
"""A bumper contact blocks the map within this radius of the touched point."""

MAP_MARGIN = 0.05
"""Extra clearance (metres) added to the robot radius when planning on the map."""


def inflate_disc(blocked: np.ndarray, radius_m: float, resolution: float) -> np.ndarray:
    """`meia.common.gridpath.inflate` (dilation by the disc of cells with ``dx^2 + dy^2 <= (radius /
    resolution)^2``) through one Euclidean distance transform instead of a 20 x 20 structuring element:
    the same cells (the squared distance to the nearest blocked cell is an integer, compared exactly)."""
    from scipy import ndimage

    r = radius_m / resolution
    if int(math.ceil(r)) <= 0:
        return blocked.copy()
    if not blocked.any():
        return np.zeros(blocked.shape, dtype=bool)
    d = ndimage.distance_transform_edt(~blocked)
    return np.rint(d * d) <= r * r


@dataclass
class NavResult:
    ok: bool
    reason: str = ""
    length_m: float = 0.0
    pose: tuple = ()
    replans: int = 0
    data: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok


class Navigator:
    """Plans and drives on the occupancy grid of a `MultimodalMemory`.

    Args:
        robot: the `RobotIO` (to drive and to feel the bumper).
        memory: the `MultimodalMemory` whose image memory gives the map.
        unknown_is_free: plan through unexplored cells (exploration needs it at frontiers;
            task navigation treats them as blocked).
    """

    def __init__(self, robot, memory, unknown_is_free: bool = False, max_replans: int = 3):
        self.robot = robot
        self.memory = memory
        self.unknown_is_free = unknown_is_free
        self.max_replans = max_replans
        self._been = np.zeros(memory.image.shape, dtype=bool)
        self._bumped = np.zeros(memory.image.shape, dtype=bool)
        self._bumped_at = np.full(memory.image.shape, -1, dtype=np.int64)  # the memory's view count at the bump
        self.bumps: list[tuple[float, float]] = []
        self.mark_been(*robot.pose[:2])

    def mark_been(self, x: float, y: float, radius: float = BASE_RADIUS + 0.15) -> None:
        """Cells under the robot's body are known free: it has stood there."""
        frame = self.frame()
        r0, c0 = frame.to_cell(x, y)
        k = int(math.ceil(radius / frame.resolution))
        rows, cols = np.ogrid[-k:k + 1, -k:k + 1]
        disc = rows ** 2 + cols ** 2 <= (radius / frame.resolution) ** 2
        rs, cs = slice(max(r0 - k, 0), min(r0 + k + 1, frame.shape[0])), slice(max(c0 - k, 0), min(c0 + k + 1, frame.shape[1]))
        sub = disc[rs.start - (r0 - k):rs.stop - (r0 - k), cs.start - (c0 - k):cs.stop - (c0 - k)]
        self._been[rs, cs] |= sub

    # ------------------------------------------------------------------ map
    def frame(self) -> GridFrame:
        eim = self.memory.image
        return GridFrame(eim.origin[0], eim.origin[1], eim.resolution, eim.shape)

    def blocked(self, extra: float = MAP_MARGIN, unknown_is_free: bool | None = None) -> np.ndarray:
        """Cells the robot's centre may not enter: occupied (and unknown) cells, inflated."""
        from meia.perception.image_memory import OCCUPIED, UNKNOWN

        image = self.memory.image
        occ = image.occupancy()
        uf = self.unknown_is_free if unknown_is_free is None else unknown_is_free
        # the inflated obstacles, once per map state (the EIM keeps one occupancy object per state)
        state = getattr(image, "_occ_cache", None)
        cached = getattr(self, "_inflated", None)
        if state is not None and cached is not None and cached[0] is state and cached[1] == extra:
            grown = cached[2].copy()
        else:
            grown = inflate_disc(occ == OCCUPIED, BASE_RADIUS + extra, image.resolution)
            self._inflated = (state, extra, grown.copy()) if state is not None else None
        if not uf:
            grown |= (occ == UNKNOWN) & ~self._been
        if self.bumps:
            bumped = self._bumped
            freed = getattr(self.memory.image, "freed_at", None)
            if freed is not None and freed.shape == bumped.shape:  # seen empty since the bump: it moved away
                bumped = bumped & ~(freed > self._bumped_at)
            grown |= bumped
        return grown

    def free_where_standing(self, blocked: np.ndarray, radius: float = 0.15) -> np.ndarray:
        """`blocked` with the cells round the robot's centre freed: the body stands there, so nothing else
        does, and the inflation of something it stands next to must not lock it in."""
        frame = self.frame()
        x, y, _ = self.robot.pose
        r0, c0 = frame.to_cell(x, y)
        if not frame.inside(r0, c0) or not blocked[r0, c0]:
            return blocked
        k = int(math.ceil(radius / frame.resolution))
        rows, cols = np.ogrid[-k:k + 1, -k:k + 1]
        disc = rows ** 2 + cols ** 2 <= k ** 2
        rs = slice(max(r0 - k, 0), min(r0 + k + 1, frame.shape[0]))
        cs = slice(max(c0 - k, 0), min(c0 + k + 1, frame.shape[1]))
        out = blocked.copy()
        out[rs, cs] &= ~disc[rs.start - (r0 - k):rs.stop - (r0 - k), cs.start - (c0 - k):cs.stop - (c0 - k)]
        return out

    def mark_bump(self, contact) -> None:
        """The bumper touched something at ``contact.point``: the map was wrong there.

        Only the touched spot is marked (a disc of `CONTACT_BLOCK_RADIUS`); the cells stay
        blocked for planning until a later view sees them empty (what was touched, a chair, has moved).
        """
        frame = self.frame()
        x, y = contact.point
        r0, c0 = frame.to_cell(x, y)
        k = int(math.ceil(CONTACT_BLOCK_RADIUS / frame.resolution))
        rows, cols = np.ogrid[-k:k + 1, -k:k + 1]
        disc = rows ** 2 + cols ** 2 <= k ** 2
        rs = slice(max(r0 - k, 0), min(r0 + k + 1, frame.shape[0]))
        cs = slice(max(c0 - k, 0), min(c0 + k + 1, frame.shape[1]))
        if rs.start >= rs.stop or cs.start >= cs.stop:
            return
        hit = disc[rs.start - (r0 - k):rs.stop - (r0 - k), cs.start - (c0 - k):cs.stop - (c0 - k)]
        self._bumped[rs, cs] |= hit
        self._bumped_at[rs, cs] = np.where(hit, int(getattr(self.memory.image, "frames", 0)), self._bumped_at[rs, cs])
        self.bumps.append((float(x), float(y)))

    def reset_bumper(self) -> None:
        """Kept for callers: the bumper has no cached state any more (contacts are events)."""

    # ------------------------------------------------------------------ standing poses
    def standing_pose(self, name: str, reach: float = 0.55, blocked: np.ndarray | None = None, avoid=None):
        """A free pose beside object `name` facing it, chosen by path cost from the robot.

        The object's footprint comes from MEM (position and size of its seen surface);
        the robot's centre is placed ``BASE_RADIUS`` plus up to `reach` metres from the
        footprint's edge. Returns ``(x, y, yaw, cost_m)`` or a reason string.
        """
        entry = self.memory.language.find(name)
        if entry is None:
            return f"{name} is not in memory"
        footprint = (float(entry.position[0]), float(entry.position[1]),
                     max(float(entry.size[0]) / 2, 0.05), max(float(entry.size[1]) / 2, 0.05))
        return self.standing_pose_at(footprint, name, reach, blocked, avoid)

    def standing_pose_at(self, footprint, name: str = "the target", reach: float = 0.55, blocked: np.ndarray | None = None,
                         avoid=None):
        """`standing_pose` for a footprint ``(cx, cy, half_x, half_y)`` given directly (e.g. just seen).

        `avoid`: ``(x, y, radius)`` or a list of them, places not to stand (e.g. to look from another side).
        """
        from skimage.graph import MCP_Geometric

        frame = self.frame()
        blocked = self.free_where_standing(self.blocked() if blocked is None else blocked)
        cx, cy, hx, hy = (float(v) for v in footprint)
        rows, cols = np.mgrid[0:frame.shape[0], 0:frame.shape[1]]
        xs = frame.x0 + (cols + 0.5) * frame.resolution
        ys = frame.y0 + (rows + 0.5) * frame.resolution
        # distance from each cell to the object's footprint rectangle
        dx = np.maximum(np.abs(xs - cx) - hx, 0.0)
        dy = np.maximum(np.abs(ys - cy) - hy, 0.0)
        dist = np.hypot(dx, dy)
        cand = (~blocked) & (dist >= BASE_RADIUS - 0.02) & (dist <= BASE_RADIUS + reach)
        if avoid is not None:  # one (x, y, radius) or a list of them
            for ax, ay, ar in ([avoid] if np.isscalar(avoid[0]) else avoid):
                cand &= np.hypot(xs - ax, ys - ay) > ar
        if not cand.any():
            return f"no free spot within reach of {name}"
        rx, ry, _ = self.robot.pose
        start = frame.to_cell(rx, ry)
        if not frame.inside(*start):
            return "the robot is outside the map"
        cost = np.where(blocked, np.inf, 1.0)
        cost[start] = 1.0
        mcp = MCP_Geometric(cost, fully_connected=True)
        cum, _ = mcp.find_costs([start])
        # prefer close standing spots (to act on the object), then short paths
        score = np.where(cand & np.isfinite(cum), cum * frame.resolution + 2.0 * dist, np.inf)
        k = int(np.argmin(score))
        if not np.isfinite(score.flat[k]):
            return f"{name} is unreachable: no path to any spot beside it"
        r, c = divmod(k, frame.shape[1])
        x, y = frame.to_world(r, c)
        # face the nearest point of the footprint
        px, py = min(max(x, cx - hx), cx + hx), min(max(y, cy - hy), cy + hy)
        if math.hypot(px - x, py - y) < 1e-6:
            px, py = cx, cy
        return (x, y, math.atan2(py - y, px - x), float(cum[r, c] * frame.resolution))

    # ------------------------------------------------------------------ driving
    def go_to(self, x: float, y: float, yaw: float, look=None) -> NavResult:
        """Plan on the map and drive to (x, y, yaw); re-plan after a bump, at most `max_replans` times.

        `look()` is called after a bump to refresh the memory (the caller decides which cameras).
        """
        total = 0.0
        for attempt in range(self.max_replans + 1):
            blocked = self.free_where_standing(self.blocked())
            rx, ry, _ = self.robot.pose
            path = plan_path(blocked, self.frame(), (rx, ry), (x, y))
            if path is None:
                return NavResult(False, f"unreachable: no path on the map to ({x:.2f}, {y:.2f})", total,
                                 self.robot.pose, attempt)
            start = self.robot.pose
            # leaving the spot it stands on is always allowed (a chair may have been put back beside it)
            res = self.robot.drive(path, final_yaw=yaw, free_near_start=0.3)
            total += res.data.get("length_m", 0.0)
            self._mark_path(start, path, res)
            if res.ok:
                return NavResult(True, "", total, self.robot.pose, attempt)
            if "contact" not in res.data:
                return NavResult(False, res.reason, total, self.robot.pose, attempt)
            self.mark_bump(res.data["contact"])
            if look is not None:
                look()
        return NavResult(False, f"unreachable: blocked {self.max_replans + 1} times on the way to ({x:.2f}, {y:.2f})",
                         total, self.robot.pose, self.max_replans)

    def _mark_path(self, start, path, res) -> None:
        pts = [start[:2]] + list(path)
        end = self.robot.pose[:2]
        for a, b in zip(pts[:-1], pts[1:]):
            n = max(1, int(math.dist(a, b) / 0.2))
            for k in range(n + 1):
                p = (a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                self.mark_been(*p)
                if not res.ok and math.dist(p, end) < 0.1:
                    return

    def move_to(self, name: str, reach: float = 0.55, look=None, footprint=None, avoid=None) -> NavResult:
        """Go and stand beside the remembered object `name` (or the given footprint), facing it.

        After a bump the standing spot itself is chosen again on the corrected map.
        """
        total, res = 0.0, None
        for attempt in range(self.max_replans + 1):
            pose = (self.standing_pose(name, reach, avoid=avoid) if footprint is None
                    else self.standing_pose_at(footprint, name, reach, avoid=avoid))
            if isinstance(pose, str):
                return NavResult(False, pose, total, self.robot.pose, attempt, {"target": name})
            x, y, yaw, _ = pose
            saved, self.max_replans = self.max_replans, 0
            try:
                res = self.go_to(x, y, yaw, look=look)
            finally:
                self.max_replans = saved
            total += res.length_m
            if res.ok or not self.bumps or "blocked" not in res.reason:
                break
        res.length_m, res.replans = total, attempt
        res.data["target"] = name
        return res
