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
    p = meia("demo", "--out", str(tmp_path), "--rounds", "2", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["model"] == "builtin" and d["rounds"] == 2
    assert d["explore"]["key_objects_found"] == d["explore"]["key_objects_total"]
    for f in ("floor_plan.png", "floor_plan_labeled.png", "memory.json", "rounds.json", "transcript.jsonl",
              "report.md", "summary.json", "round_1_end_head_rgb.png"):
        assert (tmp_path / f).stat().st_size > 0, f
    rounds = json.loads((tmp_path / "rounds.json").read_text())
    # each round is graded on its written goals (not on what the robot understood), and ESR is their mean
    for r in rounds:
        assert r["goals"] and all("met" in g for g in r["goals"]) and r["understood"] is not None
        assert r["success"] == (all(g["met"] for g in r["goals"]) and r["error"] is None)
    assert d["esr"] == round(sum(r["success"] for r in rounds) / len(rounds), 3)
    first = rounds[0]  # a latte and the lights off at table 3
    assert first["success"] and first["plan"] and all(s["ok"] for s in first["steps"]), first
    assert "builtin" in (tmp_path / "report.md").read_text()
    bad = meia("demo", "--rounds", "0")
    assert bad.returncode == 2 and "--rounds" in bad.stderr
