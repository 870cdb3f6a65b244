"""Perception: observations in, Multimodal Environment Memory out (it never drives the robot).

* `centers` - Algorithm 1 (K-Means pixel centre of an object);
* `transforms` - paper Eqs. 1-6, pixel -> camera -> ginger -> world, and back;
* `language_memory` - Environmental Language Memory (names, categories, world positions);
* `image_memory` - Environmental Image Memory (Open3D clouds, outlier removal, floor plan,
  occupancy grid); imported lazily because it needs Open3D;
* `memory` - `MultimodalMemory`, both together.
"""

from meia.perception.centers import DEFAULT_ZETA, kmeans_center, object_centers, object_pixels
from meia.perception.language_memory import EnvironmentalLanguageMemory, ObjectEntry
from meia.perception.memory import MultimodalMemory
from meia.perception.transforms import (
    camera_to_world_matrix,
    euler_to_matrix,
    pixel_to_world,
    world_to_camera_matrix,
    world_to_pixel,
)

FREE, OCCUPIED, UNKNOWN = 0, 1, -1
"""Occupancy grid values (the same as `meia.perception.image_memory`'s)."""

_LAZY = {"EnvironmentalImageMemory", "remove_outliers"}

__all__ = [
    "DEFAULT_ZETA", "FREE", "OCCUPIED", "UNKNOWN", "EnvironmentalImageMemory", "EnvironmentalLanguageMemory",
    "MultimodalMemory", "ObjectEntry", "camera_to_world_matrix", "euler_to_matrix", "kmeans_center",
    "object_centers", "object_pixels", "pixel_to_world", "remove_outliers", "world_to_camera_matrix",
    "world_to_pixel",
]


def __getattr__(name):
    if name in _LAZY:
        from meia.perception import image_memory

        return getattr(image_memory, name)
    raise AttributeError(f"module 'meia.perception' has no attribute {name!r}")
