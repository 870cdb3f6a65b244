"""The robot's interface: cameras, joints, IK, grasp/suction/release, base motion, speech.

`Robot` is created by `CafeWorld`; use ``world.robot``.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from meia.errors import BadInput
from meia.sim.robot import (
    BASE_RADIUS, BODY_JOINTS, CAMERA_SPECS, FINGER_CLOSED, FLIP_Y, HAND_JOINTS, HEAD_PITCH_DEFAULT, OPTICAL_IN_LINK,
    LINK_ALIASES, build_body, intrinsics_for, limit, quat_yaw, wrap_angle,
)
from meia.sim.types import CAMERAS, NO_OBJECT, Observation

ARMS = ("left", "right")


@dataclass
class ActionResult:
    """What a robot action did: ``ok``, a reason when it failed, and numbers worth keeping."""

    ok: bool
    reason: str = ""
    data: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok


@dataclass
class Grip:
    body: int
    name: str
    arm: str
    mode: str  # grasp | suction
    constraint: int
    offset: tuple  # object position relative to the palm, in the base's heading frame
    orn: tuple  # object orientation in the base's heading frame


class Robot:
    """The Ginger-like robot in a `CafeWorld`.

    Base pose is ``(x, y, yaw)`` on the floor; joints are named (`BODY_JOINTS`,
    `HAND_JOINTS`). Images come from `observe`. Distances driven are summed in
    ``path_length_m``.
    """

    def __init__(self, world, pose=(2.0, 1.0, math.pi / 2)):
        self.world = world
        self.c = world.client
        self.body, defined = build_body(self.c)
        # PyBullet stores links depth-first, not in definition order; its link names
        # "link<k>" keep the definition index k - 1
        self.link_names = [defined[int(self.c.getJointInfo(self.body, j)[12].decode()[4:]) - 1]
                           for j in range(self.c.getNumJoints(self.body))]
        self.link = {n: i for i, n in enumerate(self.link_names)}
        self.link.update({alias: self.link[n] for alias, n in LINK_ALIASES.items()})
        self.joint_names = BODY_JOINTS + HAND_JOINTS
        self.joint_index = {n: self.link[n] for n in self.joint_names}
        self.path_length_m = 0.0
        self.frames = 0
        self.speech_log: list[dict] = []
        self.grip: Grip | None = None
        self._texdir: tempfile.TemporaryDirectory | None = None
        self._movable = [self.link[n] for n in self.link_names if self.c.getJointInfo(self.body, self.link[n])[2] != self.c.JOINT_FIXED]
        self.set_joint_positions({"neck_pitch": HEAD_PITCH_DEFAULT, **self.rest_arms()})
        self.set_base_pose(*pose)

    # ------------------------------------------------------------------ base
    @property
    def pose(self) -> tuple[float, float, float]:
        pos, orn = self.c.getBasePositionAndOrientation(self.body)
        yaw = self.c.getEulerFromQuaternion(orn)[2]
        return (float(pos[0]), float(pos[1]), float(yaw))

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        """Place the base exactly at (x, y) facing `yaw` (radians); a held object comes along."""
        self.c.resetBasePositionAndOrientation(self.body, [float(x), float(y), 0.0], quat_yaw(float(yaw)))
        self._carry()

    def drive_path(self, waypoints, final_yaw: float | None = None, is_free=None, step: float = 0.05) -> ActionResult:
        """Drive through `waypoints` [(x, y), ...] in steps of `step` metres, turning to face the way.

        `is_free(x, y) -> bool` is checked at every step; the robot stops before the
        first blocked point and the result says where. The distance driven is added to
        ``path_length_m`` and returned as ``data["length_m"]``.
        """
        x, y, yaw = self.pose
        driven = 0.0
        for wx, wy in waypoints:
            dx, dy = wx - x, wy - y
            dist = math.hypot(dx, dy)
            if dist < 1e-9:
                continue
            yaw = math.atan2(dy, dx)
            n = max(1, int(math.ceil(dist / step)))
            for k in range(1, n + 1):
                px, py = x + dx * k / n, y + dy * k / n
                if is_free is not None and not is_free(px, py):
                    self.path_length_m += driven
                    return ActionResult(False, f"path blocked at ({px:.2f}, {py:.2f})", {"length_m": driven, "blocked_at": (px, py)})
                self.set_base_pose(px, py, yaw)
                driven += dist / n
            x, y = wx, wy
        if final_yaw is not None:
            yaw = final_yaw
        self.set_base_pose(x, y, yaw)
        self.path_length_m += driven
        return ActionResult(True, "", {"length_m": driven})

    # ------------------------------------------------------------------ joints
    def rest_arms(self) -> dict[str, float]:
        return {f"{s}_shoulder_roll": sgn * 0.12 for s, sgn in (("left", 1), ("right", -1))} | {
            f"{s}_elbow_pitch": -0.3 for s in ARMS}

    def joint_positions(self) -> dict[str, float]:
        return {n: float(self.c.getJointState(self.body, self.joint_index[n])[0]) for n in self.joint_names}

    def set_joint_positions(self, targets: dict[str, float]) -> dict[str, float]:
        """Set joints exactly (clamped to their limits) and hold them with position motors."""
        applied = {}
        for name, value in targets.items():
            if name not in self.joint_index:
                raise BadInput(f"unknown joint {name!r}; joints are {', '.join(self.joint_names)}")
            lo, hi = limit(name)
            v = float(min(max(value, lo), hi))
            j = self.joint_index[name]
            self.c.resetJointState(self.body, j, v)
            self.c.setJointMotorControl2(self.body, j, self.c.POSITION_CONTROL, targetPosition=v, force=500)
            applied[name] = v
        self._carry()
        return applied

    # ------------------------------------------------------------------ cameras
    def link_pose(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and 3x3 rotation of a link frame."""
        st = self.c.getLinkState(self.body, self.link[link], computeForwardKinematics=True)
        return np.array(st[4]), np.array(self.c.getMatrixFromQuaternion(st[5])).reshape(3, 3)

    def camera_pose_world(self, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """The optical frame's world position and rotation (columns: right, down, forward)."""
        pos, rot = self.link_pose(CAMERA_SPECS[camera].link)
        return pos, rot @ OPTICAL_IN_LINK

    def observe(self, camera: str = "head", width: int = 320, height: int = 240,
                ground_truth_labels: bool = False) -> Observation:
        """Render one RGB-D image (and segmentation on the head) with its calibration.

        `ground_truth_labels` attaches the segmentation to the chest and waist images too:
        for evaluating perception against the simulator only (the robot's own chest and
        waist cameras have no segmentation, as in the paper).
        """
        if camera not in CAMERAS:
            raise BadInput(f"unknown camera {camera!r}; cameras are {', '.join(CAMERAS)}")
        if not (16 <= int(width) <= 2048 and 16 <= int(height) <= 2048):
            raise BadInput(f"bad image size {width}x{height}: each side must be in [16, 2048]")
        spec = CAMERA_SPECS[camera]
        eye, r_opt = self.camera_pose_world(camera)
        fwd, down = r_opt[:, 2], r_opt[:, 1]
        view = self.c.computeViewMatrix(eye.tolist(), (eye + fwd).tolist(), (-down).tolist())
        proj = self.c.computeProjectionMatrixFOV(spec.vfov_deg, width / height, spec.near, spec.far)
        light = self.world.lighting()
        _, _, rgba, zbuf, seg = self.c.getCameraImage(
            int(width), int(height), view, proj, renderer=self.c.ER_TINY_RENDERER, shadow=0, **light)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()
        z = np.asarray(zbuf, dtype=np.float64).reshape(height, width)
        n, f = spec.near, spec.far
        depth = (f * n / (f - (f - n) * z)).astype(np.float32)
        depth[z >= 1.0 - 1e-7] = 0.0  # nothing hit within the far plane: a hole
        # self-filtering: the robot knows its own body and what it holds (its kinematic model),
        # so those pixels carry no depth and no label; they are not the room
        raw = np.asarray(seg, dtype=np.int64).reshape(height, width)
        own = raw == self.body
        if self.grip is not None:
            own |= raw == self.grip.body
        depth[own] = 0.0
        segmentation = None
        if camera == "head" or ground_truth_labels:
            segmentation = self.world.body_ids_to_object_ids(raw)
            segmentation[own] = NO_OBJECT
        base_pos, base_orn = self.c.getBasePositionAndOrientation(self.body)
        r_base = np.array(self.c.getMatrixFromQuaternion(base_orn)).reshape(3, 3)
        # camera -> ginger extrinsics (paper Eq. 2) in the left-handed ginger frame
        r_cam_body = r_base.T @ r_opt
        t_cam_body = r_base.T @ (eye - np.array(base_pos))
        self.frames += 1
        self.world.frames += 1
        return Observation(
            camera=camera, rgb=rgb, depth=depth, segmentation=segmentation,
            intrinsics=intrinsics_for(int(width), int(height), spec.vfov_deg),
            cam_R=FLIP_Y @ r_cam_body, cam_T=FLIP_Y @ t_cam_body,
            robot_euler=np.array(self.c.getEulerFromQuaternion(base_orn)), robot_T=np.array(base_pos),
            frame=self.world.frames,
        )

    def look_around(self, camera: str = "head", width: int = 320, height: int = 240, directions: int = 4) -> list[Observation]:
        """Turn in place to `directions` headings (front, left, rear, right for 4) and take an image at each."""
        x, y, yaw = self.pose
        out = []
        for k in range(directions):
            self.set_base_pose(x, y, wrap_angle(yaw + 2 * math.pi * k / directions))
            out.append(self.observe(camera, width, height))
        self.set_base_pose(x, y, yaw)
        return out

    # ------------------------------------------------------------------ IK and hands
    def palm_position(self, arm: str = "right") -> np.ndarray:
        return self.link_pose(f"{_arm(arm)}_palm")[0]

    def reach(self, point, arm: str = "right", tolerance: float = 0.02, iterations: int = 8) -> ActionResult:
        """Move `arm`'s palm to a world `point` by inverse kinematics (waist and arm joints).

        Fails, with the joints restored, when the best solution is farther than
        `tolerance` metres from the point.
        """
        arm = _arm(arm)
        target = np.asarray(point, dtype=float)
        before = self.joint_positions()
        movable = [self.link_names[j] for j in self._movable]
        used = [n for n in movable if n.startswith(arm + "_") and n not in HAND_JOINTS] + ["waist_yaw", "waist_pitch"]
        damping = [0.01 if n in used else 10.0 for n in movable]
        ee = self.link[f"{arm}_palm"]
        err = float("inf")
        for _ in range(iterations):
            sol = self.c.calculateInverseKinematics(self.body, ee, target.tolist(), jointDamping=damping,
                                                    maxNumIterations=200, residualThreshold=1e-5)
            self.set_joint_positions({n: v for n, v in zip(movable, sol) if n in used})
            err = float(np.linalg.norm(self.palm_position(arm) - target))
            if err < tolerance / 4:
                break
        if err > tolerance:
            self.set_joint_positions({n: before[n] for n in used})
            return ActionResult(False, f"IK out of reach: {arm} palm ends {err:.3f} m from the target", {"error_m": err})
        return ActionResult(True, "", {"error_m": err})

    def close_hand(self, arm: str = "right", amount: float = 1.0) -> None:
        arm = _arm(arm)
        self.set_joint_positions({f"{arm}_{f}": FINGER_CLOSED * amount for f in ("thumb", "index", "middle", "ring", "little")})

    def grasp(self, name: str, arm: str = "right", mode: str = "grasp", max_gap: float = 0.12) -> ActionResult:
        """Attach object `name` to the palm with a fixed constraint.

        `mode` is ``"grasp"`` (the fingers close round it) or ``"suction"`` (held at
        the palm, fingers open). The object must be within `max_gap` metres of the
        palm: reach first.
        """
        arm = _arm(arm)
        if mode not in ("grasp", "suction"):
            raise BadInput(f"unknown grip mode {mode!r}; use 'grasp' or 'suction'")
        if self.grip is not None:
            return ActionResult(False, f"hand full: already holding {self.grip.name}")
        obj = self.world.object(name)
        pos, orn = self.c.getBasePositionAndOrientation(obj.body)
        palm, _ = self.link_pose(f"{arm}_palm")
        lo, hi = self.world.aabb(name)
        gap = float(np.linalg.norm(palm - np.clip(palm, lo, hi)))  # palm to the object's nearest part
        if gap > max_gap:
            return ActionResult(False, f"{name} is {gap:.2f} m from the {arm} palm (more than {max_gap} m): reach it first",
                                {"gap_m": gap})
        self.world.make_dynamic(name)
        # the wrist keeps the object upright: its offset from the palm is held in the base's
        # heading frame (world axes turned by the base yaw), not in the palm's tilting frame
        yaw = self.pose[2]
        offset = _rot_z(-yaw) @ (np.array(pos) - palm)
        orn_rel = self.c.multiplyTransforms([0, 0, 0], quat_yaw(-yaw), [0, 0, 0], orn)[1]
        cid = self._attach(arm, obj.body)
        self.grip = Grip(obj.body, name, arm, mode, cid, tuple(offset), tuple(orn_rel))
        if mode == "grasp":
            self.close_hand(arm, 0.6)
        self.world.held = name
        return ActionResult(True, "", {"gap_m": gap})

    def release(self, settle_steps: int = 240) -> ActionResult:
        """Remove the grip constraint, open the hand and let the object fall and settle."""
        if self.grip is None:
            return ActionResult(False, "hand empty: nothing to release")
        g = self.grip
        self.c.removeConstraint(g.constraint)
        self.grip = None
        self.world.held = None
        self.close_hand(g.arm, 0.0)
        for _ in range(settle_steps):
            self.c.stepSimulation()
        return ActionResult(True, "", {"released": g.name})

    def _attach(self, arm: str, body: int) -> int:
        """A fixed constraint holding `body` where it is now relative to the palm."""
        st = self.c.getLinkState(self.body, self.link[f"{arm}_palm"], computeForwardKinematics=True)
        pos, orn = self.c.getBasePositionAndOrientation(body)
        inv_pos, inv_orn = self.c.invertTransform(st[4], st[5])
        off_pos, off_orn = self.c.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        cid = self.c.createConstraint(self.body, self.link[f"{arm}_palm"], body, -1, self.c.JOINT_FIXED, [0, 0, 0],
                                      parentFramePosition=off_pos, childFramePosition=[0, 0, 0], parentFrameOrientation=off_orn)
        self.c.changeConstraint(cid, maxForce=200)
        return cid

    def _carry(self) -> None:
        """After a kinematic move, put a held object back at its (upright) offset from the palm."""
        g = self.grip
        if g is None:
            return
        palm, _ = self.link_pose(f"{g.arm}_palm")
        yaw = self.pose[2]
        pos = palm + _rot_z(yaw) @ np.array(g.offset)
        orn = self.c.multiplyTransforms([0, 0, 0], quat_yaw(yaw), [0, 0, 0], g.orn)[1]
        self.c.resetBasePositionAndOrientation(g.body, pos.tolist(), orn)
        self.c.resetBaseVelocity(g.body, [0, 0, 0], [0, 0, 0])
        self.c.removeConstraint(g.constraint)
        g.constraint = self._attach(g.arm, g.body)

    # ------------------------------------------------------------------ speech display
    def say(self, text: str) -> ActionResult:
        """Show `text` on the chest display (a rendered texture) and log it."""
        text = str(text).strip()
        if not text:
            return ActionResult(False, "nothing to say: empty text")
        from PIL import Image, ImageDraw  # noqa: PLC0415

        if self._texdir is None:
            self._texdir = tempfile.TemporaryDirectory(prefix="meia-display-")
        img = Image.new("RGB", (256, 128), (10, 12, 30))
        draw = ImageDraw.Draw(img)
        words, lines, line = text.split(), [], ""
        for w in words:
            if len(line) + len(w) + 1 > 30:
                lines.append(line)
                line = w
            else:
                line = f"{line} {w}".strip()
        lines.append(line)
        for k, ln in enumerate(lines[:9]):
            draw.text((6, 4 + 13 * k), ln, fill=(230, 240, 255))
        path = Path(self._texdir.name) / f"say_{len(self.speech_log):04d}.png"
        img.save(path)
        tex = self.c.loadTexture(str(path))
        self.c.changeVisualShape(self.body, self.link["display"], textureUniqueId=tex, rgbaColor=[1, 1, 1, 1])
        self.speech_log.append({"frame": self.world.frames, "text": text})
        return ActionResult(True, "", {"text": text})

    def close(self) -> None:
        if self._texdir is not None:
            self._texdir.cleanup()
            self._texdir = None


def _rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _arm(arm: str) -> str:
    if arm not in ARMS:
        raise BadInput(f"unknown arm {arm!r}; use 'left' or 'right'")
    return arm


__all__ = ["Robot", "ActionResult", "BASE_RADIUS"]
