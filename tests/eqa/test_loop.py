"""The EQA answer loop in real scenes: the built-in reasoner, metrics from the loop's own trace, the chat-model
path against the scripted server (a repaired malformed reply, reachable and unreachable plans, a wrong answer),
the eqa-v1 runner's resumability, and the command line's bad input."""

from __future__ import annotations

import json
import math
import re

import pytest
from chat_server import llm, llm_server, secret  # noqa: F401 - fixtures

from meia.agent.eqa import EqaAgent, EqaRole, RoleError, parse_question
from meia.eval import eqa as eval_eqa


@pytest.fixture(scope="module")
def data():
    from meia.eqa.dataset import load_dataset

    return load_dataset()


@pytest.fixture(scope="module")
def world0(data):
    """scene_000 of eqa-v1 (the robot is put back at the door by each test)."""
    from meia.sim.scenes import build_scene

    world = build_scene(data["scenes"][0])
    yield world
    world.close()


def _at_door(world):
    from meia.sim.layout import START_POSE

    world.robot.set_base_pose(*START_POSE)


def _question(data, qid):
    return next(q for q in data["questions"] if q["id"] == qid)


def test_parse_and_normalise():
    q = parse_question("Is the thermos closer to the wine glass than to the calendar?")
    assert (q.kind, q.objects) == ("closer", ["thermos", "wine_glass", "calendar"])
    assert parse_question("Which thing shares a table with the alarm clock?").kind == "same_table_item"
    q = parse_question("Is there anything in the cafe that I can use to start a small flame?")
    assert (q.kind, q.use) == ("affordance", "start a small flame")
    assert parse_question("Is there any hand sanitizer in the cafe?").objects == ["hand_sanitizer"]
    # other wording than the templates'
    for text, kind, objects in [
            ("Tell me what else is on the table with the remote control.", "same_table_item", ["remote_control"]),
            ("Do the bread knife and the wine glass share a table?", "same_table", ["bread_knife", "wine_glass"]),
            ("Is the thermos nearer to the wine glass or to the calendar?", "closer", ["thermos", "wine_glass", "calendar"]),
            ("Does the cafe have a sponge?", "exists", ["sponge"]),
            ("Can you find a hand sanitizer anywhere in the cafe?", "exists", ["hand_sanitizer"])]:
        q = parse_question(text)
        assert (q.kind, q.objects) == (kind, objects), text
    assert eval_eqa.normalise("Yes, it is.") == "yes" and eval_eqa.normalise("No") == "no"
    assert eval_eqa.normalise("A bread knife.") == "bread_knife" == eval_eqa.normalise("bread_knife")
    assert eval_eqa.normalise("two alarm clocks") == "alarm_clock"
    assert eval_eqa.correct("the sponge", "sponge") and not eval_eqa.correct("teapot", "sponge")


def test_builtin_answers_in_a_real_scene_and_metrics_come_from_its_trace(data, world0):
    """scene_000: the alarm clock stands on table_1 with a sponge (the dataset's answer)."""
    from meia.perception.memory import MultimodalMemory

    _at_door(world0)
    q = _question(data, "q_00002")
    robot = world0.robot_io()
    start = robot.path_length_m
    agent = EqaAgent(robot, MultimodalMemory())
    res = agent.ask(q["question"])
    assert eval_eqa.correct(res["answer"], q["answer"]), res["answer"]
    assert not res["forced"]
    moves = [t for t in res["trace"] if t["event"] == "move"]
    assert res["ec"] == len(moves) >= 1  # it had to go to the table and look down
    assert res["upc"] == sum(not m["ok"] for m in moves)
    assert res["pl_cm"] == pytest.approx(sum(m["length_m"] for m in moves) * 100, abs=1.0)
    assert res["pl_cm"] == pytest.approx((robot.path_length_m - start) * 100, abs=0.2)
    looks = [t for t in res["trace"] if t["event"] == "look_around"]
    assert not looks[0]["counted"] and sum(t["counted"] for t in looks) == res["ec"] - res["upc"]
    assert any(t["event"] == "close_look" for t in res["trace"])
    # the sponge was found on the same perceived table as the alarm clock
    known = {s.thing: s for s in agent.knowledge()}
    tables = agent.tables()
    assert agent.table_of(known["alarm_clock"], tables) == agent.table_of(known["sponge"], tables) is not None


def test_role_parse_validates():
    role = EqaRole()
    inputs = {"tables": ["table_1"]}
    d = role.parse('{"thoughts": "x", "sufficient": true, "answer": " yes ", "position": null, "look_at": null}', inputs)
    assert (d.kind, d.answer) == ("answer", "yes")
    d = role.parse('```json\n{"sufficient": false, "position": [3.5, 2], "look_at": "table_1"}\n```', inputs)
    assert (d.kind, d.x, d.y, d.look_at) == ("explore", 3.5, 2.0, "table_1")
    for bad in ('{"sufficient": true, "answer": ""}', '{"sufficient": false, "position": [1]}',
                '{"sufficient": false, "position": [90, 2]}', '{"sufficient": false, "position": [1, 2], "look_at": "table_99"}',
                '{"answer": "yes"}', "not json"):
        with pytest.raises(RoleError):
            role.parse(bad, inputs)


def _user_text(body) -> str:
    content = body["messages"][-1]["content"]
    if isinstance(content, list):
        return "\n".join(p.get("text", "") for p in content if p.get("type") == "text")
    return content


def test_llm_path_repair_reachable_unreachable_and_a_wrong_answer(data, world0, llm, llm_server):
    """Scripted replies: malformed JSON (repaired once) -> a plan to the candidate beside table_1 (reachable) ->
    a plan into the wall (unreachable: counted, fed back) -> the answer; then an answer naming a thing that is
    not in the scene (graded wrong, no crash)."""
    from meia.perception.memory import MultimodalMemory

    _at_door(world0)

    def plan_table_1(body, headers):
        text = _user_text(body)
        assert "could not be used" in text  # the repair round names the problem
        line = next(ln for ln in _user_text(body_first[0]).splitlines() if '"look_at": "table_1"' in ln)
        cand = json.loads(line[2:])
        return llm_server.reply({"thoughts": "go and look", "sufficient": False, "position": cand["position"],
                                 "look_at": "table_1"})

    body_first = []

    def malformed(body, headers):
        body_first.append(body)
        return llm_server.reply('{"thoughts": "I will go", "sufficient": false, "position": [3.1')

    def check_feedback_then_answer(body, headers):
        text = _user_text(body)
        assert "(-0.50, -0.50)" in text.split("Positions found unreachable")[1]
        return llm_server.reply({"thoughts": "the sponge is beside it", "sufficient": True, "answer": "a sponge",
                                 "position": None, "look_at": None})

    llm_server.push(malformed, plan_table_1,
                    llm_server.reply({"thoughts": "try the corner", "sufficient": False, "position": [-0.5, -0.5],
                                      "look_at": None}),
                    check_feedback_then_answer,
                    llm_server.reply({"thoughts": "I think a teapot", "sufficient": True, "answer": "teapot",
                                      "position": None, "look_at": None}))
    q = _question(data, "q_00002")
    agent = EqaAgent(world0.robot_io(), MultimodalMemory(), model=llm(), max_steps=6)
    res = agent.ask(q["question"])
    assert res["model"] == "test-model" or "test-model" in res["model"]
    assert eval_eqa.correct(res["answer"], q["answer"])
    assert (res["ec"], res["upc"]) == (2, 1)
    decisions = [t for t in res["trace"] if t["event"] == "decision"]
    assert "repaired after" in decisions[0]["reason"]
    first = llm_server.requests[0]["body"]["messages"][-1]["content"]
    assert isinstance(first, list) and sum(p.get("type") == "image_url" for p in first) == 2  # floor plan + view
    d = eval_eqa.decisions(res["trace"])  # what a results row keeps of the loop
    assert [x["skill"] for x in d] == ["explore", "explore", "answer"]
    assert d[0]["reached"] and d[0]["args"]["look_at"] == "table_1" and d[0]["m"] > 0
    assert not d[1]["reached"] and d[1]["args"]["position"] == [-0.5, -0.5] and d[1]["why"]
    assert d[2]["args"] == {"answer": "a sponge"} and d[2]["reason"] == "the sponge is beside it"
    assert "repaired after" in d[0]["reason"] and len(d[0]["reason"]) <= 100
    res2 = agent.ask(_question(data, "q_00001")["question"])  # the gold answer is envelope
    assert res2["answer"] == "teapot" and not eval_eqa.correct(res2["answer"], "envelope")


def test_rows_keep_the_loops_decisions_even_when_forced(data, world0, llm, llm_server):
    """A results row holds the decisions: here one unreachable plan, then the step limit's forced answer."""
    _at_door(world0)
    llm_server.push(llm_server.reply({"thoughts": "try the corner", "sufficient": False, "position": [-0.5, -0.5],
                                      "look_at": None}))
    (row,) = eval_eqa.run_questions(world0, [_question(data, "q_00002")], model=llm(), max_steps=1)
    assert row["forced"] and (row["ec"], row["upc"]) == (1, 1)
    first, last = row["decisions"]
    assert (first["skill"], first["reached"], first["args"]) == ("explore", False, {"position": [-0.5, -0.5]})
    assert last["skill"] == "answer" and last["forced"] and last["args"]["answer"] == row["answer"]
    assert row["parsed"]["kind"] == "same_table_item"
    json.dumps(row)


def test_eqa_runner_resumes_without_rerunning(tmp_path, data, world0, monkeypatch):
    """The registered eqa-v1 episodes on the generic runner: a second run with more episodes runs only the new one."""
    from meia.eval import registry
    from meia.eval.runner import read_results, run_episodes

    monkeypatch.setitem(eval_eqa._WORLD, "world", world0)  # the episodes rebuild scene_000 on this world
    bench = registry.get("eqa")
    assert bench.id == "eqa-v1"
    eps = [e for e in bench.build(scenes=1, mode="single") if e["id"] in ("single/q_00002", "single/q_00005")]
    assert len(eps) == 2
    path = tmp_path / "eqa.jsonl"
    cfg = bench.config(scenes=1, mode="single")
    first = run_episodes(eps[:1], bench.episode_fn, path, config=cfg, benchmark=bench.id)
    calls = []
    real = eval_eqa.episode
    monkeypatch.setattr(eval_eqa, "episode", lambda ep, config: calls.append(ep["id"]) or real(ep, config))
    second = run_episodes(eps, bench.episode_fn, path, config=cfg, benchmark=bench.id)
    assert calls == ["single/q_00005"]
    assert second[0]["result"] == first[0]["result"]
    _, records = read_results(path)
    assert sorted(r["id"] for r in records) == ["single/q_00002", "single/q_00005"]
    for rec in second:  # each row keeps the loop's decisions, consistent with its metrics
        (row,) = rec["result"]["questions"]
        d = row["decisions"]
        moves = [x for x in d if x["skill"] == "explore"]
        assert d[-1]["skill"] == "answer" and d[-1]["args"]["answer"] == row["answer"]
        assert len(moves) == row["ec"] and sum(not x["reached"] for x in moves) == row["upc"]
        assert sum(x["m"] for x in moves) * 100 == pytest.approx(row["pl_cm"], abs=1.0)
    assert any(x["args"].get("look_at") for x in second[0]["result"]["questions"][0]["decisions"])
    s = bench.summarise(second)
    assert s["model"] == "builtin" and s["results"]["single"]["n"] == 2
    assert s["results"]["single"]["acc"] == 1.0, [q for r in second for q in r["result"]["questions"]]
    assert "single-round" in bench.table(s) and "model: builtin" in bench.table(s)


@pytest.mark.parametrize("argv, expect", [
    (["bench", "eqa", "--scenes", "999"], "larger than the dataset"),
    (["bench", "eqa", "--mode", "twice"], "bad mode"),
    (["bench", "oracle-v1", "--scenes", "2"], "no option 'scenes'"),
    (["bench", "eqa", "--dataset", "/nonexistent/eqa.json"], "no dataset file"),
    (["ask", "what is the weather like"], "cannot understand"),
    (["ask", "Is there any teapot in the cafe?", "--scene", "scene_999"], "no scene 'scene_999'"),
])
def test_bad_input_exits_2_with_one_line(argv, expect, capsys, tmp_path):
    from meia.cli import main

    code = main(argv + (["--results", str(tmp_path / "r.jsonl")] if argv[0] == "bench" else []))
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and expect in err, err


def test_meia_ask_json(capsys):
    from meia.cli import main

    code = main(["ask", "What is the item on the same table as the alarm clock?", "--scene", "scene_000", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert out["answer"] == "sponge" and out["model"] == "builtin"
    assert out["ec"] >= 1 and out["upc"] == 0 and out["pl_cm"] > 50
    assert len(out["positions"]) == out["ec"] - out["upc"] + 1 and out["decisions"][-1]["kind"] == "answer"


def test_a_question_the_reasoner_cannot_read_is_scored_wrong_and_the_scene_goes_on(world0, data):
    """Multi-round: an unreadable question used to raise and end the whole scene (its later questions lost);
    now it is a wrong answer marked not understood, and ACC counts it while EC/UPC/PL cover the questions read."""
    _at_door(world0)
    q0, q1 = [q for q in data["questions"] if q["scene"] == data["scenes"][0]["id"]][:2]
    qs = [{**q0, "question": "Tell me a story about this place."}, {**q1, "question": "What's the weather like?"}]
    rows = eval_eqa.run_questions(world0, qs, mode="multi")
    assert [r["qid"] for r in rows] == [q0["id"], q1["id"]]
    assert all(not r["understood"] and not r["correct"] and "cannot understand" in r["error"] for r in rows)
    read = {**rows[0], "qid": "x", "understood": True, "correct": True, "error": None, "ec": 4, "upc": 1,
            "pl_cm": 300.0, "seconds": 10.0, "update_seconds": 2.0}
    m = eval_eqa.metrics(rows + [read])
    assert m["n"] == 3 and m["not_understood"] == 2 and m["acc"] == round(1 / 3, 4)
    assert (m["ec"], m["upc"], m["pl_cm"], m["seconds"]) == (4.0, 1.0, 300.0, 10.0)
