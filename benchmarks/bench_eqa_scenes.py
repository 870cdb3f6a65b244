"""How many of an EQA scene's added objects one standard exploration puts in memory, and how big they are.

    python benchmarks/bench_eqa_scenes.py [--scenes scene_000,scene_001] [--max-viewpoints 40]

For each scene of the packaged eqa-v1: the default cafe plus the scene's objects (`meia.sim.scenes.build_scene`),
one exploration from the door (`meia.eval.cases.explore_world`, the same as `meia.api.explore` and
`meia explore`), then which added objects the language memory holds, with each object's largest side, the pixels
of its best recorded view (the dataset's visibility record: the most a close look from a reachable pose shows),
the most pixels it had in any head image of the exploration and in how many images it appeared, and, for those
found, the position error. Prints JSON only (the pybullet banner goes to stderr).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import time


def _count_views(world) -> dict:
    """Wrap the head camera so that each added object's pixels in every exploration frame are counted
    (the benchmark's own instrument on the simulator side; the explorer sees the same images)."""
    ids = {o.id: n for n, o in world.objects.items() if o.attrs.get("added")}
    seen = {"max": {}, "frames": {}}
    observe = world.robot.observe

    def counted(camera="head", *a, **kw):
        obs = observe(camera, *a, **kw)
        if obs.segmentation is not None:
            import numpy as np

            vals, counts = np.unique(obs.segmentation, return_counts=True)
            for v, c in zip(vals.tolist(), counts.tolist()):
                if v in ids:
                    n = ids[v]
                    seen["max"][n] = max(seen["max"].get(n, 0), c)
                    seen["frames"][n] = seen["frames"].get(n, 0) + 1
        return obs

    world.robot.observe = counted
    return seen


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="scene_000,scene_001", help="comma-separated scene ids of eqa-v1")
    ap.add_argument("--max-viewpoints", type=int, default=40)
    args = ap.parse_args(argv)
    with contextlib.redirect_stdout(sys.stderr):
        from meia.eqa.dataset import load_dataset
        from meia.eval.cases import explore_world
        from meia.sim.catalogue import ADDABLE
        from meia.sim.scenes import build_scene

        data = load_dataset()
    by_id = {s["id"]: s for s in data["scenes"]}
    vis = data["visibility"]["scenes"]
    rows, total, found = [], 0, 0
    for sid in [s for s in args.scenes.split(",") if s]:
        if sid not in by_id:
            sys.stderr.write(f"error: no scene {sid!r} in eqa-v1\n")
            return 2
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(sys.stderr):
            world = build_scene(by_id[sid])
        with world:
            seen = _count_views(world)
            memory, rep = explore_world(world, max_viewpoints=args.max_viewpoints)
            objs = []
            for o in world.scene["objects"]:
                e = memory.find(o["name"])
                truth = world.center_of(o["name"])
                objs.append({
                    "name": o["name"], "table": o["table"],
                    "largest_side_cm": round(100 * max(ADDABLE[o["category"]].size), 1),
                    "size_cm": [round(100 * v, 1) for v in ADDABLE[o["category"]].size],
                    "best_view_px": vis[sid][o["name"]]["pixels"],
                    "explore_max_px": seen["max"].get(o["name"], 0),
                    "explore_frames_seen": seen["frames"].get(o["name"], 0),
                    "in_memory": e is not None,
                    "observations": e.observations if e is not None else 0,
                    "error_m": round(math.dist(e.position, truth), 3) if e is not None else None,
                })
        n_in = sum(o["in_memory"] for o in objs)
        total, found = total + len(objs), found + n_in
        rows.append({"scene": sid, "added": len(objs), "in_memory": n_in, "viewpoints": rep.viewpoints,
                     "frames": rep.frames, "path_m": round(rep.path_m, 1), "seconds": round(time.perf_counter() - t0, 1),
                     "missing": [o["name"] for o in objs if not o["in_memory"]], "objects": objs})
    sizes = sorted(o["largest_side_cm"] for r in rows for o in r["objects"])
    missing_sizes = sorted(o["largest_side_cm"] for r in rows for o in r["objects"] if not o["in_memory"])
    out = {"benchmark": "eqa-scenes-memory", "dataset": "eqa-v1", "max_viewpoints": args.max_viewpoints,
           "added": total, "in_memory": found, "share_in_memory": round(found / total, 3) if total else None,
           "largest_side_cm": {"min": sizes[0], "median": sizes[len(sizes) // 2], "max": sizes[-1]} if sizes else None,
           "missing_largest_side_cm": missing_sizes, "scenes": rows}
    sys.stdout.write(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
