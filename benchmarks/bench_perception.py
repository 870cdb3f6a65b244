"""Perception benchmark: `MultimodalMemory.update` alone, on frames recorded in the same run, against the
time the simulator took to render those frames. Prints JSON.

    .venv/bin/python benchmarks/bench_perception.py [--seed 0] [--max-viewpoints 40] [--repeats 1]

The default cafe is explored once by the frontier explorer; every ``observe`` call is timed and its
`Observation` kept (the labels of every segmentation id seen are read then, so the replay does not
touch the world). The recorded frames are then fed, in order, into a fresh memory ``--repeats``
times and each update is timed. Reported (medians over frames, all measured in this run):

* ``render_ms`` / ``update_ms``: per camera and overall; the update split into its parts (image
  memory, language memory, device-state readers);
* ``update_over_render``: median over frames of (update time / render time of that frame), and the
  ratio of the medians; the aim is at most 0.25;
* ``update_ms_at_20`` / ``update_ms_at_200`` and their ratio (windows of 20 observations, aim <= 1.5);
* ``cpu``: the same ratios with process CPU time (``time.process_time``) for both the render and the
  update: on a machine shared with other jobs, wall times stretch unevenly (the renderer and NumPy
  wait for the cores differently), CPU times much less so;
* ``first_read_ms``: the first query of the replayed language memory (it brings the surface boxes
  of the objects changed since the last read up to date, work an update leaves to the next read);
* the replayed memory's score against the true layout (position errors, ours and the paper's
  estimator, key objects, coverage, occupancy IoU, also against the layout rasterised robustly to
  floating-point ties on cell boundaries).

``--profile FILE`` writes a cProfile of the replay.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np


class RecordingRobot:
    """A `RobotIO` stand-in that passes everything through and times and keeps every observation."""

    def __init__(self, robot):
        self._robot = robot
        self.frames: list = []
        self.render_ms: list[float] = []
        self.render_cpu_ms: list[float] = []

    def observe(self, camera="head", width=320, height=240):
        t, c = time.perf_counter(), time.process_time()
        obs = self._robot.observe(camera, width, height)
        self.render_ms.append((time.perf_counter() - t) * 1000.0)
        self.render_cpu_ms.append((time.process_time() - c) * 1000.0)
        self.frames.append(obs)
        return obs

    def __getattr__(self, name):
        return getattr(self._robot, name)


def window_median(ms, at: int, half: int = 10) -> float:
    """Median of the observations around index ``at`` (or the last ``2*half`` when there are fewer)."""
    if len(ms) >= at + half:
        return statistics.median(ms[at - half:at + half])
    return statistics.median(ms[-2 * half:])


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-viewpoints", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=1, help="replays of the recorded frames (medians over all)")
    ap.add_argument("--profile", default=None, help="write a cProfile of the replay to this file")
    args = ap.parse_args(argv)

    from meia.control.explore import Explorer
    from meia.eval.memory_eval import score_memory
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    world = CafeWorld(args.seed)
    rec = RecordingRobot(world.robot_io())
    t0 = time.perf_counter()
    Explorer(rec, MultimodalMemory(), max_viewpoints=args.max_viewpoints).run()
    explore_s = time.perf_counter() - t0
    frames, render_ms = rec.frames, rec.render_ms
    ids = set()
    for o in frames:
        if o.segmentation is not None:
            ids.update(np.unique(o.segmentation).tolist())
    labels = {int(i): world.describe_id(int(i)) for i in ids}
    labels = {k: v for k, v in labels.items() if v is not None}

    per_frame = [[] for _ in frames]
    per_frame_cpu = [[] for _ in frames]
    parts = {k: [[] for _ in frames] for k in ("image", "language", "devices")}
    memory = None
    profiler = None
    if args.profile:
        import cProfile

        profiler = cProfile.Profile()
    warm = MultimodalMemory()
    warm.update(frames[0], labels)  # imports and caches outside the timing
    for _ in range(max(1, args.repeats)):
        memory = MultimodalMemory()
        if profiler is not None:
            profiler.enable()
        for k, o in enumerate(frames):
            t, c = time.perf_counter(), time.process_time()
            memory.update(o, labels)
            per_frame[k].append((time.perf_counter() - t) * 1000.0)
            per_frame_cpu[k].append((time.process_time() - c) * 1000.0)
            for name in parts:
                if hasattr(memory, "update_parts_ms"):  # older versions of MEM did not split the time
                    parts[name][k].append(memory.update_parts_ms[name][-1])
        if profiler is not None:
            profiler.disable()
    if profiler is not None:
        profiler.dump_stats(args.profile)
    t = time.perf_counter()
    memory.language.entries()
    first_read_ms = (time.perf_counter() - t) * 1000.0
    update_ms = [statistics.median(v) for v in per_frame]
    ratios = [u / r for u, r in zip(update_ms, render_ms)]
    update_cpu = [statistics.median(v) for v in per_frame_cpu]
    render_cpu = rec.render_cpu_ms
    ratios_cpu = [u / r for u, r in zip(update_cpu, render_cpu)]
    score = score_memory(world, memory)
    world.close()

    def by_camera(values):
        out = {}
        for cam in sorted({o.camera for o in frames}):
            v = [x for x, o in zip(values, frames) if o.camera == cam]
            out[cam] = round(statistics.median(v), 2)
        return out

    at20, at200 = window_median(update_ms, 20), window_median(update_ms, 200)
    out = {
        "benchmark": "perception-v1",
        "model": "builtin MEM (no LLM)",
        "seed": args.seed,
        "frames": len(frames),
        "image": f"{frames[0].rgb.shape[1]}x{frames[0].rgb.shape[0]}",
        "repeats": max(1, args.repeats),
        "render_ms_median": round(statistics.median(render_ms), 2),
        "render_ms_by_camera": by_camera(render_ms),
        "update_ms_median": round(statistics.median(update_ms), 2),
        "update_ms_by_camera": by_camera(update_ms),
        "update_parts_ms_by_camera": {name: by_camera([statistics.median(v) for v in vals])
                                      for name, vals in parts.items() if all(vals)},
        "update_over_render_median": round(statistics.median(ratios), 3),
        "update_over_render_p90": round(float(np.percentile(ratios, 90)), 3),
        "update_over_render_of_medians": round(statistics.median(update_ms) / statistics.median(render_ms), 3),
        "update_over_render_by_camera": {c: round(u / r, 3) for (c, u), r in
                                         zip(by_camera(update_ms).items(), by_camera(render_ms).values())},
        "cpu": {
            "render_ms_by_camera": by_camera(render_cpu),
            "update_ms_by_camera": by_camera(update_cpu),
            "update_over_render_median": round(statistics.median(ratios_cpu), 3),
            "update_over_render_by_camera": by_camera(ratios_cpu),
            "ratio_200_over_20": round(window_median(update_cpu, 200) / window_median(update_cpu, 20), 3),
        },
        "update_ms_at_20": round(at20, 2),
        "update_ms_at_200": round(at200, 2),
        "ratio_200_over_20": round(at200 / at20, 3),
        "first_read_ms": round(first_read_ms, 2),
        "explore_seconds_while_recording": round(explore_s, 2),
        "objects_found": score["objects_found"],
        "key_objects_found": score["key_objects_found"],
        "key_objects_total": score["key_objects_total"],
        "median_error_m": score["median_error_m"],
        "p90_error_m": score["p90_error_m"],
        "paper_estimator": score["paper_estimator"],
        "coverage": score["coverage"],
        "occupancy_iou": score["occupancy_iou"],
    }
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
