"""Control benchmark: seconds per skill execution (median per skill) and oracle planning time. Prints JSON.

    .venv/bin/python benchmarks/bench_control.py [--sets 10] [--memory DIR]

Skills are timed while executing oracle plans for random goal sets in the physics world
(after one exploration of the default cafe, or a saved memory); the oracle is timed on
random goal sets of 2, 5 and 10 goals (pure symbolic search).
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sets", type=int, default=10)
    ap.add_argument("--memory", default=None)
    ap.add_argument("--oracle-cases", type=int, default=30)
    args = ap.parse_args()

    from meia.eval.gym_env import sample_task
    from meia.control.executor import Executor
    from meia.control.explore import Explorer
    from meia.domain import CafeDomain, oracle_plan
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    if args.memory:
        base = MultimodalMemory.load(args.memory)
    else:
        w = CafeWorld(0)
        base = MultimodalMemory()
        Explorer(w.robot_io(), base).run()
        w.close()
    rng = np.random.default_rng(7)
    tables = [f"table_{i}" for i in range(1, 13)]
    times: dict[str, list[float]] = {}
    ok = 0
    for _ in range(args.sets):
        setup, goals = sample_task(rng, tables)
        world = CafeWorld(0)
        world.set_up(setup)
        ex = Executor(world.robot_io(), copy.deepcopy(base))
        plan = oracle_plan(ex.domain(), ex.state(), goals)
        for step in plan:
            t = time.perf_counter()
            res = ex.runner.run(step["skill"], step["args"])
            times.setdefault(step["skill"], []).append(time.perf_counter() - t)
            if not res.ok:
                break
        else:
            ok += 1
        world.close()

    domain = CafeDomain.default(12)
    oracle = {}
    for n in (2, 5, 10):
        ts = []
        for k in range(args.oracle_cases):
            r = np.random.default_rng(1000 * n + k)
            setup = {"dirty_tables": [], "spills_near": [], "misplaced_chairs_at": [], "lights": "on", "curtains": "open",
                     "ac": {"power": "on", "temperature": 26}}
            goals = []
            while len(goals) < n:
                kind = r.integers(0, 7)
                t = str(r.choice(tables))
                if kind <= 2:
                    goals.append({"predicate": "served", "item": str(r.choice(["coffee", "water", "milk", "bread"])), "target": t})
                elif kind == 3 and t not in setup["dirty_tables"]:
                    setup["dirty_tables"].append(t)
                    goals.append({"predicate": "table_clean", "target": t})
                elif kind == 4 and t not in setup["spills_near"]:
                    setup["spills_near"].append(t)
                    goals.append({"predicate": "floor_clean", "target": t})
                elif kind == 5 and t not in setup["misplaced_chairs_at"]:
                    setup["misplaced_chairs_at"].append(t)
                    goals.append({"predicate": "chairs_straight", "target": t})
                elif kind == 6 and not any(g["predicate"] == "lights" for g in goals):
                    goals.append({"predicate": "lights", "state": "off"})
            state = domain.initial_state(setup)
            t0 = time.perf_counter()
            oracle_plan(domain, state, goals)
            ts.append((time.perf_counter() - t0) * 1000)
        oracle[f"{n}_goals_ms_median"] = round(statistics.median(ts), 2)
        oracle[f"{n}_goals_ms_max"] = round(max(ts), 2)
    print(json.dumps({
        "benchmark": "control-v1",
        "model": "none (oracle plans, executed by the physical skills)",
        "goal_sets": args.sets,
        "plans_fully_executed": ok,
        "skill_seconds_median": {k: round(statistics.median(v), 3) for k, v in sorted(times.items())},
        "skill_calls": {k: len(v) for k, v in sorted(times.items())},
        "oracle": oracle,
    }, indent=2))


if __name__ == "__main__":
    main()
