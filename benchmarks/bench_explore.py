"""Exploration benchmark on the default cafe: memory update cost vs map size, time, peak memory. Prints JSON.

    .venv/bin/python benchmarks/bench_explore.py [--seed 0]

``update_ms_at_20`` / ``update_ms_at_200``: median update time of the observations around the
20th and the 200th (a window of 20 each); their ratio stays near 1 when one update's cost does
not grow with the map.

``gym``: the explored memory is stored as the Gymnasium environment's cache entry (in a temporary
folder, ``MEIA_CACHE_DIR``), then ``gymnasium.make("meia/Cafe-v0")`` is timed (it loads the memory
instead of exploring) and ``--gym-resets`` resets of it (median seconds; the first is reported
apart). ``--gym-resets 0`` skips it.

``explore_split_s``: the exploration's wall time split into rendering the camera images, memory
updates, and the rest (driving, planning, choosing viewpoints).

``--pictures docs/img`` writes the floor plan and the occupancy-vs-layout picture of the README.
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
    ap.add_argument("--gym-resets", type=int, default=6, help="resets of the Gymnasium env to time (0: none)")
    ap.add_argument("--pictures", default=None,
                    help="folder to write floor_plan_<tag>.png and occupancy_<tag>.png (vs the true layout) into")
    ap.add_argument("--tag", default="after", help="suffix of the picture names")
    args = ap.parse_args()

    from meia.control.explore import Explorer
    from meia.eval.memory_eval import score_memory
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    world = CafeWorld(args.seed)
    memory = MultimodalMemory()
    robot = TimedRobot(world.robot_io())
    t0 = time.perf_counter()
    rep = Explorer(robot, memory).run()
    seconds = time.perf_counter() - t0
    ms = memory.update_ms
    at20 = statistics.median(ms[10:30])
    at200 = statistics.median(ms[190:210]) if len(ms) >= 210 else statistics.median(ms[-20:])
    score = score_memory(world, memory)
    if args.pictures:
        from pathlib import Path

        from meia.eval.memory_eval import save_occupancy_comparison

        d = Path(args.pictures)
        d.mkdir(parents=True, exist_ok=True)
        memory.image.save_floor_plan(d / f"floor_plan_{args.tag}.png", scale=2)
        save_occupancy_comparison(world, memory.image, d / f"occupancy_{args.tag}.png")
    parts = {k: round(statistics.median(v), 2) for k, v in memory.update_parts_ms.items() if v}
    gym_out = gym_resets(memory, args.seed, args.gym_resets) if args.gym_resets > 0 else None
    print(json.dumps({
        "benchmark": "explore-v1",
        "model": "builtin frontier explorer (no LLM)",
        "seed": args.seed,
        "observations": len(ms),
        "update_ms_at_20": round(at20, 2),
        "update_ms_at_200": round(at200, 2),
        "ratio_200_over_20": round(at200 / at20, 3),
        "update_ms_median": round(statistics.median(ms), 2),
        "update_parts_ms_median": parts,
        "explore_seconds": round(seconds, 2),
        "explore_split_s": {"render": round(robot.observe_s, 2), "memory_update": round(sum(ms) / 1000.0, 2),
                            "rest": round(seconds - robot.observe_s - sum(ms) / 1000.0, 2)},
        "viewpoints": rep.viewpoints,
        "path_m": round(rep.path_m, 2),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "median_error_m": score["median_error_m"],
        "p90_error_m": score["p90_error_m"],
        "paper_estimator": score["paper_estimator"],
        "coverage": score["coverage"],
        "occupancy_iou": score["occupancy_iou"],
        "gym": gym_out,
    }, indent=2))
    world.close()


class TimedRobot:
    """The `RobotIO` passed through, with the time spent rendering camera images summed (``observe_s``)."""

    def __init__(self, robot):
        self._robot = robot
        self.observe_s = 0.0

    def observe(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return self._robot.observe(*args, **kwargs)
        finally:
            self.observe_s += time.perf_counter() - t

    def __getattr__(self, name):
        return getattr(self._robot, name)


def gym_resets(memory, seed: int, n: int) -> dict:
    """Store `memory` as the env's cache entry (temporary cache folder), then time make() and `n` resets."""
    import os
    import tempfile

    import gymnasium as gym

    import meia.envs  # noqa: F401 - registers meia/Cafe-v0
    from meia.eval.gym_env import CACHE_ENV, cache_path, store_memory

    with tempfile.TemporaryDirectory() as tmp:
        old = os.environ.get(CACHE_ENV)
        os.environ[CACHE_ENV] = tmp
        try:
            path, key = cache_path(seed)
            store_memory(memory, path, key)
            t = time.perf_counter()
            env = gym.make("meia/Cafe-v0", world_seed=seed)
            make_s = time.perf_counter() - t
            resets = []
            for k in range(n):
                t = time.perf_counter()
                env.reset(seed=k)
                resets.append(time.perf_counter() - t)
            env.close()
        finally:
            if old is None:
                os.environ.pop(CACHE_ENV, None)
            else:
                os.environ[CACHE_ENV] = old
    return {"make_s_cached": round(make_s, 2), "first_reset_s": round(resets[0], 2),
            "reset_s_median_after_first": round(statistics.median(resets[1:]), 2) if n > 1 else None,
            "resets": n}


if __name__ == "__main__":
    main()
