"""The paper's coordinate chain, pixel -> camera -> ginger -> world (MEIA Eqs. 1-6), and back.

Conventions are those of `meia.sim.types` (stated there once):

* pixel ``(i, j)``: column ``i``, row ``j``; ``depth`` is ``z_c``, the distance along the
  optical axis (Eq. 1);
* camera: OpenCV frame, x right, y down, z forward;
* ginger: x forward, y to the robot's right, z up (left-handed); ``p_g = R p_c + T``
  (Eq. 2), so the extrinsic ``R`` has determinant -1;
* world: ``p_w = R_g [x_g, -y_g, z_g] + T_g`` with ``R_g = R_z(gamma) R_y(beta) R_x(alpha)``
  (Eqs. 3-6).

The reflection ``FLIP_Y = diag(1, -1, 1)`` of Eq. 6 and the reflection hidden in ``R``
cancel, so the composed camera -> world map is a proper rigid motion (a rotation with
determinant +1 and a translation); `camera_to_world_matrix` returns it as a 4x4 matrix
and checks that determinant.

Every function is vectorised: points are ``(N, 3)`` arrays (a single ``(3,)`` point is
accepted and returned as ``(3,)``), pixel coordinates and depths are arrays of equal shape.
"""

from __future__ import annotations

import numpy as np

from meia.errors import BadInput
from meia.sim.types import CameraIntrinsics, Observation

FLIP_Y = np.diag([1.0, -1.0, 1.0])
"""The reflection of Eq. 6 between the left-handed ginger frame and the world frame."""


def rot_x(alpha: float) -> np.ndarray:
    """Eq. 3: rotation by ``alpha`` radians about the x axis."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(beta: float) -> np.ndarray:
    """Eq. 4: rotation by ``beta`` radians about the y axis."""
    c, s = np.cos(beta), np.sin(beta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(gamma: float) -> np.ndarray:
    """Eq. 5: rotation by ``gamma`` radians about the z axis."""
    c, s = np.cos(gamma), np.sin(gamma)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def euler_to_matrix(euler) -> np.ndarray:
    """``R_g = R_z(gamma) R_y(beta) R_x(alpha)`` for ``euler = (alpha, beta, gamma)`` radians."""
    alpha, beta, gamma = (float(a) for a in np.asarray(euler, dtype=float).reshape(3))
    return rot_z(gamma) @ rot_y(beta) @ rot_x(alpha)


def _intrinsics(K) -> tuple[float, float, float, float]:
    """``(fx, fy, cx, cy)`` from a `CameraIntrinsics` or a 3x3 matrix ``K``."""
    if isinstance(K, CameraIntrinsics):
        return float(K.fx), float(K.fy), float(K.cx), float(K.cy)
    K = np.asarray(K, dtype=float)
    if K.shape != (3, 3):
        raise BadInput(f"intrinsics must be a CameraIntrinsics or a 3x3 matrix, got shape {K.shape}")
    return float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])


def _points(p) -> tuple[np.ndarray, bool]:
    """Points as ``(N, 3)`` float array, and whether the input was a single ``(3,)`` point."""
    p = np.asarray(p, dtype=float)
    if p.shape == (3,):
        return p[None, :], True
    if p.ndim != 2 or p.shape[1] != 3:
        raise BadInput(f"points must have shape (N, 3) or (3,), got {p.shape}")
    return p, False


def _out(p: np.ndarray, single: bool) -> np.ndarray:
    return p[0] if single else p


# --- Eq. 1 -------------------------------------------------------------------------------


def pixel_to_camera(i, j, depth, K) -> np.ndarray:
    """Eq. 1: pixels and their depths to camera coordinates.

    Args:
        i: column(s) of the pixel(s), any shape.
        j: row(s), same shape as ``i``.
        depth: depth(s) along the optical axis in metres, same shape.
        K: a `CameraIntrinsics` or a 3x3 intrinsic matrix.

    Returns:
        ``(N, 3)`` camera coordinates (``(3,)`` for scalar input).
    """
    fx, fy, cx, cy = _intrinsics(K)
    i, j, d = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (i, j, depth)))
    single = i.ndim == 0
    i, j, d = i.reshape(-1), j.reshape(-1), d.reshape(-1)
    p = np.stack([(i - cx) / fx * d, (j - cy) / fy * d, d], axis=1)
    return _out(p, single)


def camera_to_pixel(p_c, K) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of Eq. 1: camera coordinates to ``(i, j, depth)`` (float pixels, unrounded).

    Points with ``z_c <= 0`` (behind the camera) get ``i = j = NaN``; check ``depth > 0``.
    """
    fx, fy, cx, cy = _intrinsics(K)
    p, single = _points(p_c)
    z = p[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = z > 0
        i = np.where(ok, p[:, 0] / np.where(ok, z, 1.0) * fx + cx, np.nan)
        j = np.where(ok, p[:, 1] / np.where(ok, z, 1.0) * fy + cy, np.nan)
    if single:
        return i[0], j[0], z[0]
    return i, j, z


# --- Eq. 2 -------------------------------------------------------------------------------


def camera_to_ginger(p_c, cam_R, cam_T) -> np.ndarray:
    """Eq. 2: ``p_g = R p_c + T`` with the camera extrinsics ``R`` (3x3) and ``T`` (3,)."""
    p, single = _points(p_c)
    R = np.asarray(cam_R, dtype=float).reshape(3, 3)
    T = np.asarray(cam_T, dtype=float).reshape(3)
    return _out(p @ R.T + T, single)


def ginger_to_camera(p_g, cam_R, cam_T) -> np.ndarray:
    """Inverse of Eq. 2: ``p_c = R^-1 (p_g - T)`` (``R`` need not be orthonormal, only invertible)."""
    p, single = _points(p_g)
    R = np.asarray(cam_R, dtype=float).reshape(3, 3)
    T = np.asarray(cam_T, dtype=float).reshape(3)
    return _out(np.linalg.solve(R, (p - T).T).T, single)


# --- Eqs. 3-6 ----------------------------------------------------------------------------


def ginger_to_world(p_g, robot_euler, robot_T) -> np.ndarray:
    """Eq. 6: ``p_w = R_g [x_g, -y_g, z_g] + T_g`` with ``R_g`` from the robot's Euler angles."""
    p, single = _points(p_g)
    Rg = euler_to_matrix(robot_euler)
    Tg = np.asarray(robot_T, dtype=float).reshape(3)
    return _out((p @ FLIP_Y) @ Rg.T + Tg, single)


def world_to_ginger(p_w, robot_euler, robot_T) -> np.ndarray:
    """Inverse of Eq. 6: ``p_g = FLIP_Y R_g^T (p_w - T_g)``."""
    p, single = _points(p_w)
    Rg = euler_to_matrix(robot_euler)
    Tg = np.asarray(robot_T, dtype=float).reshape(3)
    return _out(((p - Tg) @ Rg) @ FLIP_Y, single)


# --- whole chain -------------------------------------------------------------------------


def _pose_arrays(obs_or_R, cam_T=None, robot_euler=None, robot_T=None):
    """``(cam_R, cam_T, robot_euler, robot_T)`` from an `Observation` or from explicit arrays."""
    if isinstance(obs_or_R, Observation):
        o = obs_or_R
        arrays = (o.cam_R, o.cam_T, o.robot_euler, o.robot_T)
    else:
        if cam_T is None or robot_euler is None or robot_T is None:
            raise BadInput("give an Observation, or all of cam_R, cam_T, robot_euler and robot_T")
        arrays = (obs_or_R, cam_T, robot_euler, robot_T)
    shapes = ((3, 3), (3,), (3,), (3,))
    out = []
    for name, a, shape in zip(("cam_R", "cam_T", "robot_euler", "robot_T"), arrays, shapes):
        a = np.asarray(a, dtype=float)
        if a.size != int(np.prod(shape)) or not np.all(np.isfinite(a)):
            raise BadInput(f"{name} must be a finite array of shape {shape}, got {a.tolist()}")
        out.append(a.reshape(shape))
    return tuple(out)


def camera_to_world_matrix(obs_or_R, cam_T=None, robot_euler=None, robot_T=None) -> np.ndarray:
    """The 4x4 camera -> world transform composed from Eqs. 2-6.

    ``p_w = (R_g FLIP_Y R) p_c + (R_g FLIP_Y T + T_g)``. Call it with an `Observation`,
    or with ``(cam_R, cam_T, robot_euler, robot_T)``.

    Raises:
        BadInput: when the arrays are malformed or non-finite, or when the composed
            rotation is not proper (``cam_R`` must map the right-handed camera frame into
            the left-handed ginger frame, so ``det(cam_R) = -1``).
    """
    if isinstance(obs_or_R, Observation) and cam_T is None:
        # one view asks for its transform several times (image memory, language memory, readers)
        o = obs_or_R
        key = tuple(np.asarray(a).tobytes() for a in (o.cam_R, o.cam_T, o.robot_euler, o.robot_T))
        if _LAST_POSE[0] is o and _LAST_POSE[1] == key:
            return _LAST_POSE[2].copy()
        M = _camera_to_world(obs_or_R)
        _LAST_POSE[:] = [o, key, M.copy()]
        return M
    return _camera_to_world(obs_or_R, cam_T, robot_euler, robot_T)


_LAST_POSE: list = [None, None, None]  # the last Observation, its pose arrays' bytes, its matrix


def _camera_to_world(obs_or_R, cam_T=None, robot_euler=None, robot_T=None) -> np.ndarray:
    R, T, euler, Tg = _pose_arrays(obs_or_R, cam_T, robot_euler, robot_T)
    Rg = euler_to_matrix(euler)
    M = np.eye(4)
    M[:3, :3] = Rg @ FLIP_Y @ R
    M[:3, 3] = Rg @ FLIP_Y @ T + Tg
    det = float(np.linalg.det(M[:3, :3]))
    if abs(det - 1.0) > 1e-3:
        raise BadInput(
            f"camera -> world rotation has determinant {det:.4f}, expected +1: cam_R must have "
            "determinant -1 (camera frame is right-handed, ginger frame is left-handed, see meia.sim.types)"
        )
    return M


def world_to_camera_matrix(obs_or_R, cam_T=None, robot_euler=None, robot_T=None) -> np.ndarray:
    """The 4x4 world -> camera transform, the rigid inverse of `camera_to_world_matrix`."""
    M = camera_to_world_matrix(obs_or_R, cam_T, robot_euler, robot_T)
    inv = np.eye(4)
    inv[:3, :3] = M[:3, :3].T
    inv[:3, 3] = -M[:3, :3].T @ M[:3, 3]
    return inv


def apply_matrix(M: np.ndarray, p) -> np.ndarray:
    """Apply a 4x4 rigid transform to ``(N, 3)`` (or ``(3,)``) points."""
    pts, single = _points(p)
    M = np.asarray(M, dtype=float)
    return _out(pts @ M[:3, :3].T + M[:3, 3], single)


def pixel_to_world(i, j, depth, obs: Observation) -> np.ndarray:
    """Eqs. 1-6 in sequence for the pixels ``(i, j)`` with depths ``depth`` of ``obs``."""
    R, T, euler, Tg = _pose_arrays(obs)
    p_c = pixel_to_camera(i, j, depth, obs.intrinsics)
    return ginger_to_world(camera_to_ginger(p_c, R, T), euler, Tg)


def world_to_pixel(p_w, obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World points to ``(i, j, depth)`` in ``obs``'s image (inverse chain, unrounded pixels).

    Points behind the camera get ``i = j = NaN`` and ``depth <= 0``; points may also fall
    outside the image, compare with ``obs.intrinsics.width``/``height``.
    """
    R, T, euler, Tg = _pose_arrays(obs)
    p_c = ginger_to_camera(world_to_ginger(p_w, euler, Tg), R, T)
    return camera_to_pixel(p_c, obs.intrinsics)


def camera_position(obs: Observation) -> np.ndarray:
    """The optical centre of ``obs``'s camera in world coordinates, ``(3,)``."""
    return camera_to_world_matrix(obs)[:3, 3].copy()


def valid_depth_mask(depth: np.ndarray, max_depth: float = np.inf) -> np.ndarray:
    """Pixels with a usable depth: finite, ``> 0`` (0 marks a hole) and ``<= max_depth``."""
    d = np.asarray(depth)
    with np.errstate(invalid="ignore"):
        return np.isfinite(d) & (d > 0) & (d <= max_depth)
