"""Scoring a memory against the simulator's ground truth (evaluation only, never perception).

* position error: estimated vs true object centre (bounding-box centre) on the floor plane;
* key objects: tables and stations (DESIGN section 2) found;
* coverage: explored share of the reachable floor, i.e. of the truly free cells connected to
  the robot's start through free cells (in the memory's own grid frame);
* occupancy IoU: occupied cells of the memory vs the true layout (shapes rasterised at their
  poses, a cell's boundary included: `true_grid`), over the explored cells inside the room's bounds.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from meia.sim.layout import START_POSE, STATIONS

KEY_EXTRA = ("door", "bar")


def key_objects(world) -> list[str]:
    return list(world.table_names()) + [s for s in STATIONS]


def true_grid(world, eim) -> np.ndarray:
    """The world's occupancy in the EIM's frame (same origin, resolution and shape).

    The layout marks a cell when it overlaps a shape, its boundary included (`CafeWorld.occupancy` with
    ``boundary=True``: a face lying exactly on a cell boundary marks the cells on both sides, whatever
    the floating-point rounding; the physics' grid leaves that tie to the rounding).
    """
    x0, y0 = eim.origin
    rows, cols = eim.shape
    res = eim.resolution
    return world.occupancy(res, band=eim.obstacle_band, bounds=((x0, x0 + cols * res), (y0, y0 + rows * res)),
                           boundary=True)


def inside_bounds(eim) -> np.ndarray:
    """Cells inside the map's declared bounds (the room), without the margin beyond the walls."""
    x = eim.origin[0] + (np.arange(eim.shape[1]) + 0.5) * eim.resolution
    y = eim.origin[1] + (np.arange(eim.shape[0]) + 0.5) * eim.resolution
    bx0, bx1, by0, by1 = eim.bounds
    return ((y >= by0) & (y <= by1))[:, None] & ((x >= bx0) & (x <= bx1))[None, :]


def reachable_floor(world, eim) -> np.ndarray:
    occ = true_grid(world, eim)
    labels, _ = ndimage.label(~occ)
    r = int((START_POSE[1] - eim.origin[1]) / eim.resolution)
    c = int((START_POSE[0] - eim.origin[0]) / eim.resolution)
    return labels == labels[r, c]


def position_errors(world, memory, estimator: str = "position") -> dict[str, float]:
    """Floor-plane error (m) per found object that still exists in the world."""
    out = {}
    for e in memory.language.entries():
        if e.name not in world.objects:
            continue
        est = np.asarray(getattr(e, estimator), dtype=float)
        true = world.center_of(e.name)
        out[e.name] = float(np.hypot(est[0] - true[0], est[1] - true[1]))
    return out


def score_memory(world, memory) -> dict:
    eim = memory.image
    errs = position_errors(world, memory)
    paper = position_errors(world, memory, "position_paper")
    keys = key_objects(world)
    found = [k for k in keys if memory.language.find(k) is not None]
    reach = reachable_floor(world, eim)
    explored = eim.explored()
    from meia.perception.image_memory import OCCUPIED

    occ_mem = eim.occupancy() == OCCUPIED
    occ_true = true_grid(world, eim)
    seen = explored & inside_bounds(eim)
    inter = (occ_mem & occ_true & seen).sum()
    union = ((occ_mem | occ_true) & seen).sum()

    def stats(d):
        v = np.array(list(d.values())) if d else np.array([np.nan])
        return {"median_error_m": round(float(np.median(v)), 4), "p90_error_m": round(float(np.percentile(v, 90)), 4),
                "key_median_error_m": round(float(np.median([d[k] for k in found if k in d])), 4) if found else None}

    return {
        "objects_found": len(errs),
        "objects_total": len(world.objects),
        "key_objects_found": len(found),
        "key_objects_total": len(keys),
        "key_objects_missing": [k for k in keys if k not in found],
        **stats(errs),
        "paper_estimator": stats(paper),
        "coverage": round(float((explored & reach).sum() / max(reach.sum(), 1)), 4),
        "occupancy_iou": round(float(inter / max(union, 1)), 4),
    }


def save_occupancy_comparison(world, eim, path, scale: int = 2):
    """Write a PNG of the memory's occupancy against the true layout over the explored room:
    white = occupied in both, red = occupied only in the memory, blue = occupied only in the
    layout, dark grey = explored free, black = unexplored. World +y up. Returns the path."""
    from PIL import Image

    from meia.perception.image_memory import OCCUPIED

    occ = eim.occupancy() == OCCUPIED
    truth = true_grid(world, eim)
    seen = eim.explored() & inside_bounds(eim)
    img = np.zeros(eim.shape + (3,), dtype=np.uint8)
    img[seen] = (60, 60, 60)
    img[occ & truth & seen] = (255, 255, 255)
    img[occ & ~truth & seen] = (230, 40, 40)
    img[~occ & truth & seen] = (40, 120, 255)
    pic = Image.fromarray(img[::-1])
    if scale > 1:
        pic = pic.resize((pic.width * scale, pic.height * scale), Image.NEAREST)
    pic.save(path)
    return path
