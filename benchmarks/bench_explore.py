"""Exploration benchmark on the default cafe: memory update cost vs map size, time, peak memory. Prints JSON.

    .venv/bin/python benchmarks/bench_explore.py [--seed 0]

``update_ms_at_20`` / ``update_ms_at_200``: median update time of the observations around the
20th and the 200th (a window of 20 each); their ratio stays near 1 when one update's cost does
not grow with the map.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    from meia.control.explore import Explorer
    from meia.eval.memory_eval import score_memory
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    world = CafeWorld(args.seed)
    memory = MultimodalMemory()
    t0 = time.perf_counter()
    rep = Explorer(world.robot_io(), memory).run()
    seconds = time.perf_counter() - t0
    ms = memory.update_ms
    at20 = statistics.median(ms[10:30])
    at200 = statistics.median(ms[190:210]) if len(ms) >= 210 else statistics.median(ms[-20:])
    score = score_memory(world, memory)
    print(json.dumps({
        "benchmark": "explore-v1",
        "model": "builtin frontier explorer (no LLM)",
        "seed": args.seed,
        "observations": len(ms),
        "update_ms_at_20": round(at20, 2),
        "update_ms_at_200": round(at200, 2),
        "ratio_200_over_20": round(at200 / at20, 3),
        "update_ms_median": round(statistics.median(ms), 2),
        "explore_seconds": round(seconds, 2),
        "viewpoints": rep.viewpoints,
        "path_m": round(rep.path_m, 2),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "median_error_m": score["median_error_m"],
        "p90_error_m": score["p90_error_m"],
        "paper_estimator": score["paper_estimator"],
        "coverage": score["coverage"],
        "occupancy_iou": score["occupancy_iou"],
    }, indent=2))
    world.close()


if __name__ == "__main__":
    main()
