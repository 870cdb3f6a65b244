"""Every benchmark runner survives SIGKILL (issue 13): `meia bench ID` killed after its first finished episode
and run again gives the same final numbers as a run that was never interrupted, with no episode run twice.

Each benchmark runs with the smallest options that still have two episodes (for planning and the pipeline, two of
their cheapest); timing fields differ between runs and are left out of the comparison, everything else must be
equal. The uninterrupted run and the killed one start side by side, and the rerun starts as soon as the kill is
done, so the test costs about one uninterrupted run.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TIMING = ("seconds", "ms", "latency", "time", "update_share")

RUNNERS = {
    "planning-v1": ["--opt", "methods=meia", "--cases", "{plan}"],
    "injection-v1": ["--opt", "n=3"],
    "subtasks-v1": ["--trials", "2"],
    "pipeline-v1": ["--rounds", "2", "--opt", "first=5"],  # rounds 5 and 6 of seed 0: two short ones
    "eqa-v1": ["--dataset", "{eqa}", "--scenes", "1", "--mode", "single", "--opt", "max_steps=4"],
}


def _bench(bench_id, results, args):
    cmd = [sys.executable, "-m", "meia", "bench", bench_id, "--results", str(results), "--json", *args]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONHASHSEED": "0"}, start_new_session=True)


def _records(path):
    lines = [json.loads(x) for x in Path(path).read_text().splitlines() if x.strip()]
    return [r for r in lines if "id" in r]


def _untimed(x):
    if isinstance(x, dict):  # timings differ from run to run; so does the results file's name
        return {k: _untimed(v) for k, v in x.items() if not any(t in k for t in TIMING) and k != "results"}
    if isinstance(x, list):
        return [_untimed(v) for v in x]
    return x


def _tiny_eqa(tmp_path):
    """Two single-round questions of the first packaged scene, as a dataset file of its own."""
    from importlib import resources

    data = json.loads(resources.files("meia.data").joinpath("eqa-v1.json").read_text())
    scene = data["scenes"][0]
    qs = [q for q in data["questions"] if q["scene"] == scene["id"] and q["type"] == "existence"][:2]
    path = tmp_path / "eqa-tiny.json"
    path.write_text(json.dumps({**data, "scenes": [scene], "questions": qs}))
    return path


def _tiny_planning(tmp_path):
    """Two short cases of planning-v1 (p-s10: a coffee; p-s14: a coffee and the lights), as a cases file."""
    from importlib import resources

    lines = resources.files("meia.data").joinpath("cases/planning-v1.jsonl").read_text().splitlines()
    keep = [x for x in lines if x.strip() and json.loads(x)["id"] in ("p-s10", "p-s14")]
    assert len(keep) == 2
    path = tmp_path / "planning-tiny.jsonl"
    path.write_text("\n".join(keep) + "\n")
    return path


@pytest.mark.parametrize("bench_id", list(RUNNERS))
def test_sigkill_then_rerun_gives_the_uninterrupted_numbers(bench_id, tmp_path):
    files = {"{eqa}": _tiny_eqa, "{plan}": _tiny_planning}
    args = [str(files[a](tmp_path)) if a in files else a for a in RUNNERS[bench_id]]
    clean = _bench(bench_id, tmp_path / "clean.jsonl", args)  # the two runs side by side: one core each
    path = tmp_path / "killed.jsonl"
    proc = _bench(bench_id, path, args)
    deadline = time.monotonic() + 1200
    while time.monotonic() < deadline and proc.poll() is None:
        if path.exists() and len(_records(path)) >= 1:
            break
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(30)
    before = _records(path)
    again = _bench(bench_id, path, args)  # beside the uninterrupted run, which goes on
    out, err = clean.communicate(timeout=1200)
    assert clean.returncode == 0, err[-2000:]
    reference = json.loads(out)
    n = len(_records(tmp_path / "clean.jsonl"))
    assert 1 <= len(before) < n

    out, err = again.communicate(timeout=1200)
    assert again.returncode == 0, err[-2000:]
    after = _records(path)
    assert [r["id"] for r in after] == sorted({r["id"] for r in after}, key=[r["id"] for r in after].index)  # once each
    assert sorted(r["id"] for r in after) == sorted(r["id"] for r in _records(tmp_path / "clean.jsonl"))
    assert after[: len(before)] == before  # what was written before the kill is kept as it was
    assert _untimed(json.loads(out)) == _untimed(reference)
