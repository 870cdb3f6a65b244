"""The oracle's plans, executed in the physics world, meet their goals: 50 seeded goal sets."""

import copy

import numpy as np

from meia.control.env import sample_task
from meia.control.executor import Executor
from meia.domain import SKILL_NAMES, oracle_plan
from meia.sim.world import CafeWorld

N_SETS = 50


def test_fifty_oracle_plans_meet_every_goal_in_physics(explored):
    base = explored[0]
    rng = np.random.default_rng(2024)
    tables = [f"table_{i}" for i in range(1, 13)]
    used_skills, used_predicates, failures = set(), set(), []
    # two cleaning jobs need both tools, so the first set also covers put_back; the rest are random
    fixed = [({"dirty_tables": ["table_9"], "spills_near": ["table_6"]},
              [{"predicate": "table_clean", "target": "table_9"}, {"predicate": "floor_clean", "target": "table_6"}])]
    tasks = fixed + [sample_task(rng, tables) for _ in range(N_SETS - len(fixed))]
    for k, (setup, goals) in enumerate(tasks):
        world = CafeWorld(0)
        try:
            world.set_up(setup)
            ex = Executor(world, copy.deepcopy(base))
            plan = oracle_plan(ex.domain(), ex.state(), goals)
            rep = ex.run(plan, goals)
            used_skills |= {s["skill"] for s in plan}
            used_predicates |= {g["predicate"] for g in goals}
            if not rep.success or rep.disagreements:
                failures.append((k, goals, [s for s in rep.steps if not s["ok"]], rep.disagreements))
        finally:
            world.close()
    assert failures == [], failures
    assert used_predicates == {"served", "lights", "curtains", "ac", "table_clean", "floor_clean", "chairs_straight"}
    assert used_skills == set(SKILL_NAMES) - {"say"}, set(SKILL_NAMES) - used_skills
