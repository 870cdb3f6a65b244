"""The PyBullet client: DIRECT mode, quiet import, shape caches.

PyBullet prints a "pybullet build time" line on stdout when it is first imported;
`import_pybullet` swallows it at the file-descriptor level so that ``--json``
output stays clean.
"""

from __future__ import annotations

import os
import sys
from functools import lru_cache


@lru_cache(maxsize=1)
def import_pybullet():
    """Import pybullet once with its start-up banner kept off stdout."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        import pybullet  # noqa: PLC0415

    finally:
        _flush_c_stdio()
        for fd, copy in ((1, saved[0]), (2, saved[1])):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
    return pybullet


def _flush_c_stdio() -> None:
    """Flush C-level stdio buffers (the banner is printf'd and would leak out later)."""
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # pragma: no cover - non-glibc platforms
        pass


class BulletClient:
    """A PyBullet physics server in DIRECT mode, with every call bound to it.

    ``client.getAABB(body)`` calls ``pybullet.getAABB(body, physicsClientId=...)``,
    so several worlds can live in one process.
    """

    def __init__(self, gravity: float = -9.81, timestep: float = 1.0 / 240.0):
        self._p = import_pybullet()
        self.id = self._p.connect(self._p.DIRECT)
        self._p.resetSimulation(physicsClientId=self.id)
        self._p.setGravity(0, 0, gravity, physicsClientId=self.id)
        self._p.setTimeStep(timestep, physicsClientId=self.id)
        # deterministic solver settings
        self._p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=self.id)
        self._visual_cache: dict = {}
        self._collision_cache: dict = {}

    def __getattr__(self, name):
        attr = getattr(self._p, name)
        if callable(attr):

            def bound(*args, **kwargs):
                kwargs.setdefault("physicsClientId", self.id)
                return attr(*args, **kwargs)

            return bound
        return attr

    def close(self) -> None:
        if self.id is not None and self._p.isConnected(physicsClientId=self.id):
            self._p.disconnect(physicsClientId=self.id)
        self.id = None

    # ------------------------------------------------------------------ shapes
    def visual_shape(self, parts: tuple) -> int:
        """A (cached) visual shape array. `parts`: tuple of (shape, size, offset, rgba)."""
        key = parts
        if key not in self._visual_cache:
            kw = _shape_arrays(self._p, parts, visual=True)
            self._visual_cache[key] = self._p.createVisualShapeArray(physicsClientId=self.id, **kw)
        return self._visual_cache[key]

    def collision_shape(self, parts: tuple) -> int:
        """A (cached) collision shape array for the same parts (colours ignored)."""
        key = tuple((s, size, off) for s, size, off, _ in parts)
        if key not in self._collision_cache:
            kw = _shape_arrays(self._p, parts, visual=False)
            self._collision_cache[key] = self._p.createCollisionShapeArray(physicsClientId=self.id, **kw)
        return self._collision_cache[key]


def _shape_arrays(p, parts, visual: bool) -> dict:
    types, half, radii, lengths, pos, rgba = [], [], [], [], [], []
    for shape, size, offset, colour in parts:
        w, d, h = size
        if shape == "box":
            types.append(p.GEOM_BOX)
            half.append([w / 2, d / 2, h / 2])
            radii.append(0.0)
            lengths.append(0.0)
        elif shape == "cylinder":
            types.append(p.GEOM_CYLINDER)
            half.append([0, 0, 0])
            radii.append(min(w, d) / 2)
            lengths.append(h)
        elif shape == "sphere":
            types.append(p.GEOM_SPHERE)
            half.append([0, 0, 0])
            radii.append(min(w, d, h) / 2)
            lengths.append(0.0)
        else:
            raise ValueError(f"unknown shape {shape!r}")
        pos.append(list(offset))
        rgba.append(list(colour))
    kw = {"shapeTypes": types, "halfExtents": half, "radii": radii, "lengths": lengths}
    if visual:
        kw["visualFramePositions"] = pos
        kw["rgbaColors"] = rgba
    else:
        kw["collisionFramePositions"] = pos
    return kw
