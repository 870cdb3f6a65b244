"""Seconds per sub-task trial (subtasks-v1) on this machine. Prints JSON.

    .venv/bin/python benchmarks/bench_subtasks.py [--trials 10] [--model builtin] [--base-url URL] [--results FILE]

Runs the registered benchmark (`meia.eval.registry`, the same trials as ``meia bench subtasks``) into a results
file (a fresh temporary one unless ``--results`` is given; a rerun of the same file resumes and times nothing
new) and reports the median of each trial's own clock per sub-task: VQA (set the panel, the head image, the
AC-panel role), spatial (a fresh cafe, guests seated, the robot's look-around, the seat choice, and the walks to
look at tables not seen yet; the explored memory comes from the exploration cache and is not timed), also split
into spatial trials with and without such a walk. The success rates are printed alongside.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=10, help="trials per sub-task (default 10)")
    ap.add_argument("--model", default="builtin")
    ap.add_argument("--base-url", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--results", type=Path, default=None)
    args = ap.parse_args()
    if args.trials < 1:
        ap.error("--trials must be at least 1")

    from meia.eval import registry, subtasks

    bench = registry.get("subtasks-v1")
    with tempfile.TemporaryDirectory(prefix="meia-bench-subtasks-") as tmp:
        path = args.results or Path(tmp) / "subtasks.jsonl"
        started = time.perf_counter()
        records, summary = bench.run(path, trials=args.trials, seed=args.seed, model=args.model,
                                     base_url=args.base_url)
        wall = time.perf_counter() - started
    spatial = [r["result"] for r in records if r.get("result") and r["result"]["task"] == "spatial"]

    def median(values):
        return round(statistics.median(values), 3) if values else None

    print(json.dumps({
        "benchmark": "subtasks-v1",
        "model": summary["model"],
        "trials": args.trials,
        "seed": args.seed,
        "median_seconds_per_trial": subtasks.seconds_per_trial(records),
        "median_seconds_spatial_without_walk": median([r["seconds"] for r in spatial if not r["looks"]]),
        "median_seconds_spatial_with_walk": median([r["seconds"] for r in spatial if r["looks"]]),
        "spatial_trials_with_walk": sum(1 for r in spatial if r["looks"]),
        "median_path_m_spatial": median([r["path_m"] for r in spatial]),
        "success_rate": {t: summary[t]["success_rate"] for t in ("vqa", "spatial")},
        "wall_seconds": round(wall, 1),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
    }, indent=2))


if __name__ == "__main__":
    main()
