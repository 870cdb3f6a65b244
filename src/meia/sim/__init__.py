"""The simulated cafe: PyBullet world, Ginger-like robot, devices, anomalies, goal checks.

`CafeWorld` is imported lazily so that ``import meia.sim.layout`` stays light.
"""

from meia.sim.types import CAMERAS, MODALITIES, NO_OBJECT, CameraIntrinsics, Observation

__all__ = ["CafeWorld", "CAMERAS", "MODALITIES", "NO_OBJECT", "CameraIntrinsics", "Observation"]


def __getattr__(name):
    if name == "CafeWorld":
        from meia.sim.world import CafeWorld

        return CafeWorld
    raise AttributeError(name)
