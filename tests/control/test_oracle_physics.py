"""The oracle's plans, executed in the physics world, meet their goals: 50 seeded goal sets.

The robot plans from what it perceives plus what the guest reported (the goals); each set is
graded against its written goals in the simulator, and the domain's prediction is cross-checked
against the world and against the robot's perception after every step. The sets run as the
registered benchmark ``oracle-physics-v1`` on two worker processes (`meia.eval.runner`)."""

import pytest

from meia.domain import SKILL_NAMES
from meia.eval import registry

N_SETS = 50


@pytest.mark.slow
def test_fifty_oracle_plans_meet_every_goal_in_physics(explored, tmp_path):
    memory_dir = tmp_path / "memory"
    explored[0].save(memory_dir)
    bench = registry.get("oracle-physics-v1")
    records, summary = bench.run(tmp_path / "oracle-physics.jsonl", workers=2, n=N_SETS, memory_dir=str(memory_dir))
    assert len(records) == N_SETS
    failures = [(r["id"], r.get("error") or {k: r["result"][k] for k in ("failed_steps", "unmet", "disagreements",
                                                                          "perceived_disagreements", "believed_success")})
                for r in records if r.get("error") or not r["result"]["success"]]
    assert failures == [], failures
    assert summary["success"] == N_SETS
    assert set(summary["predicates_used"]) == {"served", "lights", "curtains", "ac", "table_clean", "floor_clean",
                                               "chairs_straight"}
    assert set(summary["skills_used"]) == set(SKILL_NAMES) - {"say"}, set(SKILL_NAMES) - set(summary["skills_used"])
