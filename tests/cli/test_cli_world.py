"""The real ``meia`` command, run as a subprocess."""

import json
import subprocess
import sys

import pytest


def meia(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "meia", *args], capture_output=True, text=True, timeout=timeout)


def test_info_json_is_clean_and_complete():
    p = meia("info", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)  # nothing but JSON on stdout (no pybullet banner)
    assert d["categories"] >= 13 and 700 <= d["objects"] <= 900 and d["addable_categories"] >= 73
    assert len(d["tables"]) >= 10 and "coffee_machine" in d["stations"] and "ac_panel" in d["stations"]
    r = d["robot"]
    assert r["body_joints"] == 21 and r["hand_joints"] == 10
    assert r["cameras"] == {"head": ["rgb", "depth", "segmentation"], "chest": ["rgb", "depth"], "waist": ["rgb", "depth"]}


@pytest.mark.parametrize("args,needle", [
    (("info", "--seed", "-3"), "bad seed -3"),
    (("info", "--seed", "abc"), "--seed"),
    (("info", "--frobnicate"), "--frobnicate"),
    (("teleport",), "teleport"),
])
def test_bad_input_exits_2_with_one_line(args, needle):
    p = meia(*args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr


def test_demo_explores_and_serves_a_round_end_to_end(tmp_path):
    # seed 23: round 0 is one guest with a vague order (a clarifying question) and the curtains (a short round)
    p = meia("demo", "--out", str(tmp_path), "--rounds", "1", "--seed", "23", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["model"] == "builtin" and d["rounds"] == 1 and d["benchmark"] == "pipeline-v1"
    assert d["explore"]["key_objects_found"] == d["explore"]["key_objects_total"]
    rounds = json.loads((tmp_path / "rounds.json").read_text())
    for f in ("floor_plan.png", "floor_plan_labeled.png", "memory.json", "rounds.json", "transcript.jsonl",
              "report.md", "report.html", "summary.json", *rounds[0]["frames"]):
        assert (tmp_path / f).stat().st_size > 0, f
    # each round is graded on the scenario's goals (not on what the robot understood), and ESR is their mean
    for r in rounds:
        assert r["success"] == (r["seated_ok"] and r["needs_met"] == r["needs_total"] and not r["failures"])
        assert r["dialogue"][0]["speaker"] == "robot" and r["plans"] and r["trajectory"]
    assert d["esr"] == round(sum(r["success"] for r in rounds) / len(rounds), 3)
    assert rounds[0]["success"], rounds[0]["failures"]
    talk = [(t["speaker"], t["text"]) for t in rounds[0]["dialogue"]]
    k = talk.index((rounds[0]["group"][0], "Let me think... what is good here?"))  # the vague order
    assert talk[k + 1][0] == "robot" and talk[k + 1][1].endswith("?")  # one clarifying question
    assert talk[k + 2] == (rounds[0]["group"][0], "A coffee, please.")
    assert "builtin" in (tmp_path / "report.md").read_text()
    assert "<svg" in (tmp_path / "report.html").read_text()
    bad = meia("demo", "--rounds", "0")
    assert bad.returncode == 2 and "--rounds" in bad.stderr
