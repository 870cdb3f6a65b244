"""Pure parts of the methods: what meia-no-mem looks for, and how an agent run becomes l_p and errors."""

from meia.baselines.agents import agent_outcome
from meia.baselines.nomem import needed_names


def test_no_mem_looks_for_the_places_its_goals_need():
    goals = [{"predicate": "served", "item": "milk", "target": "table_4"}, {"predicate": "ac", "change": "cooler"},
             {"predicate": "floor_clean", "target": "table_9"}, {"predicate": "table_clean", "target": "table_4"}]
    assert needed_names(goals, "table_4") == ["table_4", "milk_station", "ac_panel", "mop_station", "table_9",
                                              "towel_rack"]
    assert needed_names([{"predicate": "chairs_straight", "target": "table_2"}], None) == ["table_2"]


def _step(skill, attempt, ok=True, **args):
    return {"skill": skill, "args": args, "ok": ok, "reason": None if ok else "slipped", "attempt": attempt}


def test_agent_outcome_counts_replanned_and_unreached_steps():
    plan1 = [{"skill": "move_to", "args": {"target": "kettle"}}, {"skill": "pour_water", "args": {}},
             {"skill": "move_to", "args": {"target": "table_1"}}, {"skill": "place", "args": {"target": "table_1"}}]
    plan2 = plan1[2:]
    res = {"steps": [_step("move_to", 1, target="kettle"), _step("pour_water", 1),
                     _step("move_to", 1, ok=False, target="table_1"),
                     _step("move_to", 2, ok=False, target="table_1")],
           "attempts": [{"attempt": 1, "kind": "plan", "executed": True, "plan": plan1},
                        {"attempt": 2, "kind": "replan", "executed": True, "plan": plan2}],
           "plan": plan2, "calls": {"total_tokens": 1234}, "error": "execution failed", "goals": []}
    out = agent_outcome(res)
    # 4 steps ran; the last plan's place was never reached: l_p = 5
    assert out["plan_length"] == 5 and len(out["steps"]) == 4 and out["tokens"] == 1234
    assert out["validator_errors"] == [] and out["extra"]["replans"] == 1


def test_agent_outcome_of_a_rejected_plan():
    bad = [{"skill": "move_to", "args": {"target": "moon"}}, {"skill": "make_coffee", "args": {}}]
    res = {"steps": [], "plan": [], "calls": {"total_tokens": 0}, "error": "rejected", "goals": [],
           "attempts": [{"attempt": 1, "kind": "plan", "executed": False, "plan": bad,
                         "errors": [{"type": "unknown_object", "step": 0}, {"type": "redundant_step", "step": 1}]}]}
    out = agent_outcome(res)
    assert out["plan_length"] == 2 and out["steps"] == []
    assert out["validator_errors"] == [{"type": "unknown_object", "step": 0}]
