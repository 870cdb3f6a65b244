"""Instruction-planning throughput: cases per minute per method on this machine (JSON on stdout).

    .venv/bin/python benchmarks/bench_planning.py --n 2 --methods meia,language-planner-retrieval
    .venv/bin/python benchmarks/bench_planning.py --from-results out/planning/planning-v1.jsonl

Default: runs the first ``--n`` planning-v1 cases (kinds alternating) for each method in this process, one after the
other (the explored memory loaded once from the exploration cache first, not timed), and reports per method the
wall-clock seconds of every case, the median, cases per minute, ESR(a) of those cases, and the machine's load
average. ``--from-results FILE`` reads the per-episode seconds a ``meia bench planning`` run recorded instead
(each episode's wall clock in its worker, so with ``--workers 2`` the run's throughput is about twice as high).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import sys
import time


def _report(rows: dict[str, list[tuple[float, bool]]]) -> dict:
    out = {}
    for method, runs in rows.items():
        secs = [s for s, _ in runs]
        out[method] = {"cases": len(runs), "seconds": [round(s, 1) for s in secs],
                       "median_s": round(statistics.median(secs), 1) if secs else None,
                       "cases_per_minute": round(60.0 * len(secs) / sum(secs), 3) if secs else None,
                       "esr_a": round(sum(ok for _, ok in runs) / len(runs), 3) if runs else None}
    return out


def from_results(path: str) -> dict:
    from meia.eval.runner import read_results

    _, records = read_results(path)
    rows: dict[str, list] = {}
    for r in records:
        res = r.get("result")
        if res:
            rows.setdefault(res["method"], []).append((float(r["seconds"]), bool(res["success"])))
    return {"source": path, "methods": _report(rows)}


def run(n: int, methods: list[str], cases: str) -> dict:
    with contextlib.redirect_stdout(sys.stderr):  # pybullet's build-time line stays off stdout
        from meia.eval.planning import explored_memory, interleave, load_cases, run_method

        explored_memory(0)
    rows: dict[str, list] = {m: [] for m in methods}
    for case in interleave(load_cases(cases))[:n]:
        for m in methods:
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(sys.stderr):
                row = run_method(m, case, {"seed": 0, "cases": cases, "model": "builtin"})
            rows[m].append((time.perf_counter() - t0, bool(row["success"])))
            print(f"{m} {case['id']}: {rows[m][-1][0]:.1f} s, success {row['success']}", file=sys.stderr)
    return {"source": "run", "cases": cases, "n": n, "methods": _report(rows)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2, help="cases per method (kinds alternating)")
    ap.add_argument("--methods", default="meia,meia-no-mem,language-planner-retrieval")
    ap.add_argument("--cases", default="planning-v1")
    ap.add_argument("--from-results", default=None, help="a meia bench planning results file to read instead")
    args = ap.parse_args()
    if args.from_results:
        out = from_results(args.from_results)
    else:
        from meia.baselines import parse_methods

        out = run(args.n, parse_methods(args.methods), args.cases)
    out["load_average"] = [round(x, 2) for x in os.getloadavg()]
    out["cpus"] = os.cpu_count()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
