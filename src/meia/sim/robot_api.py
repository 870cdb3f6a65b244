"""`RobotIO`: the robot's boundary, what a real robot has and nothing else.

Everything above the simulator (`meia.perception`, `meia.control`, `meia.agent`) drives
and senses the cafe through this one class, never through `CafeWorld` (DESIGN section 1a):

Sensors
    ``observe(camera)``: RGB-D images of the head, chest and waist cameras (the head's with
    segmentation); ``label(id)``: the semantic sensor that maps a segmentation id to
    ``(name, category)``, as the paper's simulator gives; ``pose`` and ``path_length_m``:
    odometry; ``joint_positions()``, ``palm_position(arm)``: the body's own kinematics;
    ``grip``: what the hand holds, because it grasped it; ``contacts``: where the body
    touched something (a point and a direction), not a map.

Actuators
    ``drive(waypoints)`` (stops at the first contact), ``turn_to(yaw)``, ``set_joints``,
    ``reach(point)``, ``grasp(name)``, ``release()``, ``hang_up()`` (let go of a tool on its
    hook), ``press(point)`` (push with the palm: whatever control is there reacts),
    ``say(text)``.

The simulator's records (device states, object poses, the true layout) stay behind this
class; the contact sensor and the grasp use them the way physics would, and say no more
than a real sensor would.

Example:
    >>> from meia.sim import CafeWorld
    >>> world = CafeWorld(seed=0)
    >>> robot = world.robot_io()
    >>> robot.observe("head").rgb.shape
    (240, 320, 3)
    >>> round(robot.pose[0], 2), round(robot.pose[1], 2)
    (2.0, 1.0)
    >>> world.close()
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from meia.sim.ginger import ActionResult
from meia.sim.robot import BASE_RADIUS
from meia.sim.types import CAMERAS, Observation

SAY_MAX_CHARS = 300
"""The longest utterance the speech display shows."""

CONTACT_MARGIN = 0.1
"""The bumper ring sits this far inside the planning radius: the body touches what comes within
``BASE_RADIUS - CONTACT_MARGIN`` of the robot's centre."""


@dataclass(frozen=True)
class Contact:
    """One bumper event: where the body touched (world x, y) and the direction from the robot's centre."""

    point: tuple[float, float]
    direction: tuple[float, float]
    robot_at: tuple[float, float]


@dataclass(frozen=True)
class GripState:
    """What the hand holds: the object it closed on (its label from the semantic sensor), the arm, the mode."""

    name: str
    arm: str
    mode: str


class RobotIO:
    """The robot's sensors and actuators in a `CafeWorld` (see the module docstring).

    Use ``world.robot_io()`` (one instance per world, cached).
    """

    cameras = CAMERAS

    def __init__(self, world):
        self._world = world
        self._robot = world.robot
        self._contact_cache: tuple[int, np.ndarray, tuple] | None = None
        self.contacts: list[Contact] = []
        self.held_notes: dict = {}
        """What the robot noted about what it holds when it grasped it (its kind, where it took it from,
        how far it hangs below the palm); kept with the body's state, cleared when the hand lets go."""

    # ------------------------------------------------------------------ sensors
    def observe(self, camera: str = "head", width: int = 320, height: int = 240) -> Observation:
        return self._robot.observe(camera, width, height)

    def label(self, obj_id: int) -> tuple[str, str] | None:
        """The semantic sensor: segmentation id -> ``(name, category)``."""
        return self._world.describe_id(int(obj_id))

    @property
    def labeler(self):
        return self.label

    @property
    def pose(self) -> tuple[float, float, float]:
        return self._robot.pose

    @property
    def path_length_m(self) -> float:
        return self._robot.path_length_m

    @property
    def joint_names(self) -> list[str]:
        return list(self._robot.joint_names)

    def joint_positions(self) -> dict[str, float]:
        return self._robot.joint_positions()

    def rest_arms(self) -> dict[str, float]:
        return self._robot.rest_arms()

    def palm_position(self, arm: str = "right") -> np.ndarray:
        return self._robot.palm_position(arm)

    @property
    def grip(self) -> GripState | None:
        g = self._robot.grip
        return None if g is None else GripState(g.name, g.arm, g.mode)

    @property
    def speech_log(self) -> list[dict]:
        return list(self._robot.speech_log)

    # ------------------------------------------------------------------ actuators
    def set_joints(self, targets: dict[str, float]) -> dict[str, float]:
        return self._robot.set_joint_positions(targets)

    def turn_to(self, yaw: float) -> None:
        """Turn in place to heading `yaw` (radians)."""
        x, y, _ = self._robot.pose
        self._robot.set_base_pose(x, y, float(yaw))

    def drive(self, waypoints, final_yaw: float | None = None, free_near_start: float = 0.0) -> ActionResult:
        """Drive through `waypoints`; the bumper stops the base at the first contact.

        On contact the result fails with ``data["contact"]`` (a `Contact`) and the event is
        appended to ``contacts``. `free_near_start`: within this distance of where the drive
        starts the bumper is not armed (the base may always back off the spot it stands on).
        """
        faults = self._world.faults
        if faults is not None and waypoints:
            faulted = self._faulty_drive(faults, list(waypoints), final_yaw, free_near_start)
            if faulted is not None:
                return faulted
        return self._drive_plain(waypoints, final_yaw, free_near_start)

    def _drive_plain(self, waypoints, final_yaw, free_near_start) -> ActionResult:
        """The drive itself, with the bumper armed and no world fault."""
        grid, frame = self._contact_grid()
        sx, sy, _ = self._robot.pose

        def free(px, py):
            if math.hypot(px - sx, py - sy) < free_near_start:
                return True
            r, c = frame.to_cell(px, py)
            return frame.inside(r, c) and not grid[r, c]

        res = self._robot.drive_path(waypoints, final_yaw=final_yaw, is_free=free)
        if not res.ok and "blocked_at" in res.data:
            contact = self._contact_at(*res.data["blocked_at"])
            self.contacts.append(contact)
            res.data = {"length_m": res.data.get("length_m", 0.0), "contact": contact}
            res.reason = (f"bumper: touched something at ({contact.point[0]:.2f}, {contact.point[1]:.2f})")
        return res

    def _faulty_drive(self, faults, waypoints, final_yaw, free_near_start) -> ActionResult | None:
        """A drive with a world fault (`meia.sim.faults`): a passer-by steps into the way (``block``), or the
        held item falls half-way (``drop``); None when neither fires (the drive goes on as usual)."""
        from meia.sim.faults import passer_by  # noqa: PLC0415

        x, y, _ = self._robot.pose
        pts = [(x, y), *[(float(p[0]), float(p[1])) for p in waypoints]]
        seg = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:])]
        total = sum(seg)
        if total > 1.6 and faults.fires("block"):
            name = passer_by(self._world, pts, min(1.1, 0.5 * total))
            if name is not None:
                faults.note("block", f"{name} stepped into the robot's path", self._world.frames)
                try:
                    res = self._drive_plain(waypoints, final_yaw, free_near_start)
                finally:
                    self._world.remove_object(name)  # the passer-by walks on
                    self._touched()
                return res
        g = self._robot.grip
        if g is not None and self._world.objects[g.name].kind == "item" and total > 0.5 and faults.fires("drop"):
            half, walked, first = total / 2, 0.0, []
            for (a, b), d in zip(zip(pts, pts[1:]), seg):
                if walked + d >= half:
                    t = (half - walked) / d if d else 0.0
                    first.append((a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t))
                    break
                first.append(b)
                walked += d
            res = self._drive_plain(first, None, free_near_start)
            if not res.ok:
                return res
            dropped = g.name
            self._robot.release(settle_steps=120)
            self.held_notes = {}
            self._touched()
            faults.note("drop", f"{dropped} fell from the hand on the way", self._world.frames)
            rest = self._drive_plain(waypoints[len(first) - 1:], final_yaw, 0.0)
            rest.data["length_m"] = rest.data.get("length_m", 0.0) + res.data.get("length_m", 0.0)
            return rest
        return None

    def shift(self, x: float, y: float, yaw: float, free_near_start: float = 0.0, step: float = 0.03) -> ActionResult:
        """A short omnidirectional base move: straight to (x, y) while turning evenly to `yaw`.

        Unlike `drive` the base does not turn to face the way (a held chair keeps its place
        relative to the hand and turns with the base). The bumper is armed as in `drive`
        (what the hand holds is no obstacle to it), except within `free_near_start` metres of
        the start. For the last half metre or so, e.g. carrying a chair to its seat.
        """
        grid, frame = self._contact_grid()
        sx, sy, syaw = self._robot.pose
        dist = math.hypot(x - sx, y - sy)
        dyaw = (float(yaw) - syaw + math.pi) % (2 * math.pi) - math.pi
        n = max(1, int(math.ceil(max(dist / step, abs(dyaw) / 0.05))))
        driven = 0.0
        for k in range(1, n + 1):
            px, py = sx + (x - sx) * k / n, sy + (y - sy) * k / n
            if math.hypot(px - sx, py - sy) >= free_near_start:
                r, c = frame.to_cell(px, py)
                if not (frame.inside(r, c) and not grid[r, c]):
                    self._robot.path_length_m += driven
                    contact = self._contact_at(px, py)
                    self.contacts.append(contact)
                    return ActionResult(False, f"bumper: touched something at ({contact.point[0]:.2f}, {contact.point[1]:.2f})",
                                        {"length_m": driven, "contact": contact})
            self._robot.set_base_pose(px, py, syaw + dyaw * k / n)
            driven += dist / n
        self._robot.path_length_m += driven
        return ActionResult(True, "", {"length_m": driven})

    def reach(self, point, arm: str = "right"):
        """Move the palm to `point` by inverse kinematics; a held tool wipes what it passes over."""
        res = self._robot.reach(point, arm=arm)
        g = self._robot.grip
        if res.ok and g is not None and self._world.objects[g.name].kind == "tool":
            self._world.tool_stroke(g.name)
            self._touched()
        return res

    def grasp(self, name: str, arm: str = "right", mode: str = "grasp") -> ActionResult:
        """Close the hand (or the suction cup) on `name`, the object the cameras labelled, at the palm."""
        res = self._robot.grasp(name, arm=arm, mode=mode)
        if res.ok:
            self.held_notes = {}
            faults = self._world.faults
            if faults is not None and mode == "grasp" and self._world.objects[name].kind == "item" \
                    and faults.fires("slip"):
                self._robot.release(settle_steps=120)
                faults.note("slip", f"{name} slipped from the {arm} hand", self._world.frames)
                res = ActionResult(False, f"the grip slipped: {name} fell from the hand", {"slipped": name})
        self._touched()
        return res

    def release(self, settle_steps: int = 240) -> ActionResult:
        res = self._robot.release(settle_steps=settle_steps)
        self.held_notes = {}
        self._touched()
        return res

    def hang_up(self) -> ActionResult:
        """Let go of a held tool on the hook it is held against (it stays there)."""
        g = self._robot.grip
        if g is None:
            return ActionResult(False, "hand empty: nothing to hang up")
        res = self._world.hang_tool(g.name)
        if not res.ok:
            return res
        self._robot.release(settle_steps=0)
        self._world.make_static(g.name)
        self.held_notes = {}
        self._touched()
        return ActionResult(True, "", {"released": g.name})

    def press(self, point, arm: str | None = None) -> ActionResult:
        """Push the palm against `point`; a control there (button, switch, machine) reacts.

        ``data["clicked"]`` says whether something gave way under the palm (as a finger
        feels a button), not what it was.
        """
        arms = (arm,) if arm else self._arms_for(point)
        res = None
        for a in arms:
            res = self._robot.reach(point, arm=a)
            if res.ok:
                arm = a
                break
        if res is None or not res.ok:
            return res
        palm = self._robot.palm_position(arm)
        faults = self._world.faults
        if faults is not None and faults.fires("miss"):  # the press does not register
            faults.note("miss", "a press did not register", self._world.frames)
            clicked = False
        else:
            clicked = self._world.press_at(palm)
        self._touched()
        return ActionResult(True, "", {"clicked": clicked, "error_m": float(np.linalg.norm(palm - np.asarray(point))),
                                       "arm": arm})

    def say(self, text: str) -> ActionResult:
        """Show `text` on the chest display. The words come from models and guests, so the display
        driver redacts secrets (API keys and the like, `meia.models.base.redact`), folds whitespace and
        shows at most `SAY_MAX_CHARS` characters (the rest cut with an ellipsis)."""
        from meia.models.base import redact

        text = " ".join(redact(str(text)).split())
        if len(text) > SAY_MAX_CHARS:
            text = text[: SAY_MAX_CHARS - 3].rstrip() + "..."
        return self._robot.say(text)

    # ------------------------------------------------------------------ internals
    def _arms_for(self, point) -> tuple[str, str]:
        x, y, yaw = self._robot.pose
        side = -math.sin(yaw) * (point[0] - x) + math.cos(yaw) * (point[1] - y)
        return ("left", "right") if side > 0 else ("right", "left")

    def _touched(self) -> None:
        """Something may have moved: the contact model is rebuilt before the next drive."""
        self._contact_cache = None

    def _contact_grid(self):
        """Where the bumper ring would touch something (the physics of the contact sensor)."""
        from meia.common.gridpath import GridFrame, inflate  # noqa: PLC0415

        version = self._world.version
        if self._contact_cache is None or self._contact_cache[0] != version:
            bounds = self._world.NAV_BOUNDS
            res = 0.05
            occ = self._world.occupancy(res, bounds=bounds)
            frame = GridFrame(bounds[0][0], bounds[1][0], res, occ.shape)
            self._contact_cache = (version, inflate(occ, BASE_RADIUS - CONTACT_MARGIN, res), (frame, occ))
        grid, (frame, _) = self._contact_cache[1], self._contact_cache[2]
        return grid, frame

    def _contact_at(self, px: float, py: float) -> Contact:
        """The bumper's reading when the centre was stopped at (px, py): the nearest touched point."""
        _, (frame, occ) = self._contact_cache[1], self._contact_cache[2]
        reach = BASE_RADIUS - CONTACT_MARGIN + 0.1
        r0, c0 = frame.to_cell(px, py)
        k = int(math.ceil(reach / frame.resolution)) + 1
        rs = slice(max(r0 - k, 0), min(r0 + k + 1, frame.shape[0]))
        cs = slice(max(c0 - k, 0), min(c0 + k + 1, frame.shape[1]))
        rr, cc = np.nonzero(occ[rs, cs])
        x, y, _ = self._robot.pose
        if len(rr) == 0:
            point = (px, py)
        else:
            xs = frame.x0 + (cc + cs.start + 0.5) * frame.resolution
            ys = frame.y0 + (rr + rs.start + 0.5) * frame.resolution
            j = int(np.argmin(np.hypot(xs - px, ys - py)))
            point = (float(xs[j]), float(ys[j]))
        d = np.array(point) - np.array([x, y])
        n = float(np.linalg.norm(d))
        direction = (float(d[0] / n), float(d[1] / n)) if n > 1e-9 else (math.cos(self.pose[2]), math.sin(self.pose[2]))
        return Contact(point, direction, (float(x), float(y)))


__all__ = ["RobotIO", "Contact", "GripState", "CONTACT_MARGIN", "BASE_RADIUS"]
