"""Shortest paths on 2-D occupancy grids (scikit-image's minimum-cost-path search).

A `GridFrame` ties grid cells to world metres: cell ``[row, col]`` covers
``x in [x0 + col * res, x0 + (col + 1) * res)`` and likewise ``y`` with the row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage


@dataclass(frozen=True)
class GridFrame:
    x0: float
    y0: float
    resolution: float
    shape: tuple[int, int]  # (rows, cols)

    def to_cell(self, x: float, y: float) -> tuple[int, int]:
        return (int(math.floor((y - self.y0) / self.resolution)), int(math.floor((x - self.x0) / self.resolution)))

    def to_world(self, row: int, col: int) -> tuple[float, float]:
        return (self.x0 + (col + 0.5) * self.resolution, self.y0 + (row + 0.5) * self.resolution)

    def inside(self, row: int, col: int) -> bool:
        return 0 <= row < self.shape[0] and 0 <= col < self.shape[1]


def inflate(blocked: np.ndarray, radius_m: float, resolution: float) -> np.ndarray:
    """Grow blocked cells by `radius_m` (a disc), for a robot of that radius."""
    r = int(math.ceil(radius_m / resolution))
    if r <= 0:
        return blocked.copy()
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    disc = (xx ** 2 + yy ** 2) <= (radius_m / resolution) ** 2
    return ndimage.binary_dilation(blocked, structure=disc)


def plan_path(blocked: np.ndarray, frame: GridFrame, start_xy, goal_xy) -> list[tuple[float, float]] | None:
    """Shortest 8-connected path from `start_xy` to `goal_xy` avoiding `blocked` cells.

    Returns world waypoints (the corners of the path, start excluded, goal included)
    or None when the goal is blocked or cannot be reached.
    """
    from skimage.graph import MCP_Geometric  # noqa: PLC0415

    s, g = frame.to_cell(*start_xy), frame.to_cell(*goal_xy)
    if not (frame.inside(*s) and frame.inside(*g)) or blocked[g]:
        return None
    cost = np.where(blocked, np.inf, 1.0)
    cost[s] = 1.0  # the robot may stand on an inflated cell; let it leave
    mcp = MCP_Geometric(cost, fully_connected=True)
    cum, _ = mcp.find_costs([s], [g])
    if not np.isfinite(cum[g]):
        return None
    cells = mcp.traceback(g)
    return _simplify(cells, blocked, frame, goal_xy)


def _simplify(cells, blocked, frame, goal_xy) -> list[tuple[float, float]]:
    """Drop intermediate cells while the straight line between kept cells stays free."""
    keep = [cells[0]]
    i = 0
    while i < len(cells) - 1:
        j = len(cells) - 1
        while j > i + 1 and not _line_free(cells[i], cells[j], blocked):
            j -= 1
        keep.append(cells[j])
        i = j
    pts = [frame.to_world(r, c) for r, c in keep[1:]]
    if pts:
        pts[-1] = (float(goal_xy[0]), float(goal_xy[1]))
    else:
        pts = [(float(goal_xy[0]), float(goal_xy[1]))]
    return pts


def _line_free(a, b, blocked) -> bool:
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
    rows = np.rint(np.linspace(a[0], b[0], n)).astype(int)
    cols = np.rint(np.linspace(a[1], b[1], n)).astype(int)
    return not blocked[rows, cols].any()


def path_length(start_xy, waypoints) -> float:
    pts = [tuple(start_xy)] + [tuple(p) for p in waypoints]
    return float(sum(math.dist(pts[k], pts[k + 1]) for k in range(len(pts) - 1)))
