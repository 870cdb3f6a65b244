"""Frontier exploration: the robot drives and looks until its memory covers the reachable floor.

Starting where it stands (near the door), the robot looks around (front, left, rear,
right: head and waist cameras at each heading), then repeatedly picks a frontier of its
floor plan (free cells beside unexplored ones), drives to a viewpoint near it on its own
occupancy grid and looks around again. It stops when no reachable frontier is left or
after ``max_viewpoints``.
"""

from __future__ import annotations

import contextlib
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from meia.control.navigation import Navigator

LOOK_CAMERAS = ("head", "waist")


@dataclass
class ExploreReport:
    viewpoints: int = 0
    frames: int = 0
    path_m: float = 0.0
    seconds: float = 0.0
    unreachable: int = 0
    bump_looks: int = 0
    poses: list = field(default_factory=list)


def look_around(robot, memory, cameras=LOOK_CAMERAS, directions: int = 4, width: int = 320, height: int = 240) -> int:
    """Turn to `directions` headings and feed every camera's image into `memory`; returns frames.

    `robot` is the `RobotIO`."""
    _, _, yaw = robot.pose
    frames = 0
    for k in range(directions):
        robot.turn_to(yaw + 2 * math.pi * k / directions)
        obs = [robot.observe(cam, width, height) for cam in cameras]
        memory.update(obs, robot.label)
        frames += len(obs)
    robot.turn_to(yaw)
    return frames


def look(robot, memory, cameras=("head",), width: int = 320, height: int = 240) -> int:
    """One look straight ahead with `cameras`, fed into `memory`."""
    obs = [robot.observe(cam, width, height) for cam in cameras]
    memory.update(obs, robot.label)
    return len(obs)


class Explorer:
    """Frontier-based exploration feeding a `MultimodalMemory`.

    Args:
        robot, memory: the robot (`RobotIO`) and the memory to fill.
        max_viewpoints: bound on the viewpoints visited after the first look.
        min_frontier: frontier clusters with fewer cells are ignored (noise).
        view_radius: a viewpoint is a reachable free cell within this many metres of
            the frontier it is meant to reveal.
        min_unknown: unexplored regions of fewer cells make no frontier (the pockets a cleaner
            floor plan leaves behind furniture; 200 cells = 0.5 m^2 at 5 cm).
    """

    def __init__(self, robot, memory, max_viewpoints: int = 40, min_frontier: int = 12, view_radius: float = 1.2,
                 min_unknown: int = 200):
        self.robot = robot
        self.memory = memory
        self.nav = Navigator(robot, memory)
        self.max_viewpoints = max_viewpoints
        self.min_frontier = min_frontier
        self.view_radius = view_radius
        self.min_unknown = int(min_unknown)
        self._tried = None

    def frontiers(self) -> tuple[np.ndarray, int]:
        """Labelled frontier clusters (free cells 8-adjacent to unknown cells) and their count."""
        from meia.perception.image_memory import FREE, UNKNOWN

        occ = self.memory.image.occupancy()
        unknown = (occ == UNKNOWN) & ~self.nav._been
        if self.min_unknown > 1:
            # pockets of unknown floor smaller than this (behind a chair leg, under a table) are not
            # worth a trip: only larger unexplored regions make frontiers
            lab, n = ndimage.label(unknown)
            if n:
                sizes = np.bincount(lab.reshape(-1), minlength=n + 1)
                big = sizes >= self.min_unknown
                big[0] = False
                unknown = big[lab]
        near_unknown = ndimage.binary_dilation(unknown, structure=np.ones((3, 3), bool))
        front = (occ == FREE) & near_unknown
        if self._tried is not None:
            front &= ~self._tried
        labels, n = ndimage.label(front, structure=np.ones((3, 3), bool))
        return labels, n

    def next_viewpoint(self):
        """The best (frontier size per metre of path) reachable viewpoint, or None."""
        from skimage.graph import MCP_Geometric

        labels, n = self.frontiers()
        self._labels = labels  # the clusters this choice was made among (`run` marks the one tried)
        if n == 0:
            return None
        frame = self.nav.frame()
        blocked = self.nav.blocked()
        rx, ry, _ = self.robot.pose
        start = frame.to_cell(rx, ry)
        cost = np.where(blocked, np.inf, 1.0)
        cost[start] = 1.0
        cum, _ = MCP_Geometric(cost, fully_connected=True).find_costs([start])
        sizes = ndimage.sum_labels(np.ones_like(labels), labels, index=np.arange(1, n + 1))
        centres = ndimage.center_of_mass(np.ones_like(labels), labels, index=np.arange(1, n + 1))
        reach = np.isfinite(cum)
        rad = int(math.ceil(self.view_radius / frame.resolution))
        best, best_score = None, -1.0
        for k in np.argsort(-sizes):
            if sizes[k] < self.min_frontier:
                break
            r0, c0 = int(round(centres[k][0])), int(round(centres[k][1]))
            rs = slice(max(r0 - rad, 0), min(r0 + rad + 1, frame.shape[0]))
            cs = slice(max(c0 - rad, 0), min(c0 + rad + 1, frame.shape[1]))
            win = np.where(reach[rs, cs], cum[rs, cs], np.inf)
            if not np.isfinite(win).any():
                continue
            rr, cc = np.mgrid[rs, cs]
            d_front = np.hypot(rr - r0, cc - c0) * frame.resolution
            win = np.where(d_front <= self.view_radius, win, np.inf)
            j = int(np.argmin(win))
            if not np.isfinite(win.flat[j]):
                continue
            path_m = float(win.flat[j]) * frame.resolution
            score = float(sizes[k]) / (1.0 + path_m)
            if score > best_score:
                vr, vc = int(rr.flat[j]), int(cc.flat[j])
                x, y = frame.to_world(vr, vc)
                fx, fy = frame.to_world(r0, c0)
                yaw = math.atan2(fy - y, fx - x) if (abs(fx - x) + abs(fy - y)) > 1e-6 else self.robot.pose[2]
                best, best_score = (x, y, yaw, k + 1), score
        return best

    def run(self, progress=None) -> ExploreReport:
        rep = ExploreReport()
        t0 = time.perf_counter()
        rep.frames += look_around(self.robot, self.memory)
        rep.poses.append(self.robot.pose)
        self._tried = np.zeros(self.memory.image.shape, dtype=bool)
        start_len = self.robot.path_length_m
        while rep.viewpoints < self.max_viewpoints:
            vp = self.next_viewpoint()
            if vp is None:
                break
            x, y, yaw, label = vp
            labels = self._labels  # as frontiers() gives now: nothing has changed since next_viewpoint
            def bump_look():  # after a bump: one look ahead, counted like every other frame
                rep.frames += look(self.robot, self.memory)
                rep.bump_looks += 1

            res = self.nav.go_to(x, y, yaw, look=bump_look)
            self._tried |= labels == label  # each frontier is tried once from here
            if not res.ok:
                rep.unreachable += 1
            rep.viewpoints += 1
            rep.frames += look_around(self.robot, self.memory)
            rep.poses.append(self.robot.pose)
            if progress is not None:
                progress(rep)
        rep.path_m = self.robot.path_length_m - start_len
        rep.seconds = time.perf_counter() - t0
        return rep


@contextlib.contextmanager
def explore_progress(max_viewpoints: int, enabled: bool | None = None, stream=None):
    """A progress bar for `Explorer.run` on a terminal (rich, drawn on stderr); yields the callback.

    Args:
        max_viewpoints: the bound, the bar's length (exploration usually stops earlier, at 100%).
        enabled: ``None`` shows it only when stdout is a terminal; callers pass ``False`` under
            ``--json`` so machine output stays clean.
        stream: where to draw (stderr by default).

    Yields:
        ``progress(report)`` for `Explorer.run`, or ``None`` when disabled.
    """
    if enabled is None:
        enabled = sys.stdout.isatty()
    if not enabled:
        yield None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("exploring"), BarColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                  console=Console(file=stream or sys.stderr), transient=True) as bar:
        task = bar.add_task("viewpoint 0", total=max(1, int(max_viewpoints)))

        def progress(rep: ExploreReport) -> None:
            bar.update(task, completed=rep.viewpoints,
                       description=f"viewpoint {rep.viewpoints}/{max_viewpoints}, {rep.frames} frames")

        yield progress
        bar.update(task, completed=max(1, int(max_viewpoints)))
