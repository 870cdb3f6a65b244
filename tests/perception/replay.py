"""A short recorded route (14 views of the default cafe from the door, 8 of them head views with
segmentation, as `benchmarks/bench_perception.py` records them) and a digest of the memory built
from it: speed work on the memory must leave that digest unchanged, bit for bit."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from meia.sim.types import CameraIntrinsics, Observation

FRAMES = Path(__file__).parent / "data" / "replay_frames.npz"


def load_frames(path=FRAMES) -> tuple[list[Observation], dict[int, tuple[str, str]]]:
    """The recorded observations and the labels of every segmentation id they show."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        frames = []
        for n, m in enumerate(meta["frames"]):
            frames.append(Observation(
                camera=m["camera"], rgb=z[f"rgb{n}"], depth=z[f"depth{n}"],
                segmentation=z[f"seg{n}"] if f"seg{n}" in z.files else None,
                intrinsics=CameraIntrinsics(**m["intrinsics"]), cam_R=z[f"cam_R{n}"], cam_T=z[f"cam_T{n}"],
                robot_euler=z[f"robot_euler{n}"], robot_T=z[f"robot_T{n}"], frame=m["frame"], meta=m["meta"]))
    labels = {int(k): (v[0], v[1]) for k, v in meta["labels"].items()}
    return frames, labels


def memory_digests(memory, updated: list) -> dict[str, str]:
    """SHA-256 digests of the language memory (the ids each update returned, every entry, every
    object's voxel set: keys, sums, counts, edge) and of the image memory (grids, cloud, filter state)."""
    h = hashlib.sha256()

    def add(x):
        h.update(np.ascontiguousarray(x).tobytes() if isinstance(x, np.ndarray) else repr(x).encode())

    lang = memory.language
    add(updated)
    add(json.dumps(lang.to_dict()["objects"]))
    for oid in sorted(lang._surfaces):
        s = lang._surfaces[oid]
        for x in (oid, s.voxel, s.keys, s.sums, s.counts):
            add(x)
    out = {"language": h.hexdigest()}
    img, n = memory.image, memory.image._size
    for x in (img.height, img.color, img.floor_hits, img.obstacle_hits, img.freed_at, img._keys[:n], img._xyz[:n],
              img._rgb[:n], img._n[:n], img._confirmed, img.occupancy(), img.frames, img.freed_cells,
              img.outliers_removed):
        add(x)
    out["image"] = h.hexdigest()
    return out


def replay(frames, labels):
    """A fresh `MultimodalMemory` fed the frames in order; returns ``(memory, ids updated per frame)``."""
    from meia.perception.memory import MultimodalMemory

    memory = MultimodalMemory()
    updated = [memory.update(o, labels) for o in frames]
    return memory, updated
