"""Seconds per EQA question (single- and multi-round) and the share of it spent updating the memory.

    python benchmarks/bench_eqa.py --results out/bench/eqa-v1.jsonl      # from a `meia bench eqa` results file
    python benchmarks/bench_eqa.py --scene scene_000 [--single 5]         # or run one scene now (builtin)

From a results file: every finished episode's per-question rows (``seconds``: the answer loop's wall time from
receiving the question to the answer; ``update_seconds``: the part spent in `MultimodalMemory.update`, image
and language memory), grouped by mode and ablation. Run directly: scene SCENE multi-round (all its questions,
memory kept) and its first SINGLE questions single-round (memory emptied, the robot at the door). Also the
loop's notes: table-top things it knew at the answer only from its notes, not from the language memory
(objects seen with too few pixels for the memory), on average per question.
Prints JSON only (the pybullet banner goes to stderr).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import sys
import time


def _group(rows_by_key: dict) -> dict:
    out = {}
    for key, rows in rows_by_key.items():
        secs = [r["seconds"] for r in rows]
        upd = sum(r["update_seconds"] for r in rows)
        out[key] = {"questions": len(rows), "seconds_per_question": round(sum(secs) / len(secs), 2),
                    "median_seconds": round(statistics.median(secs), 2), "max_seconds": round(max(secs), 2),
                    "memory_update_share": round(upd / max(sum(secs), 1e-9), 3),
                    "acc": round(sum(r["correct"] for r in rows) / len(rows), 3),
                    "pl_cm": round(sum(r["pl_cm"] for r in rows) / len(rows), 1),
                    "table_top_things_only_in_notes": round(sum(len(r.get("notes_only", [])) for r in rows) / len(rows), 2)}
    return out


def from_results(path: str) -> dict:
    from meia.eval.runner import read_results

    header, records = read_results(path)
    groups: dict = {}
    for r in records:
        res = r.get("result")
        if not res:
            continue
        key = res["mode"] if res["ablation"] == "full" else f"single/{res['ablation']}"
        groups.setdefault(key, []).extend(res["questions"])
    return {"results": path, "model": next((r["result"]["model"] for r in records if r.get("result")), None),
            "by_mode": _group(groups)}


def run_scene(scene_id: str, single: int) -> dict:
    from meia.eval import eqa

    data = eqa._dataset(None)
    scene = next(s for s in data["scenes"] if s["id"] == scene_id)
    qs = [q for q in data["questions"] if q["scene"] == scene_id]
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(sys.stderr):
        world = eqa._scene_world(scene)
    build_s = time.perf_counter() - t0
    multi = eqa.run_questions(world, qs, mode="multi")
    world = eqa._scene_world(scene)
    single_rows = eqa.run_questions(world, qs[:single], mode="single")
    return {"scene": scene_id, "model": "builtin", "scene_build_seconds": round(build_s, 2),
            "by_mode": _group({"multi": multi, "single": single_rows})}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", help="a results file written by `meia bench eqa-v1`")
    ap.add_argument("--scene", default="scene_000")
    ap.add_argument("--single", type=int, default=5, help="single-round questions to run (first N of the scene)")
    args = ap.parse_args()
    with contextlib.redirect_stdout(sys.stderr):
        import pybullet  # noqa: F401 - its banner goes to stderr
    out = from_results(args.results) if args.results else run_scene(args.scene, args.single)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
