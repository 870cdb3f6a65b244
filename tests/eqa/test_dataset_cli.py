"""``meia dataset eqa`` as a user runs it."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def meia(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "meia", *args], capture_output=True, text=True, timeout=timeout)


def test_dataset_eqa_writes_checks_and_prints_json(tmp_path):
    out = tmp_path / "eqa.json"
    p = meia("dataset", "eqa", "--out", str(out), "--scenes", "2", "--seed", "5", "--json")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)  # nothing but JSON on stdout
    assert r["scenes"] == 2 and r["questions"] == 30 and r["checks_ok"] and r["problems"] == []
    assert set(r["balance"]) == {"same_table", "closer", "exists", "affordance"}
    assert r["visibility"]["objects"] == 20 and r["visibility"]["visible"] == 20
    data = json.loads(out.read_text())
    assert [s["seed"] for s in data["scenes"]] == [5000, 5001]
    assert set(data["visibility"]["scenes"]) == {"scene_000", "scene_001"}


def test_dataset_eqa_without_rendering_matches_the_package_prefix(tmp_path):
    from meia.eqa.dataset import packaged_path

    out = tmp_path / "e.json"
    p = meia("dataset", "eqa", "--out", str(out), "--scenes", "3", "--no-visibility")
    assert p.returncode == 0, p.stderr
    assert "wrote" in p.stdout and "3 scenes, 45 questions" in p.stdout
    mine = json.loads(out.read_text())
    packaged = json.loads(packaged_path().read_text())
    assert mine["scenes"] == packaged["scenes"][:3] and mine["questions"] == packaged["questions"][:45]


@pytest.mark.parametrize("args,needle", [
    (("--out", "x.json", "--scenes", "0"), "bad number of scenes 0"),
    (("--out", "x.json", "--scenes", "many"), "--scenes"),
    (("--out", "x.json", "--seed", "-2"), "bad dataset seed -2"),
    (("--scenes", "3"), "--out"),
    (("--out", "x.json", "--frobnicate"), "--frobnicate"),
])
def test_bad_flags_exit_2_with_one_line(tmp_path, args, needle):
    p = subprocess.run([sys.executable, "-m", "meia", "dataset", "eqa", *args], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr
    assert not (tmp_path / "x.json").exists()


def test_out_is_a_directory(tmp_path):
    p = meia("dataset", "eqa", "--out", str(tmp_path), "--scenes", "1", "--no-visibility")
    assert p.returncode == 2 and "is a directory" in p.stderr
