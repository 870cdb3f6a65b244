"""Multimodal Environment Memory (MEM): the language memory and the image memory together.

One global memory, updated every time the robot uses its cameras (paper: "The MEM is
designed as the global memory so that the robot can update multimodal memory when it
calls the visual interface"). Every RGB-D view feeds the image memory; views that carry
a segmentation image (the head camera) also feed the language memory.

Saved as a directory::

    memory.json              ELM objects, metadata, grid info (format "meia-memory", version 1)
    floor_plan.png           top-down colour floor plan (world +y up)
    floor_plan_labeled.png   the same with ids and names of the landmarks (tables, stations, furniture)
    image_memory.npz         EIM grids and cloud (to resume updating)
    language_surface.npz     per-object surface voxels (to resume updating)
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Iterable

import numpy as np

from meia.errors import BadInput
from meia.perception.language_memory import EnvironmentalLanguageMemory
from meia.sim.types import Observation

MEM_FORMAT, MEM_VERSION = "meia-memory", 1
MEMORY_FILE = "memory.json"
FLOOR_PLAN_FILE = "floor_plan.png"
LABELED_FLOOR_PLAN_FILE = "floor_plan_labeled.png"
IMAGE_FILE = "image_memory.npz"
SURFACE_FILE = "language_surface.npz"


class MultimodalMemory:
    """MEM = ELM + EIM.

    Args:
        language: the language memory; a default `EnvironmentalLanguageMemory` when ``None``.
        image: the image memory; a default `EnvironmentalImageMemory` when ``None``
            (built on first need, so that Open3D is imported only then).

    Attributes:
        update_ms: wall time in milliseconds of every observation processed by `update`.
        update_parts_ms: the same split by part: ``image``, ``language`` and ``devices``
            (the device-state readers), one entry per observation each.
    """

    def __init__(self, language: EnvironmentalLanguageMemory | None = None, image=None):
        self.language = language if language is not None else EnvironmentalLanguageMemory()
        self._image = image
        self.update_ms: list[float] = []
        self.update_parts_ms: dict[str, list[float]] = {"image": [], "language": [], "devices": []}
        from meia.perception.device_memory import DeviceMemory  # noqa: PLC0415

        self.devices = DeviceMemory()

    @property
    def image(self):
        """The `EnvironmentalImageMemory` (created with defaults on first access)."""
        if self._image is None:
            from meia.perception.image_memory import EnvironmentalImageMemory

            self._image = EnvironmentalImageMemory()
        return self._image

    # --- update --------------------------------------------------------------------------

    def update(self, obs: Observation | Iterable[Observation], labeler=None) -> list[int]:
        """Fuse one observation (or several) into both memories.

        Args:
            obs: an `Observation` or an iterable of them (e.g. the three cameras of one look).
            labeler: ``labeler(object_id) -> (name, category)`` or ``None``, the world's
                semantic sensor; without it the language memory is not updated.

        Returns:
            The object ids updated in the language memory, sorted.
        """
        items = [obs] if isinstance(obs, Observation) else list(obs)
        updated: set[int] = set()
        for o in items:
            if not isinstance(o, Observation):
                raise BadInput(f"MultimodalMemory.update expects Observation objects, got {type(o).__name__}")
            t0 = time.perf_counter()
            self.image.update(o)
            t1 = time.perf_counter()
            if o.segmentation is not None and labeler is not None:
                updated.update(self.language.update(o, labeler))
            t2 = time.perf_counter()
            self.devices.update(o, labeler)
            t3 = time.perf_counter()
            self.update_ms.append((t3 - t0) * 1000.0)
            parts = self.update_parts_ms
            parts["image"].append((t1 - t0) * 1000.0)
            parts["language"].append((t2 - t1) * 1000.0)
            parts["devices"].append((t3 - t2) * 1000.0)
        return sorted(updated)

    def median_update_ms(self) -> float:
        """Median of `update_ms` (0 before the first update)."""
        return float(np.median(self.update_ms)) if self.update_ms else 0.0

    def clear(self) -> None:
        """Empty both memories (the single-round EQA setting)."""
        self.language.clear()
        self.devices.clear()
        if self._image is not None:
            self._image.clear()
        self.update_ms = []
        self.update_parts_ms = {"image": [], "language": [], "devices": []}

    # --- views ---------------------------------------------------------------------------

    def object_table(self) -> str:
        """The language memory as a text table for prompts."""
        return self.language.object_table()

    def find(self, name: str):
        """The `ObjectEntry` named ``name`` or ``None``."""
        return self.language.find(name)

    def to_dict(self) -> dict:
        """The content of ``memory.json``."""
        return {"format": MEM_FORMAT, "version": MEM_VERSION, "language": self.language.to_dict(),
                "image": self.image.grid_info(), "updates": len(self.update_ms),
                "update_ms": [float(v) for v in self.update_ms]}

    # --- persistence ---------------------------------------------------------------------

    LANDMARK_CATEGORIES = ("table", "equipment", "sofa", "shelf", "anomaly", "item")
    LANDMARK_NAMES = ("door", "bar")

    def landmarks(self) -> list:
        """The entries worth a label on the floor plan (tables, stations, furniture, messes, items);
        labelling all ~600 objects would bury the map."""
        return [e for e in self.language.entries()
                if e.category in self.LANDMARK_CATEGORIES or e.name in self.LANDMARK_NAMES]

    def save(self, directory) -> Path:
        """Write the memory directory (see the module docstring); returns ``memory.json``'s path."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        self.image.save_floor_plan(d / FLOOR_PLAN_FILE)
        self.image.save_labeled_floor_plan(d / LABELED_FLOOR_PLAN_FILE, self.landmarks())
        self.image.save_npz(d / IMAGE_FILE)
        np.savez_compressed(d / SURFACE_FILE, **self.language.surface_arrays())
        path = d / MEMORY_FILE
        path.write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        return path

    @classmethod
    def load(cls, directory) -> "MultimodalMemory":
        """Read a directory written by `save`.

        ``memory.json`` is required; the ``.npz`` files are optional (without them the image
        memory starts empty with the saved grid settings, and object surfaces start afresh).

        Raises:
            BadInput: ``memory.json`` is missing or corrupt, or an ``.npz`` file is corrupt.
        """
        from meia.perception.image_memory import EnvironmentalImageMemory

        d = Path(directory)
        path = d / MEMORY_FILE
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise BadInput(f"memory file not found: {path}") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise BadInput(f"cannot read memory file {path}: {type(exc).__name__}: {exc}") from None
        if not isinstance(data, dict) or data.get("format") != MEM_FORMAT or data.get("version") != MEM_VERSION:
            raise BadInput(f"{path}: not a meia memory file (expected format {MEM_FORMAT!r} version {MEM_VERSION})")
        try:
            language = EnvironmentalLanguageMemory.from_dict(data["language"], source=str(path))
            image_cfg = data["image"]["config"]
            update_ms = [float(v) for v in data.get("update_ms", [])]
        except BadInput:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise BadInput(f"{path}: malformed memory file ({type(exc).__name__}: {exc})") from None
        image_path = d / IMAGE_FILE
        if image_path.is_file():
            image = EnvironmentalImageMemory.load_npz(image_path)
        else:
            try:
                image = EnvironmentalImageMemory(**image_cfg)
            except TypeError as exc:
                raise BadInput(f"{path}: malformed image settings ({exc})") from None
        surface_path = d / SURFACE_FILE
        if surface_path.is_file():
            try:
                with np.load(surface_path, allow_pickle=False) as z:
                    language.load_surface_arrays({k: z[k] for k in z.files})
            except Exception as exc:  # zip, key and consistency errors all mean a bad file
                raise BadInput(f"cannot read surface memory {surface_path}: {type(exc).__name__}: {exc}") from None
        mem = cls(language, image)
        mem.update_ms = update_ms
        return mem
