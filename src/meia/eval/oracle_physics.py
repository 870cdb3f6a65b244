"""``oracle-physics-v1``: the domain's optimal plans executed by the robot in physics.

Description:
    Seeded goal sets (1-3 sub-tasks, with the anomalies and device states they need; the first set
    is fixed to two cleaning jobs so that both tools and ``put_back`` are used) in the default
    cafe. The robot plans with the A* oracle from its belief (what it perceives plus the goals as
    reported) and executes the plan through `RobotIO`.

Success conditions:
    Every step succeeds, every written goal is met in the world, the robot itself sees every goal
    met, and the domain's prediction agrees after every step with the world (``disagreements``) and
    with what the robot perceives (``perceived_disagreements``).

This is the skills' conformance test in physics (`tests/control/test_oracle_physics.py` runs it
with 50 sets on two workers).
"""

from __future__ import annotations

import copy

import numpy as np

FIXED = [({"dirty_tables": ["table_9"], "spills_near": ["table_6"]},
          [{"predicate": "table_clean", "target": "table_9"}, {"predicate": "floor_clean", "target": "table_6"}])]
_MEMORY: dict = {}


def episodes(n: int = 50, seed: int = 2024, world_seed: int = 0, memory_dir: str | None = None) -> list[dict]:
    from meia.eval.gym_env import sample_task

    rng = np.random.default_rng(seed)
    tables = [f"table_{i}" for i in range(1, 13)]
    tasks = FIXED + [sample_task(rng, tables) for _ in range(max(0, int(n) - len(FIXED)))]
    return [{"id": f"set-{k:03d}", "setup": setup, "goals": goals} for k, (setup, goals) in enumerate(tasks[: int(n)])]


def _memory(config: dict):
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    key = (config.get("memory_dir"), int(config.get("world_seed", 0)))
    if key not in _MEMORY:
        if key[0]:
            _MEMORY[key] = MultimodalMemory.load(key[0])
        else:
            from meia.eval.cases import memory_for

            with CafeWorld(key[1]) as world:
                _MEMORY[key] = memory_for(world)
    return _MEMORY[key]


def episode(ep: dict, config: dict) -> dict:
    from meia.agent.instruct import belief_state
    from meia.control.executor import Executor
    from meia.domain import oracle_plan
    from meia.eval.scoring import grade, world_cross_check
    from meia.sim.world import CafeWorld

    base = _memory(config)
    with CafeWorld(int(config.get("world_seed", 0))) as world:
        world.set_up(ep["setup"])
        ex = Executor(world.robot_io(), copy.deepcopy(base), cross_check=world_cross_check(world))
        ex.note_request()
        state = belief_state(ex.perceived(), ep["goals"])
        plan = oracle_plan(ex.domain(), state, ep["goals"])
        rep = ex.run(plan, ep["goals"], state=state)
        graded = grade(world, ep["goals"])
    ok = (rep.steps_ok and all(g["met"] for g in graded) and rep.believed_success and not rep.disagreements
          and not rep.perceived_disagreements)
    return {"success": bool(ok), "plan": [s["skill"] for s in plan], "predicates": [g["predicate"] for g in ep["goals"]],
            "failed_steps": [s for s in rep.steps if not s["ok"]], "unmet": [g for g in graded if not g["met"]],
            "believed_success": rep.believed_success, "disagreements": rep.disagreements,
            "perceived_disagreements": rep.perceived_disagreements, "path_cm": rep.path_cm}


def summary(records) -> dict:
    done = [r["result"] for r in records if r.get("result")]
    return {"episodes": len(records), "errors": sum(1 for r in records if r.get("error")),
            "success": sum(r["success"] for r in done), "success_rate": round(sum(r["success"] for r in done) / len(done), 4)
            if done else 0.0, "skills_used": sorted({s for r in done for s in r["plan"]}),
            "predicates_used": sorted({p for r in done for p in r["predicates"]}),
            "median_seconds": float(np.median([r["seconds"] for r in records])) if records else None}


def table(s) -> str:
    return "\n".join(["model: oracle (A*, symbolic) executed by the robot in physics",
                      "| sets | success | rate | errors | median s per set |", "|---|---|---|---|---|",
                      f"| {s['episodes']} | {s['success']} | {s['success_rate']:.3f} | {s['errors']} | {s['median_seconds']} |"])
