"""`meia.common.inputs` in-process: the checked read, depth, plan model, output checks and whole-file writes."""

from __future__ import annotations

import json
import os

import pytest

from meia.common import inputs
from meia.errors import BadInput


def test_depth_is_counted_without_recursion_and_ignores_brackets_in_strings():
    assert inputs.check_depth('{"a": [1, {"b": "[[[[["}]}', "x") == 3
    with pytest.raises(BadInput, match="nested too deeply"):
        inputs.check_depth("[" * 100_000 + "]" * 100_000, "x")
    assert inputs.check_depth("[" * 64 + "]" * 64, "x") == 64


def test_read_text_checks_kind_size_and_encoding(tmp_path):
    f = tmp_path / "a.json"
    f.write_bytes(b'{"x": "caf\xc3\xa9"}')
    assert inputs.read_text(f, "plan file") == '{"x": "café"}'
    f.write_bytes(b"\xef\xbb\xbf{}")  # a UTF-8 byte-order mark is dropped
    assert inputs.read_text(f, "plan file") == "{}"
    f.write_bytes(b'{"x": "caf\xe9"}')
    with pytest.raises(BadInput, match=r"not UTF-8 text \(byte 0xe9 at offset 10, line 1\)"):
        inputs.read_text(f, "plan file")
    f.write_bytes(b" " * 101)
    with pytest.raises(BadInput, match="too large"):
        inputs.read_text(f, "plan file", max_bytes=100)
    with pytest.raises(BadInput, match="folder"):
        inputs.read_text(tmp_path, "plan file")
    with pytest.raises(BadInput, match="not a regular file"):
        inputs.read_text("/dev/zero", "plan file")


def test_parse_json_refuses_nan_and_names_the_place():
    with pytest.raises(BadInput, match="NaN is not a JSON number"):
        inputs.parse_json('{"a": NaN}', "plan")
    with pytest.raises(BadInput, match="line 2 column 1"):
        inputs.parse_json('{"a":\n', "plan")


def test_the_plan_model_takes_setup_context_and_goals_as_cases_have_them(tmp_path):
    f = tmp_path / "plan.json"
    f.write_text(json.dumps({"setup": {"dirty_tables": ["table_2"]}, "context": {"guest_table": "table_2"},
                             "steps": [{"skill": "no_such_skill"}],
                             "goals": [{"predicate": "table_clean", "target": "table_2"}]}))
    plan = inputs.load_plan(f)
    # an unknown skill is the validator's judgement (reported), not bad input
    assert plan == {"setup": {"dirty_tables": ["table_2"]}, "context": {"guest_table": "table_2"},
                    "steps": [{"skill": "no_such_skill"}], "goals": [{"predicate": "table_clean", "target": "table_2"}]}
    f.write_text(json.dumps({"steps": []}))
    assert inputs.load_plan(f) == {"setup": {}, "context": {}, "steps": [], "goals": []}
    for bad, needle in (({"setup": [1, 2], "steps": []}, "setup must be an object"),
                        ({"context": {"guest_table": 3}, "steps": []}, "context.guest_table must be a string"),
                        ({"steps": [], "goals": {"predicate": "lights"}}, "goals must be a list")):
        f.write_text(json.dumps(bad))
        with pytest.raises(BadInput, match=needle):
            inputs.load_plan(f)


def test_output_checks_create_nothing(tmp_path):
    target = tmp_path / "new" / "deeper"
    assert inputs.check_out_dir(target) == target
    assert not (tmp_path / "new").exists() and list(tmp_path.iterdir()) == []
    (tmp_path / "file").write_text("x")
    with pytest.raises(BadInput, match="not a folder"):
        inputs.check_out_dir(tmp_path / "file")
    with pytest.raises(BadInput, match="cannot be created"):
        inputs.check_out_dir(tmp_path / "file" / "sub")
    with pytest.raises(BadInput, match="is a folder"):
        inputs.check_out_file(tmp_path)
    with pytest.raises(BadInput, match="cannot write"):
        inputs.check_out_file("/proc/meia/results.jsonl")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_atomic_write_replaces_whole_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    f = tmp_path / "result.json"
    inputs.atomic_write_text(f, "first\n")
    assert f.read_text() == "first\n" and oct(f.stat().st_mode & 0o777) == oct(0o666 & ~inputs._umask())

    def broken(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", broken)
    with pytest.raises(OSError, match="disk full"):
        inputs.atomic_write_text(f, "second, never whole\n")
    assert f.read_text() == "first\n" and [p.name for p in tmp_path.iterdir()] == ["result.json"]


def test_argv_text_and_seconds():
    inputs.check_argv(["run", "un café"])
    with pytest.raises(BadInput, match=r"argument 2 is not UTF-8 text \(byte 0xe9"):
        inputs.check_argv(["run", os.fsdecode(b"un caf\xe9")])
    for bad in (float("nan"), float("inf"), -1.0, 0.0):
        with pytest.raises(BadInput, match="--timeout"):
            inputs.check_seconds(bad, "--timeout")
    assert inputs.check_seconds(2, "--timeout") == 2.0
