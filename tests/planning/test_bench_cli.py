"""meia bench planning: the alias, bad input (exit 2, one line, nothing run), the summary shape."""

import json

import pytest

from meia.cli import main
from meia.eval import registry
from meia.eval.planning import interleave, planning_episodes, planning_summary, table


def test_planning_is_an_alias_of_planning_v1():
    assert registry.get("planning").id == "planning-v1"
    assert registry.get("planning-v1").sizing == ("n", "methods")  # more methods or cases extend a results file


def test_episodes_alternate_kinds_and_cover_each_method():
    eps = planning_episodes(methods="meia,language-planner-retrieval", n=4)
    assert [e["id"] for e in eps] == ["meia/p-s01", "language-planner-retrieval/p-s01", "meia/p-l01",
                                      "language-planner-retrieval/p-l01", "meia/p-s02",
                                      "language-planner-retrieval/p-s02", "meia/p-l02",
                                      "language-planner-retrieval/p-l02"]
    assert [r["kind"] for r in interleave([{"kind": "short"}] * 2 + [{"kind": "long"}])] == ["short", "long", "short"]


@pytest.mark.parametrize("args, message", [
    (["--methods", "gpt-9"], "unknown method 'gpt-9'"),
    (["--methods", "robot-prompt"], "needs a chat model"),
    (["--methods", "language-planner"], "needs a chat model"),
    (["--cases", "/nonexistent/cases.jsonl"], "no such file"),
    (["--base-url", "http://127.0.0.1:9/v1"], "--base-url is for openai"),
])
def test_bad_input_exits_2_before_anything_runs(tmp_path, capsys, args, message):
    results = tmp_path / "r.jsonl"
    assert main(["bench", "planning", "--results", str(results), "--json", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not results.exists()


def test_summary_shape_and_table():
    rec = {"method": "meia", "id": "p-s01", "kind": "short", "cases": "planning-v1", "model": "builtin",
           "success": True, "goals_met": 2, "goals_total": 2, "ssl": 1.0, "errors": [], "tokens": 0}
    out = planning_summary([{"id": "meia/p-s01", "result": rec},
                            {"id": "meia/p-l01", "result": None, "error": "RuntimeError: boom"}])
    assert set(out) == {"benchmark", "cases", "model", "methods", "faults", "per_case"}
    assert out["faults"] == {"fired": {}, "failures": [], "lost": []}  # no --faults: nothing fired, nothing lost
    assert out["benchmark"] == "planning-v1" and out["cases"] == "planning-v1" and out["model"] == "builtin"
    assert set(out["methods"]["meia"]) == {"short", "long", "all", "errors", "model"}
    assert out["methods"]["meia"]["model"] == "builtin"
    assert set(out["methods"]["meia"]["short"]) == {"esr_a", "esr_b", "ssl", "n"}
    assert out["per_case"][1]["internal_error"] == "RuntimeError: boom"
    text = table(out)
    assert "| meia (builtin) | 100.0 | 100.0 | 100.0 | 1 |" in text and "paper: MEIA (GPT-4) | 95.0 | 97.5 | 97.0" in text
    json.dumps(out)
    lp = dict(rec, method="language-planner-retrieval", model=None)
    only = planning_summary([{"id": "language-planner-retrieval/p-s01", "result": lp}])
    assert only["model"].startswith("none") and only["methods"]["language-planner-retrieval"]["model"].startswith("none")


def test_bar_plot_is_a_png(tmp_path):
    from meia.eval.planning import plot, summarise

    rec = {"method": "meia", "id": "a", "kind": "long", "success": False, "goals_met": 1, "goals_total": 2,
           "ssl": 0.3, "errors": ["goal_not_met"]}
    path = plot(summarise([{"id": "meia/a", "result": rec}]), tmp_path / "p.png")
    assert open(path, "rb").read(8) == b"\x89PNG\r\n\x1a\n"


def test_fault_report_names_each_failure_with_its_faults_and_counts_lost_requests():
    from meia.eval.planning import fault_report

    rows = [{"method": "meia", "id": "a", "success": True, "faults": [{"kind": "slip"}]},
            {"method": "meia", "id": "b", "success": False, "error": "no coffee seen", "faults": [{"kind": "stock"}]},
            {"method": "meia", "id": "c", "success": False, "steps": [{"ok": False, "reason": "cannot see table_3"}]},
            {"method": "meia", "id": "d", "success": False, "goals_checked": [{"predicate": "served", "met": False}]},
            {"method": "meia", "id": "e", "success": False}]
    rep = fault_report(rows)
    assert rep["fired"] == {"slip": 1, "stock": 1}
    assert rep["failures"][0] == "meia/b: no coffee seen [faults: stock]"
    assert rep["failures"][1] == "meia/c: cannot see table_3" and "served" in rep["failures"][2]
    assert rep["lost"] == ["meia/e"]
