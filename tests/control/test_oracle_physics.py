"""The oracle's plans, executed in the physics world, meet their goals: the first 20 of the benchmark's 50
seeded goal sets (5 of them with misplaced chairs; every predicate, and every physical skill but two producers).

The robot plans from what it perceives plus what the guest reported (the goals); each set is
graded against its written goals in the simulator, and the domain's prediction is cross-checked
against the world and against the robot's perception after every step. The sets run as the
registered benchmark ``oracle-physics-v1`` on two worker processes (`meia.eval.runner`).

Chairs are carried by the hand and base (suction on the back) and checked by eye; cleaning goes by
tool coverage. The whole benchmark, ``meia bench oracle-physics-v1`` (50 sets), measured 50/50 (README); the
suite runs the first 20 to stay within its time budget."""

import pytest

from meia.domain import SKILL_NAMES
from meia.eval import registry

N_SETS = 20


@pytest.mark.slow
def test_twenty_oracle_plans_meet_every_goal_in_physics(explored, tmp_path):
    memory_dir = tmp_path / "memory"
    explored[0].save(memory_dir)
    bench = registry.get("oracle-physics-v1")
    records, summary = bench.run(tmp_path / "oracle-physics.jsonl", workers=2, n=N_SETS, memory_dir=str(memory_dir))
    assert len(records) == N_SETS and not any(r.get("error") for r in records), [r.get("error") for r in records]
    results = [r["result"] for r in records]
    for r in results:  # honest: whatever the robot believes done is done in the world, and its model never drifts
        assert not (r["believed_success"] and r["unmet"]), r
        assert r["disagreements"] == [] and r["perceived_disagreements"] == [], r
    # every set is carried out completely, misplaced chairs included
    assert [(r["predicates"], r["failed_steps"]) for r in results if not r["success"]] == []
    assert sum("chairs_straight" in r["predicates"] for r in results) >= 5  # the chair skill is really exercised
    assert set(summary["predicates_used"]) == {"served", "lights", "curtains", "ac", "table_clean", "floor_clean",
                                               "chairs_straight"}
    # every physical skill but two producers (the first water and bread sets are the 28th and 29th; both
    # producers are served in physics by tests/control/test_skills.py, and the whole benchmark uses them)
    left_out = {"say", "pour_water", "grab_bread"}
    assert set(summary["skills_used"]) == set(SKILL_NAMES) - left_out, set(SKILL_NAMES) - set(summary["skills_used"])
