"""Plain data that leaves the simulator: camera images with their calibration.

Axis conventions (stated once; perception and tests rely on them)
-----------------------------------------------------------------
* **World** (W): right-handed, z up, metres, floor at z = 0. The default cafe spans
  x in [0, 20], y in [0, 14].
* **Camera** (C): the pinhole/OpenCV frame, x right, y down, z along the optical axis.
  A pixel (i, j) is column i, row j. Depth is the distance along the optical axis
  (``z_c``), so paper Eq. 1 applies directly: ``x_c = (i - cx) / fx * d``,
  ``y_c = (j - cy) / fy * d``, ``z_c = d``.
* **Ginger** (G): the robot frame of the paper. Origin on the floor under the base
  centre, x forward, **y to the robot's right**, z up (a left-handed frame, as in the
  UE5 simulator of the paper). The camera extrinsics ``cam_R``, ``cam_T`` map camera
  coordinates into it (paper Eq. 2: ``p_g = R p_c + T``); ``cam_R`` therefore has
  determinant -1.
* **Robot pose in the world**: Euler angles ``(alpha, beta, gamma)`` about x, y, z,
  ``R_g = R_z(gamma) R_y(beta) R_x(alpha)`` (paper Eqs. 3-5) and translation ``T_g``.
  Paper Eq. 6 flips the ginger y axis back into the right-handed world:
  ``p_w = R_g [x_g, -y_g, z_g] + T_g``.

Nothing here carries ground-truth object positions: an `Observation` is what a
real robot would get from its cameras and odometry.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CAMERAS = ("head", "chest", "waist")
"""The robot's cameras. All give RGB and depth; only the head gives segmentation."""

MODALITIES = {"head": ("rgb", "depth", "segmentation"), "chest": ("rgb", "depth"), "waist": ("rgb", "depth")}

NO_OBJECT = -1
"""Segmentation value of pixels that show no named object (sky beyond the far plane)."""


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of one image (pixels)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def to_dict(self) -> dict:
        return {"width": self.width, "height": self.height, "fx": self.fx, "fy": self.fy, "cx": self.cx, "cy": self.cy}


@dataclass
class Observation:
    """One camera image with everything needed to place its pixels in the world.

    Attributes:
        camera: ``"head"``, ``"chest"`` or ``"waist"``.
        rgb: ``(H, W, 3)`` uint8.
        depth: ``(H, W)`` float32 metres along the optical axis; ``0.0`` marks a pixel
            with no valid return (treat it as a hole and skip it). Pixels showing the robot's
            own body or the object in its hand are self-filtered to 0 as well.
        segmentation: ``(H, W)`` int32 object ids (``NO_OBJECT`` where none), head only;
            ``None`` for the other cameras. Map ids to names with ``CafeWorld.describe_id``.
        intrinsics: the image's `CameraIntrinsics`.
        cam_R, cam_T: camera -> ginger extrinsics (paper Eq. 2), see the module docstring.
        robot_euler: ``(alpha, beta, gamma)`` radians, the robot's Euler angles (Eqs. 3-5).
        robot_T: ``(3,)`` the robot's translation ``T_g`` in the world (Eq. 6).
        frame: a running index of images taken in this world.
    """

    camera: str
    rgb: np.ndarray
    depth: np.ndarray
    segmentation: np.ndarray | None
    intrinsics: CameraIntrinsics
    cam_R: np.ndarray
    cam_T: np.ndarray
    robot_euler: np.ndarray
    robot_T: np.ndarray
    frame: int = 0
    meta: dict = field(default_factory=dict)
