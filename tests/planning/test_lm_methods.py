"""language-planner, robot-prompt and the retrieval variant against the local chat server (scripted replies)."""

import json
import re
from pathlib import Path

import pytest

from meia.baselines import language_planner as lp
from meia.baselines import parse_methods, robot_prompt
from meia.control.registry import action_table
from meia.data.cases import case_domain
from meia.domain import STATIONS

TABLES = [f"table_{i}" for i in range(1, 13)]


def _actions():
    return action_table(TABLES, STATIONS)


def test_registry_parses_and_refuses():
    assert parse_methods("meia, language-planner-retrieval,meia") == ["meia", "language-planner-retrieval"]
    with pytest.raises(Exception, match="unknown method 'gpt'"):
        parse_methods("gpt")


def test_retrieval_picks_the_nearest_pool_example_and_regrounds_to_the_guest_table():
    idx, cos = lp.retrieve(lp.task_line("Could somebody make me a coffee?", "table_3"))
    assert idx in (0, 9) and cos > 0.4  # the two coffee-only examples of the pool
    assert lp.retrieve("mop up the liquid on the ground")[0] == 4
    tr = lp.Translator(_actions())
    action, score, words = tr.nearest(lp._guest("walk to the guest's table", "table_3"))
    assert action == {"skill": "move_to", "args": {"target": "table_3"}} and score > 0.9


def test_pool_holds_no_phrasing_of_the_case_sets():
    import meia.data

    def grams(text, n=5):
        toks = re.findall(r"[a-z0-9']+", text.lower())
        return {tuple(toks[i:i + n]) for i in range(len(toks) - n + 1)}

    cases = Path(meia.data.__file__).parent / "cases"
    ref = set()
    for name in ("planning-v1", "instructions", "heldout"):
        for line in (cases / f"{name}.jsonl").read_text().splitlines():
            ref |= grams(json.loads(line)["instruction"])
    for ex in lp.pool():
        assert not grams(ex["task"]) & ref, ex["task"]
    assert len(lp.pool()) == 10


def test_language_planner_generates_translates_and_stops(llm_server, llm):
    for text in ("Step 1: walk over to the coffee machine", "brew a coffee", "head to table 3",
                 "put the held item on table 3", "sing a song about the moon"):
        llm_server.push(llm_server.reply(text))
    example = lp.pool()[0]
    plan, trace, tokens = lp.plan_with_lm(llm(), lp.Translator(_actions()), example,
                                          lp.task_line("A coffee for me please", "table_3"))
    assert plan == [{"skill": "move_to", "args": {"target": "coffee_machine"}}, {"skill": "make_coffee", "args": {}},
                    {"skill": "move_to", "args": {"target": "table_3"}}, {"skill": "place", "args": {"target": "table_3"}}]
    assert trace[-1]["score"] < lp.CUTOFF  # the off-task step scores under the cutoff: generation stops
    assert tokens == 5 * 1050
    prompts = [b["messages"][-1]["content"] for b in llm_server.bodies]
    assert example["task"] in prompts[0] and "Task: A coffee for me please (the guest sits at table 3)" in prompts[0]
    assert prompts[0].rstrip().endswith("Step 1:")
    assert "Step 1: walk to the coffee machine\nStep 2: make a cup of coffee at the machine\nStep 3:" in prompts[2]


def test_language_planner_samples_vote_and_repeat_penalty(llm_server, llm):
    # two samples a step: the agreeing pair wins; a repeated action is penalised below the cutoff
    for text in ("walk to the kettle", "walk to the kettle", "pour some water", "pour some water",
                 "pour some water", "pour some water"):
        llm_server.push(llm_server.reply(text))
    plan, trace, _ = lp.plan_with_lm(llm(), lp.Translator(_actions()), lp.pool()[1], "water please", samples=2)
    assert [s["skill"] for s in plan] == ["move_to", "pour_water"]
    assert trace[2]["score"] < lp.CUTOFF  # pour_water again: its cos minus REPEAT_PENALTY 0.5
    bodies = llm_server.bodies
    assert bodies[0]["temperature"] == 0.7 and {bodies[0]["seed"], bodies[1]["seed"]} == {0, 1}


def test_robot_prompt_conversation_and_feedback_round(llm_server, llm):
    bad = {"task_cohesion": {"task_sequence": ["move_to(espresso_bar)", "make_coffee()"], "step_instructions": []},
           "environment_before": {}, "environment_after": {}, "instruction_summary": "coffee", "question": ""}
    good = {"task_cohesion": {"task_sequence": ["move_to(coffee_machine)", "make_coffee()", "move_to(table_3)",
                                               "place(table_3)", "move_to(light_switch)", "control_lights(state=off)"],
                              "step_instructions": []},
            "environment_before": {}, "environment_after": {"asset_states": {"lights": "off"}},
            "instruction_summary": "coffee, lights off", "question": ""}
    llm_server.push(llm_server.reply("Let me think.\n```json\n" + json.dumps(bad) + "\n```"), llm_server.reply(good))
    domain = case_domain()
    state = domain.initial_state({"lights": "on"})
    env = {"assets": list(STATIONS) + TABLES, "asset_states": {"lights": "on"}, "objects": [],
           "object_states": {"robot": "at door, hand empty"}}
    steps, rounds, tokens = robot_prompt.converse(llm(), domain, state, env, "coffee and dim the lights (table_3)")
    assert steps[-1] == {"skill": "control_lights", "args": {"state": "off"}} and len(steps) == 6
    assert len(rounds) == 2 and "unknown_object" in rounds[0]["problems"][0] and rounds[1]["problems"] == []
    assert tokens == 2 * 1050
    first, second = llm_server.bodies
    roles = [m["role"] for m in first["messages"]]
    assert roles[0] == "system" and roles.count("assistant") == 4 and roles[-1] == "user"
    text = "\n".join(m["content"] for m in first["messages"])
    for part in ("excellent interpreter", "ROBOT ACTION LIST", "move_to(target)", "task_sequence", "environment_after",
                 "Example 1", "Let's think step by step", '"object_states"'):
        assert part in text, part
    assert "Feedback from the user" in second["messages"][-1]["content"]
    assert "espresso_bar" in second["messages"][-1]["content"]


def test_robot_prompt_parses_calls():
    assert robot_prompt.parse_sequence('{"task_cohesion": {"task_sequence": ["control_ac(cooler)", "put_back()"]}}') \
        == [{"skill": "control_ac", "args": {"action": "cooler"}}, {"skill": "put_back", "args": {}}]
    with pytest.raises(ValueError, match="task_sequence"):
        robot_prompt.parse_sequence('{"plan": []}')


@pytest.mark.slow
def test_lm_methods_end_to_end_in_physics(llm_server, llm):
    """Both LM methods on one planning-v1 case through the validator and executor in physics."""
    from meia.eval.planning import load_cases, run_method

    case = next(c for c in load_cases("planning-v1") if c["id"] == "p-s13")  # lights off + bread at table_2
    good = {"task_cohesion": {"task_sequence": ["move_to(light_switch)", "control_lights(off)", "move_to(bread_cabinet)",
                                               "grab_bread()", "move_to(table_2)", "place(table_2)"]}}
    llm_server.push(llm_server.reply(good))
    row = run_method("robot-prompt", case, {"seed": 0, "cases": "planning-v1"}, model=llm())
    assert row["success"] and row["ssl"] == 1.0 and row["tokens"] == 1050, row

    for text in ("walk to the light switch", "switch the lights off", "walk to the bread cabinet", "take bread",
                 "walk to table 2", "put the held item on table 2", "done"):
        llm_server.push(llm_server.reply(text))
    row = run_method("language-planner", case, {"seed": 0, "cases": "planning-v1"}, model=llm())
    assert [s["skill"] for s in row["plan"]] == ["move_to", "control_lights", "move_to", "grab_bread", "move_to",
                                                 "place"]
    assert row["success"] and row["goals_met"] == 2, row
