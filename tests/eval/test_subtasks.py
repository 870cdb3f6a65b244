"""subtasks-v1: the trials (seeded, interleaved, feasible), a short run in physics with the built-in reasoner, the
summary in the issue's layout, the LLM path on the local chat server (AC button, seat choice), bad input."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from chat_server import llm, llm_server, secret  # noqa: F401 - fixtures
from meia.errors import BadInput
from meia.eval import registry, subtasks


def test_episodes_are_seeded_interleaved_and_extend_with_more_trials():
    a, b = subtasks.episodes(trials=3), subtasks.episodes(trials=5)
    assert [e["id"] for e in a] == ["vqa-0000", "spatial-0000", "vqa-0001", "spatial-0001", "vqa-0002", "spatial-0002"]
    assert b[:6] == a and subtasks.episodes(trials=3) == a
    assert subtasks.episodes(trials=3, seed=1) != a
    json.dumps(b)  # JSON-able, for the results file


def test_spatial_trials_are_feasible_and_worded_with_train_phrasings():
    from meia.data.guests import load_profiles
    from meia.sim import guests as G
    from meia.sim.world import CafeWorld

    profiles = load_profiles()
    with CafeWorld(0) as w:
        feats, seats = G.table_features(w), {t: s.seats for t, s in w.tables.items()}
    eps = [e for e in subtasks.episodes(trials=40) if e["task"] == "spatial"]
    assert {e["size"] for e in eps} == set(range(1, 7)) and {e["wish"] for e in eps} == {None, "window", "quiet", "bar"}
    for e in eps:
        assert 1 <= len(e["occupied"]) <= 6 and all(1 <= n <= seats[t] for t, n in e["occupied"].items())
        ok = [t for t in seats if t not in e["occupied"] and seats[t] >= e["size"] and (e["wish"] is None or e["wish"] in feats[t])]
        assert ok and ok == e["suitable"]
        if e["wish"]:
            assert e["wish_text"] in profiles.wishes[e["wish"]].of("train")
            assert e["wish_text"] not in profiles.wishes[e["wish"]].of("heldout")


@pytest.mark.parametrize("opts", [{"trials": 0}, {"trials": "x"}, {"seed": -1}, {"model": ""},
                                  {"base_url": "http://127.0.0.1:1/v1"}])
def test_bad_options(opts):
    with pytest.raises(BadInput):
        registry.get("subtasks").build(**opts)


def test_a_short_run_with_the_builtin_reasoner(tmp_path, memory_dir):
    bench = registry.get("subtasks")
    assert bench.id == "subtasks-v1"
    records, summary = bench.run(tmp_path / "r.jsonl", trials=2, memory_dir=str(memory_dir))
    assert list(summary) == ["benchmark", "model", "vqa", "spatial"] and summary["model"] == "builtin"
    for task in ("vqa", "spatial"):
        assert list(summary[task]) == ["success_rate", "n", "failures"] and summary[task]["n"] == 2
        assert summary[task]["success_rate"] == 1.0, summary[task]["failures"]
    spatial = [r["result"] for r in records if r["id"].startswith("spatial")]
    assert all(r["table"] in r["suitable"] and r["views"] >= 18 for r in spatial)
    text = bench.table(summary)
    assert "GPT4-V (paper) | 98% | 94%" in text and "MEIA, builtin (ours) | 100% (n=2) | 100% (n=2)" in text
    assert subtasks.seconds_per_trial(records)["spatial"] > 0


def test_the_llm_path_for_the_ac_button_and_a_failure_is_named(llm_server):
    ep = next(e for e in subtasks.episodes(trials=4) if e["id"] == "vqa-0001")
    config = {"model": "openai:test-model", "base_url": llm_server.url, "world_seed": 0}
    from meia.agent.ac_panel import decide

    right, _ = decide(ep["wish"], {"power": ep["panel"]["power"], "temperature": ep["panel"]["temperature"]})
    wrong = ["ac_button_mode"]
    llm_server.push(llm_server.reply({"thoughts": "read", "display": None, "press": right}),
                    llm_server.reply({"thoughts": "read", "display": None, "press": wrong}))
    good, bad = subtasks.vqa_trial(ep, config), subtasks.vqa_trial(ep, config)
    assert good["success"] and good["model"] == "openai:test-model" and good["press"] == right
    assert not bad["success"] and bad["press"] == wrong
    parts = llm_server.requests[0]["body"]["messages"][-1]["content"]
    assert parts[1]["type"] == "image_url"  # the head camera's picture of the panel
    s = subtasks.summary([{"id": ep["id"], "result": good}, {"id": "vqa-0009", "result": bad}])
    assert s["vqa"]["success_rate"] == 0.5 and "pressed ['ac_button_mode'] expected" in s["vqa"]["failures"][0]


def test_the_llm_path_for_the_seat_a_made_up_table_is_repaired(llm_server, memory_dir):
    ep = next(e for e in subtasks.episodes(trials=3) if e["task"] == "spatial")
    llm_server.push(llm_server.reply({"thoughts": "t", "table": "table_42", "reason": "r"}),
                    *[llm_server.reply({"thoughts": "t", "table": ep["suitable"][0], "reason": "Follow me."})] * 4)
    config = {"model": "openai:test-model", "base_url": llm_server.url, "world_seed": 0, "memory_dir": str(memory_dir)}
    res = subtasks.spatial_trial(ep, config)
    assert res["success"] and res["table"] == ep["suitable"][0] and res["model"] == "openai:test-model"
    assert "table_42" in res["choices"][-1]["problems"][0]
    assert llm_server.requests[0]["body"]["messages"][-1]["content"][1]["type"] == "image_url"


@pytest.mark.parametrize("args, says", [(["--trials", "abc"], "trials"), (["--trials", "0"], "trials"),
                                        (["--opt", "trials=-2"], "trials"), (["--model", "openai:gpt-x"], "OPENAI_API_KEY")])
def test_cli_bad_input_exits_2_with_one_line(args, says, tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "OPENAI_API_KEY"}
    p = subprocess.run([sys.executable, "-m", "meia", "bench", "subtasks", *args, "--results", str(tmp_path / "r.jsonl")],
                       capture_output=True, text=True, timeout=120, env=env)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert p.stdout == "" and len(p.stderr.strip().splitlines()) == 1 and says in p.stderr
    assert not (tmp_path / "r.jsonl").exists()
