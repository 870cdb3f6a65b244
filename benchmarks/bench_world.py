"""World benchmark: build time and milliseconds per frame per camera (medians). Prints JSON.

    .venv/bin/python benchmarks/bench_world.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--builds", type=int, default=3)
    args = ap.parse_args()

    from meia.sim.world import CafeWorld

    builds = []
    for _ in range(args.builds):
        t = time.perf_counter()
        w = CafeWorld(0)
        builds.append(time.perf_counter() - t)
        if _ < args.builds - 1:
            w.close()
    w.move_robot(6.5, 4.6, 0.0)
    frames = {}
    for (width, height) in ((320, 240), (640, 480)):
        for cam in ("head", "chest", "waist"):
            times = []
            for k in range(args.repeats):
                w.robot.set_base_pose(6.5, 4.6, 2 * math.pi * k / args.repeats)
                t = time.perf_counter()
                w.robot.observe(cam, width, height)
                times.append((time.perf_counter() - t) * 1000)
            frames[f"{cam}_{width}x{height}_ms"] = round(statistics.median(times), 2)
    ratio = {cam: round(frames[f"{cam}_640x480_ms"] / frames[f"{cam}_320x240_ms"], 2) for cam in ("head", "chest", "waist")}
    print(json.dumps({
        "benchmark": "world-v1",
        "model": "none (simulator only)",
        "objects": len(w.objects),
        "build_s_median": round(statistics.median(builds), 3),
        "frame_ms_median": frames,
        "ratio_640_over_320": ratio,
        "repeats": args.repeats,
        "python": platform.python_version(),
    }, indent=2))
    w.close()


if __name__ == "__main__":
    main()
