"""SSL (DESIGN section 5) checked by hand on small cases: l_g from the oracle, l_c from physics flags + symbolic redundancy."""

import pytest

from meia.eval.planning import case_errors, oracle_length_of, score_run, summarise

CASE = {"id": "t-1", "kind": "short", "instruction": "coffee here and lights off",
        "setup": {"lights": "on"},
        "goals": [{"predicate": "served", "item": "coffee", "target": "table_3"},
                  {"predicate": "lights", "state": "off"}]}


def mv(t):
    return {"skill": "move_to", "args": {"target": t}}


COFFEE = [mv("coffee_machine"), {"skill": "make_coffee", "args": {}}, mv("table_3"),
          {"skill": "place", "args": {"target": "table_3"}}]
LIGHTS = [mv("light_switch"), {"skill": "control_lights", "args": {"state": "off"}}]
OPTIMAL = COFFEE + LIGHTS


def test_oracle_length_is_six():
    assert oracle_length_of(CASE) == 6


def test_optimal_plan_scores_one():
    s = score_run(CASE, OPTIMAL, [True] * 6, [True, True])
    assert (s["l_g"], s["l_p"], s["l_c"], s["redundant"]) == (6, 6, 6, [])
    assert s["ssl"] == 1.0


def test_padded_plan_scores_lg_over_lp():
    # two extra moves that change nothing useful: 6 / 8
    padded = [mv("bar"), *COFFEE, mv("door"), *LIGHTS]
    s = score_run(CASE, padded, [True] * 8, [True, True])
    assert s["redundant"] == [0, 5]
    assert s["l_c"] == 6 and s["l_p"] == 8
    assert s["ssl"] == pytest.approx(6 / 8)


def test_half_met_case_scores_half():
    # only the lights: s = 1/2, l_c = 2 correct of l_g = 6, l_p = 2 -> 0.5 * 2 / 6
    s = score_run(CASE, LIGHTS, [True, True], [False, True])
    assert s["s"] == 0.5 and s["l_c"] == 2
    assert s["ssl"] == pytest.approx(0.5 * 2 / 6)


def test_failing_step_not_counted_as_correct():
    # the place fails in physics: it and the coffee steps before it still ran, but place is not correct;
    # the steps that only served the failed place become redundant (removing them changes no goal)
    s = score_run(CASE, OPTIMAL, [True, True, True, False, True, True], [False, True])
    assert 3 in s["failed"] and 3 not in s["correct"]
    assert s["correct"] == [4, 5]
    assert s["ssl"] == pytest.approx(0.5 * 2 / 6)
    assert case_errors([], s, [False, True]) == ["redundant_step", "execution_failure", "goal_not_met"]


def test_redundant_repeated_step():
    # the lights switched off twice: the second press is redundant, one of the two stays correct
    plan = OPTIMAL + [{"skill": "control_lights", "args": {"state": "off"}}]
    s = score_run(CASE, plan, [True] * 7, [True, True])
    assert s["redundant"] == [6] and s["l_c"] == 6
    assert s["ssl"] == pytest.approx(6 / 7)


def test_rejected_plan_counts_its_length():
    s = score_run(CASE, [], [], [False, False], l_p=5)
    assert s["ssl"] == 0.0 and s["l_p"] == 5
    assert case_errors([{"type": "unknown_object"}, {"type": "wrong_order"}], s, [False, False]) == [
        "unknown_skill_or_object", "wrong_order", "goal_not_met"]


def test_summary_rates_per_kind():
    rows = [{"method": "m", "id": "a", "kind": "short", "success": True, "goals_met": 2, "goals_total": 2, "ssl": 1.0,
             "errors": []},
            {"method": "m", "id": "b", "kind": "long", "success": False, "goals_met": 1, "goals_total": 4, "ssl": 0.2,
             "errors": ["goal_not_met"]}]
    out = summarise([{"id": f"m/{r['id']}", "result": r} for r in rows], "f.jsonl", "builtin")
    m = out["methods"]["m"]
    assert m["short"] == {"esr_a": 1.0, "esr_b": 1.0, "ssl": 1.0, "n": 1}
    assert m["long"] == {"esr_a": 0.0, "esr_b": 0.25, "ssl": 0.2, "n": 1}
    assert m["all"]["esr_b"] == 0.5 and m["errors"]["goal_not_met"] == 1


def test_recorded_steps_with_ok_and_reason_keys_are_scored_alike():
    # the results file keeps each step as {"skill", "args", "ok", "reason"}; redundancy must see through that
    padded = [mv("bar"), *COFFEE, mv("door"), *LIGHTS]
    recorded = [{**s, "ok": True, "reason": None} for s in padded]
    s = score_run(CASE, recorded, [True] * 8, [True, True])
    assert s["redundant"] == [0, 5] and s["ssl"] == pytest.approx(6 / 8)


def test_rescore_recomputes_from_the_recorded_outcome():
    from meia.eval.planning import rescore

    padded = [mv("bar"), *COFFEE, mv("door"), *LIGHTS]
    result = {"steps": [{**s, "ok": True, "reason": None} for s in padded], "l_p": 8, "l_g": 6, "ssl": 1.0,
              "goals_checked": [{**g, "met": True} for g in CASE["goals"]], "validator_errors": [], "errors": []}
    out = rescore(result, CASE)
    assert out["ssl"] == 0.75 and out["l_c"] == 6 and out["errors"] == ["redundant_step"]
