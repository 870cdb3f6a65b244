"""Pipeline rounds on this machine: seconds per round (and where they go), path, model calls. Prints JSON.

    .venv/bin/python benchmarks/bench_pipeline.py [--rounds 3] [--seed 0] [--split train] [--model builtin]

Runs rounds ``0 .. rounds-1`` of `meia.eval.pipeline` one after another in this process (the explored
memory of the pipeline scene comes from the cache, `meia.eval.pipeline.pipeline_memory`; the time to load
or explore it is reported apart). Per round: wall seconds, the seconds until the group sat down, metres
driven, model calls, tokens, and whether the round succeeded. The summary gives the median and the
maximum seconds per round and what 20 rounds take on one and on two workers (two workers share this
machine's cores, so the estimate for two is the one-worker figure halved only where two cores are free).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=3, help="rounds to run (default 3)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--split", default="train", choices=("train", "heldout"))
    ap.add_argument("--model", default="builtin")
    args = ap.parse_args()
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")

    from meia.eval import pipeline as P
    from meia.sim.scenario import make_round

    t = time.perf_counter()
    scene, memory = P.pipeline_memory(args.seed)
    memory_s = time.perf_counter() - t
    chat = P.make_chat(args.model)
    rows = []
    for k in range(args.rounds):
        spec = make_round(args.seed, k, args.split)
        t = time.perf_counter()
        rec = P.run_round(spec, chat, memory, scene, index=k)
        secs = time.perf_counter() - t
        seated_at = next((d["t"] for d in rec["dialogue"] if d["text"].startswith("Here you are")), None)
        rows.append({"round": rec["round"], "id": rec["id"], "seconds": round(secs, 1), "seated_after_s": seated_at,
                     "path_m": rec["path_m"], "model_calls": rec["model_calls"], "tokens": rec["tokens"],
                     "guests": len(rec["group"]), "needs": rec["needs_total"], "anomalies": rec["anomalies_total"],
                     "questions": rec["questions_total"], "success": rec["success"], "failures": rec["failures"]})
    secs = [r["seconds"] for r in rows]
    med = statistics.median(secs)
    print(json.dumps({
        "benchmark": "pipeline-v1 rounds", "model": chat.name, "split": args.split, "seed": args.seed,
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
        "memory_load_or_explore_s": round(memory_s, 1),
        "seconds_per_round": {"median": round(med, 1), "max": round(max(secs), 1), "mean": round(statistics.mean(secs), 1)},
        "estimate_20_rounds_s": {"workers_1": round(20 * statistics.mean(secs)),
                                 "workers_2": round(20 * statistics.mean(secs) / min(2, os.cpu_count() or 1))},
        "rounds": rows,
    }, indent=1))


if __name__ == "__main__":
    main()
