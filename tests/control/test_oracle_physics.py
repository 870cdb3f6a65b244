"""The oracle's plans, executed in the physics world, meet their goals: 50 seeded goal sets.

The robot plans from what it perceives plus what the guest reported (the goals); each set is
graded against its written goals in the simulator, and the domain's prediction is cross-checked
against the world after every step (on the fields the robot has perceived)."""

import copy

import numpy as np
import pytest

from meia.eval.gym_env import sample_task
from meia.agent.instruct import belief_state
from meia.control.executor import Executor
from meia.domain import SKILL_NAMES, oracle_plan
from meia.eval.scoring import grade, world_cross_check
from meia.sim.world import CafeWorld

N_SETS = 50


@pytest.mark.slow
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
            ex = Executor(world.robot_io(), copy.deepcopy(base), cross_check=world_cross_check(world))
            ex.note_request()
            state = belief_state(ex.perceived(), goals)
            plan = oracle_plan(ex.domain(), state, goals)
            rep = ex.run(plan, goals, state=state)
            graded = grade(world, goals)
            used_skills |= {s["skill"] for s in plan}
            used_predicates |= {g["predicate"] for g in goals}
            if (not rep.steps_ok or not all(g["met"] for g in graded) or rep.disagreements or rep.perceived_disagreements
                    or not rep.believed_success):
                failures.append((k, goals, [s for s in rep.steps if not s["ok"]], rep.disagreements, rep.perceived_disagreements,
                                 [g for g in graded if not g["met"]]))
        finally:
            world.close()
    assert failures == [], failures
    assert used_predicates == {"served", "lights", "curtains", "ac", "table_clean", "floor_clean", "chairs_straight"}
    assert used_skills == set(SKILL_NAMES) - {"say"}, set(SKILL_NAMES) - used_skills
