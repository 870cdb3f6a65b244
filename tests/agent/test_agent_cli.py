"""``meia run``: one instruction or a file of cases with the builtin reasoner; bad input exits 2."""

from __future__ import annotations

import json
import subprocess
import sys
from importlib import resources

import pytest

from meia.cli import main


def packaged_cases() -> list[dict]:
    text = resources.files("meia").joinpath("data", "cases", "instructions.jsonl").read_text(encoding="utf-8")
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def test_run_cases_with_the_builtin_reasoner(saved_memory, tmp_path):
    cases = packaged_cases()
    by_id = {c["id"]: c for c in cases}
    long_case = by_id["l-015"]  # towel, mop, a latte and the lights: four sub-tasks
    picked = [by_id["s-001"], by_id["s-002"], long_case]
    lines = [json.dumps(c) for c in picked[:2]] + ["{not json", json.dumps({**picked[0], "id": "x-1", "colour": "red"}),
                                                   json.dumps(picked[2])]
    path = tmp_path / "cases.jsonl"
    path.write_text("\n".join(lines) + "\n")
    p = subprocess.run([sys.executable, "-m", "meia", "run", "--cases", str(path), "--memory", str(saved_memory),
                        "--json", "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)  # nothing but JSON on stdout
    assert data["model"] == "builtin" and "gpt" not in p.stdout.lower()
    rows = {c["id"]: c for c in data["cases"]}
    assert set(rows) == {"s-001", "s-002", long_case["id"], "line-3", "x-1"}
    for case in picked:
        row = rows[case["id"]]
        assert row["success"] and row["error"] is None, row
        assert row["goals_met"] == row["goals_total"] == len(case["goals"]) and row["plan"]
    assert "not valid JSON" in rows["line-3"]["error"] and not rows["line-3"]["success"]
    assert "colour" in rows["x-1"]["error"]
    assert data["cases_run"] == 3 and data["cases_invalid"] == 2
    assert data["esr_a"] == 1.0 and data["esr_b"] == 1.0
    transcript = [json.loads(line) for line in (tmp_path / "out" / "transcript.jsonl").read_text().splitlines()]
    # s-002 asks for a cooler room: the AC-panel guidance is asked of the same model, from the panel image
    assert {e["role"] for e in transcript} == {"summary", "plan", "ac_panel"} and {e["model"] for e in transcript} == {"builtin"}


def test_run_one_instruction_prints_plan_steps_and_goals(saved_memory, tmp_path, capsys):
    out = tmp_path / "one"
    code = main(["run", "Could I get a latte here? And it's way too bright.", "--table", "table_3",
                 "--memory", str(saved_memory), "--out", str(out)])
    stdout, stderr = capsys.readouterr()
    assert code == 0, stderr
    assert "model: builtin" in stdout and "move_to(target=coffee_machine)" in stdout
    assert "goals the robot sees met: 2/2 (done" in stdout
    assert "understood goals met in the simulator: 2/2" in stdout
    result = json.loads((out / "result.json").read_text())
    assert result["believed_success"] and result["model"] == "builtin"
    assert result["goals"] == [{"predicate": "served", "item": "coffee", "target": "table_3"},
                               {"predicate": "lights", "state": "off"}]
    roles = [json.loads(line)["role"] for line in (out / "transcript.jsonl").read_text().splitlines()]
    assert roles == ["summary", "plan"]


def test_run_reports_an_unknown_object_instead_of_guessing(saved_memory, tmp_path, capsys):
    import shutil

    data = json.loads((saved_memory / "memory.json").read_text())
    data["language"]["objects"] = [o for o in data["language"]["objects"] if o["name"] != "kettle"]
    folder = tmp_path / "no-kettle"
    folder.mkdir()
    (folder / "memory.json").write_text(json.dumps(data))
    shutil.copy(saved_memory / "image_memory.npz", folder / "image_memory.npz")
    code = main(["run", "A glass of water for me, please.", "--table", "table_2", "--memory", str(folder), "--json"])
    stdout, stderr = capsys.readouterr()
    assert code == 0, stderr
    result = json.loads(stdout)
    assert not result["believed_success"] and result["steps"] == []
    assert result["goals"] == [{"predicate": "served", "item": "water", "target": "table_2"}]
    assert "kettle" in result["error"] and "not in memory" in result["error"]


@pytest.mark.parametrize("args,needle", [
    (["run"], "give an INSTRUCTION"),
    (["run", "   "], "instruction is empty"),
    (["run", "a coffee", "--model", "gpt5"], "unknown model backend 'gpt5'"),
    (["run", "a coffee", "--model", "builtin", "--base-url", "http://127.0.0.1:9/v1"], "--base-url is for openai"),
    (["run", "--cases", "/nonexistent/cases.jsonl"], "cannot read cases file"),
    (["run", "a coffee", "--cases", "x.jsonl"], "not both"),
    (["run", "--cases", "x.jsonl", "--limit", "0"], "--limit"),
])
def test_bad_input_exits_2_with_one_line(args, needle, capsys):
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("error: ") and needle in err, err


def test_unknown_table_exits_2(saved_memory, capsys):
    assert main(["run", "a coffee here", "--table", "table_99", "--memory", str(saved_memory)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "table_99" in err


def test_openai_model_without_a_key_exits_2(monkeypatch, capsys):
    monkeypatch.delenv("MEIA_NO_SUCH_KEY", raising=False)
    assert main(["run", "a coffee", "--model", "openai:gpt-4o", "--api-key-env", "MEIA_NO_SUCH_KEY"]) == 2
    assert "MEIA_NO_SUCH_KEY is not set" in capsys.readouterr().err
