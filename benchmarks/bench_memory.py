"""Benchmark of the Multimodal Environment Memory on synthetic 320x240 RGB-D views.

A cafe-sized floor (20 x 14 m) with boxes on it is rendered analytically (the test
renderer in ``meia/perception/synthetic.py``) from random robot poses; every view goes through
``MultimodalMemory.update``. Prints one JSON object: update time per view (median, and
medians of the first and last tenth, which must stay alike: one update's cost does not grow
with the map), objects found, median position error of both estimators, coverage.

Run: ``.venv/bin/python benchmarks/bench_memory.py [--views 60] [--objects 120] [--seed 0]``
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from meia.perception import MultimodalMemory
from meia.perception.synthetic import box, render


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--views", type=int, default=60, help="number of head-camera views")
    ap.add_argument("--objects", type=int, default=120, help="number of boxes in the scene")
    ap.add_argument("--seed", type=int, default=0, help="scene and pose seed")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    boxes = []
    for k in range(args.objects):
        size = rng.uniform([0.2, 0.2, 0.3], [1.2, 0.8, 1.2])
        centre = (rng.uniform(1, 19), rng.uniform(1, 13), size[2] / 2)
        boxes.append(box(k, centre, size, rgb=tuple(int(v) for v in rng.integers(0, 255, 3))))
    labels = {b.id: (f"box_{b.id}", "box") for b in boxes}
    poses = [((rng.uniform(1, 19), rng.uniform(1, 13)), rng.uniform(-np.pi, np.pi)) for _ in range(args.views)]
    t0 = time.perf_counter()
    views = [render(boxes, xy, yaw, frame=k) for k, (xy, yaw) in enumerate(poses)]
    render_s = time.perf_counter() - t0
    mem = MultimodalMemory()
    mem.update(views[0], labels)  # warm up imports (scikit-learn, Open3D)
    mem.clear()
    for v in views:
        mem.update(v, labels)
    ms = np.asarray(mem.update_ms)
    tenth = max(1, len(ms) // 10)
    truth = {b.id: b.center for b in boxes}
    surf = [np.linalg.norm(np.asarray(e.position_surface) - truth[e.id]) for e in mem.language]
    surf_xy = [np.linalg.norm(np.asarray(e.position_surface)[:2] - truth[e.id][:2]) for e in mem.language]
    paper = [np.linalg.norm(np.asarray(e.position_paper) - truth[e.id]) for e in mem.language]
    paper_xy = [np.linalg.norm(np.asarray(e.position_paper)[:2] - truth[e.id][:2]) for e in mem.language]
    out = {
        "views": len(views), "image": "320x240", "objects_in_scene": args.objects,
        "objects_found": len(mem.language),
        "update_ms_median": round(float(np.median(ms)), 2),
        "update_ms_first_tenth": round(float(np.median(ms[:tenth])), 2),
        "update_ms_last_tenth": round(float(np.median(ms[-tenth:])), 2),
        "median_error_m": {k: round(float(np.median(v)), 4) for k, v in
                           (("surface", surf), ("surface_xy", surf_xy), ("paper", paper), ("paper_xy", paper_xy))},
        "coverage": round(mem.image.coverage(), 4), "cloud_points": len(mem.image.point_cloud().points),
        "render_s": round(render_s, 2),
    }
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
