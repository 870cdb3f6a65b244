"""The CLI contract (docs/cli_contract.md), walked as a user would: every command run as a subprocess.

A catalogue of bad input (files, flags, names, encodings, sizes, output places) must end in exit code 2
with exactly one line on stderr, no traceback, nothing on stdout, and earlier result files given as
``--out``/``--results`` untouched. A model that cannot be reached, refuses the key or times out is exit
code 1 with one line and the failure in ``result.json``, never the API key. SIGINT/SIGTERM during
``meia bench`` and ``meia run --cases`` end in 130/143 with every finished episode kept, whole.

The catalogue's processes run four at a time (with the one exploration the later tests need) (each is ~0.6 s of interpreter start-up: the commands check
their arguments before importing the simulator, the models or torch).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from chat_server import ChatServer, fail, ok

KEY = "sk-meia-CLI-CONTRACT-5e4d3c2b1a"
KEY_ENV = "MEIA_CLI_TEST_KEY"


def env() -> dict:
    e = {k: v for k, v in os.environ.items() if k not in ("MEIA_DEBUG", "OPENAI_BASE_URL")}
    e.update({KEY_ENV: KEY, "OPENAI_API_KEY": KEY, "PYTHONIOENCODING": "utf-8"})
    return e


def meia(*args, timeout: float = 120, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "meia", *args], capture_output=True, timeout=timeout, env=env(),
                          cwd=cwd)


def snapshot(path: Path) -> dict:
    """Names, bytes and modification times of the files under `path` (or of the file itself)."""
    if path.is_file():
        return {path.name: (path.read_bytes(), path.stat().st_mtime_ns)}
    return {str(p.relative_to(path)): (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(path.rglob("*"))
            if p.is_file()}


def one_line(p: subprocess.CompletedProcess) -> str:
    err = p.stderr.decode("utf-8", "replace")
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].strip(), err
    return lines[0]


# ---------------------------------------------------------------------------------------------- the catalogue
@dataclass
class Kind:
    name: str
    args: tuple
    needle: str
    keep: tuple = ()  # earlier result files/folders (relative to the work folder) that must stay untouched


def _case(**over) -> dict:
    case = {"id": "x-1", "kind": "short", "instruction": "Could I get a latte here?",
            "context": {"guest_table": "table_3"},
            "goals": [{"predicate": "served", "item": "coffee", "target": "table_3"}]}
    case.update(over)
    return case


def build_inputs(w: Path) -> None:
    """The bad and the earlier files the catalogue names (all relative to the work folder `w`)."""
    (w / "folder").mkdir()
    (w / "afile").write_text("not a folder\n")
    (w / "plan_bad.json").write_text('{"steps": [')
    (w / "plan_latin1.json").write_bytes('{"steps": [], "context": {"guest_table": "café"}}'.encode("latin-1"))
    (w / "plan_empty.json").write_text("   \n")
    (w / "plan_deep.json").write_text("[" * 100_000 + "]" * 100_000)
    (w / "plan_huge.json").write_text('{"steps": [' + ",".join(['{"skill": "say"}'] * 300_000) + "]}")
    (w / "plan_nan.json").write_text('{"steps": [], "goals": [NaN]}')
    plans = {
        "array": [1, 2],
        "setup_list": {"setup": [1, 2], "steps": []},
        "context_str": {"context": "table_3", "steps": []},
        "context_table": {"context": {"guest_table": "table_99"}, "steps": []},
        "context_key": {"context": {"table": "table_3"}, "steps": []},
        "unknown_key": {"steps": [], "colour": "red"},
        "no_steps": {"goals": []},
        "ok": {"steps": []},
        "steps_obj": {"steps": {"skill": "say"}},
        "step_int": {"steps": [5]},
        "goal_bad": {"steps": [], "goals": [{"predicate": "teleported"}]},
        "setup_table": {"setup": {"dirty_tables": ["table_99"]}, "steps": []},
        "setup_ac": {"setup": {"ac": {"power": "on", "temperature": 99}}, "steps": []},
    }
    for name, data in plans.items():
        (w / f"plan_{name}.json").write_text(json.dumps(data))
    (w / "cases_none_valid.jsonl").write_text("{not json\n" + json.dumps(_case(colour="red")) + "\n")
    (w / "cases_latin1.jsonl").write_bytes((json.dumps(_case(instruction="un café"), ensure_ascii=False) + "\n").encode("latin-1"))
    (w / "cases_deep.jsonl").write_text(json.dumps(_case()) + "\n" + "[" * 50_000 + "]" * 50_000 + "\n")
    (w / "mem_corrupt").mkdir()
    (w / "mem_corrupt" / "memory.json").write_text('{"format": ')
    # earlier results: a run folder and a non-meia JSON Lines file
    (w / "earlier").mkdir()
    (w / "earlier" / "result.json").write_text('{"earlier": true}\n')
    (w / "earlier" / "transcript.jsonl").write_text('{"seq": 1, "earlier": true}\n')
    (w / "foreign.jsonl").write_text('{"some": "other tool"}\n')


LONG = "Could I get a latte, please? " * 200
CATALOGUE = [
    # --- input files: the plan of `meia exec`
    Kind("plan-missing", ("exec", "--plan", "nope.json"), "no such file"),
    Kind("plan-special-file", ("exec", "--plan", "/dev/zero"), "not a regular file"),
    Kind("plan-not-utf8", ("exec", "--plan", "plan_latin1.json"), "not UTF-8"),
    Kind("plan-not-json", ("exec", "--plan", "plan_bad.json"), "not valid JSON"),
    Kind("plan-nested-100000-deep", ("exec", "--plan", "plan_deep.json"), "nested too deeply"),
    Kind("plan-too-large", ("exec", "--plan", "plan_huge.json"), "too large"),
    Kind("plan-nan", ("exec", "--plan", "plan_nan.json"), "NaN"),
    Kind("plan-setup-list", ("exec", "--plan", "plan_setup_list.json"), "setup must be an object"),
    Kind("plan-context-not-object", ("exec", "--plan", "plan_context_str.json"), "context must be an object"),
    Kind("plan-context-unknown-table", ("exec", "--plan", "plan_context_table.json"), "table_99"),
    Kind("plan-step-not-object", ("exec", "--plan", "plan_step_int.json"), "steps[0] must be an object"),
    Kind("plan-goal-unknown-predicate", ("exec", "--plan", "plan_goal_bad.json"), "teleported"),
    Kind("plan-setup-unknown-table", ("exec", "--plan", "plan_setup_table.json"), "table_99"),
    # --- input files: cases and memory
    Kind("cases-missing", ("run", "--cases", "nope.jsonl", "--out", "earlier"), "cannot read cases file",
         keep=("earlier",)),
    Kind("cases-no-valid-line", ("run", "--cases", "cases_none_valid.jsonl", "--out", "earlier"),
         "no line of cases file", keep=("earlier",)),
    Kind("cases-not-utf8", ("run", "--cases", "cases_latin1.jsonl"), "not UTF-8"),
    Kind("cases-line-nested-deep", ("run", "--cases", "cases_deep.jsonl"), "nested too deeply"),
    Kind("memory-missing", ("run", "a coffee", "--memory", "nomem", "--out", "earlier"), "does not exist",
         keep=("earlier",)),
    Kind("memory-corrupt", ("exec", "--plan", "plan_ok.json", "--memory", "mem_corrupt"), "not valid JSON"),
    # --- results files and output places, checked before any work
    Kind("results-is-a-folder", ("bench", "oracle-v1", "--results", "folder"), "is a folder"),
    Kind("results-foreign-file", ("bench", "oracle-v1", "--results", "foreign.jsonl"), "not a meia results file",
         keep=("foreign.jsonl",)),
    Kind("results-other-config", ("bench", "oracle-v1", "--opt", "seed=5", "--results", "earlier.jsonl"),
         "another config", keep=("earlier.jsonl",)),
    Kind("results-other-benchmark", ("bench", "cases-v1", "--opt", "n=1", "--results", "earlier.jsonl"),
         "another benchmark", keep=("earlier.jsonl",)),
    Kind("results-under-proc", ("bench", "oracle-v1", "--results", "/proc/meia/results.jsonl"), "cannot write"),
    Kind("run-out-is-a-file", ("run", "a coffee", "--out", "afile"), "not a folder", keep=("afile",)),
    Kind("explore-out-is-a-file", ("explore", "--out", "afile"), "not a folder", keep=("afile",)),
    Kind("explore-out-under-proc", ("explore", "--out", "/proc/meia/explore"), "cannot write"),
    Kind("run-out-read-only", ("run", "a coffee", "--out", "/sys/meia-out"), "cannot write"),
    Kind("dataset-out-under-proc", ("dataset", "eqa", "--out", "/proc/meia/eqa.json", "--scenes", "1"),
         "cannot write"),
    # --- flags
    Kind("timeout-nan", ("run", "a coffee", "--timeout", "nan", "--out", "earlier"), "--timeout", keep=("earlier",)),
    Kind("timeout-inf", ("run", "a coffee", "--timeout", "inf"), "--timeout"),
    Kind("base-url-not-a-url", ("run", "a coffee", "--model", "openai:m", "--base-url", "not a url"), "base_url"),
    Kind("retries-negative", ("run", "a coffee", "--retries", "-1"), "--retries"),
    Kind("workers-zero", ("bench", "oracle-v1", "--workers", "0"), "--workers"),
    Kind("opt-unknown-key", ("bench", "oracle-v1", "--opt", "colour=red"), "no option 'colour'"),
    Kind("opt-given-twice", ("bench", "oracle-v1", "--opt", "n=1", "--opt", "n=2"), "twice"),
    Kind("seed-too-large", ("exec", "--plan", "plan_no_steps.json", "--seed", str(2**32)), "bad seed"),
    Kind("max-viewpoints-negative", ("explore", "--max-viewpoints", "-1"), "--max-viewpoints"),
    # --- names
    Kind("unknown-command", ("teleport",), "teleport"),
    Kind("unknown-benchmark", ("bench", "planning-v9"), "unknown benchmark"),
    Kind("unknown-model-backend", ("run", "a coffee", "--model", "gpt-4o"), "unknown model backend"),
    Kind("model-without-name", ("run", "a coffee", "--model", "openai:"), "needs a model name"),
    Kind("model-key-not-set", ("run", "a coffee", "--model", "openai:gpt-4o", "--api-key-env", "MEIA_NO_SUCH_KEY"),
         "MEIA_NO_SUCH_KEY is not set"),
    Kind("unknown-table", ("run", "a coffee here", "--table", "table_99", "--out", "earlier"), "table_99",
         keep=("earlier",)),
    # --- encodings and sizes of what is typed
    Kind("instruction-not-utf8", ("run", os.fsdecode(b"un caf\xe9"), "--out", "earlier"), "not UTF-8",
         keep=("earlier",)),
    Kind("path-not-utf8", ("exec", "--plan", os.fsdecode(b"plan\xff.json")), "not UTF-8"),
    Kind("instruction-too-long", ("run", LONG), "too long"),
]


@pytest.fixture(scope="module")
def catalogue(tmp_path_factory):
    """Every kind run once (four processes at a time): {name: (process, untouched?, seconds)}."""
    w = tmp_path_factory.mktemp("catalogue")
    build_inputs(w)
    earlier = meia("bench", "oracle-v1", "--opt", "n=3", "--results", "earlier.jsonl", "--json", cwd=w)
    assert earlier.returncode == 0, earlier.stderr
    before = {k.name: {p: snapshot(w / p) for p in k.keep} for k in CATALOGUE}

    def one(kind: Kind):
        t0 = time.perf_counter()
        p = meia(*kind.args, cwd=w)
        return kind.name, p, time.perf_counter() - t0

    mem0 = tmp_path_factory.mktemp("mem0")
    with ThreadPoolExecutor(max_workers=4) as pool:
        # the memory the model and signal tests need is explored meanwhile (one look from the door)
        explored = pool.submit(meia, "explore", "--max-viewpoints", "0", "--out", str(mem0), "--json", timeout=300)
        runs = list(pool.map(one, CATALOGUE))
        explored = explored.result()
    if os.environ.get("MEIA_CATALOGUE_TIMES"):
        for name, p, seconds in sorted(runs, key=lambda r: -r[2]):
            print(f"{seconds:6.2f} s  {name}", file=sys.stderr)
    out = {}
    for name, p, seconds in runs:  # the snapshots after every run: no later run may have changed them either
        kind = next(k for k in CATALOGUE if k.name == name)
        out[name] = (p, all(snapshot(w / q) == before[name][q] for q in kind.keep), seconds)
    out["_memory0"] = (mem0, explored)
    out["_leftovers"] = sorted(str(p.relative_to(w)) for p in w.rglob("*") if ".partial" in p.name
                               or p.name.startswith((".meia-probe-", ".explore-")) or p.name == "nomem")
    return out


def test_the_catalogue_has_at_least_40_kinds():
    names = [k.name for k in CATALOGUE]
    assert len(set(names)) == len(names) >= 40


@pytest.mark.parametrize("kind", CATALOGUE, ids=lambda k: k.name)
def test_bad_input_exits_2_with_one_line(catalogue, kind):
    p, untouched, seconds = catalogue[kind.name]
    line = one_line(p)
    assert p.returncode == 2, (p.returncode, line)
    assert line.startswith("error: ") and kind.needle in line, line
    assert p.stdout == b"", p.stdout[:200]
    assert KEY not in line
    assert untouched, f"{kind.keep} changed"
    assert seconds < 30, seconds  # refused before any exploring or model loading


def test_nothing_is_left_behind(catalogue):
    assert catalogue["_leftovers"] == []


# ---------------------------------------------------------------------------------------------- models that fail
@pytest.fixture(scope="module")
def memory0(catalogue):
    """A real memory from one look at the cafe (``meia explore --max-viewpoints 0``), for ``--memory``."""
    d, p = catalogue["_memory0"]
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["frames"] >= 1  # nothing but JSON on stdout
    assert {"memory.json", "explore.json", "floor_plan.png"} <= {f.name for f in d.iterdir()}
    assert not [f for f in d.iterdir() if f.name.startswith(".")]  # whole files only, no temporary ones
    return d


def _no_key(p: subprocess.CompletedProcess, folder: Path) -> None:
    assert KEY.encode() not in p.stdout + p.stderr
    for f in folder.rglob("*"):
        if f.is_file():
            assert KEY.encode() not in f.read_bytes(), f


def test_a_model_that_is_down_refuses_the_key_or_times_out_is_exit_1(memory0, tmp_path):
    down = ChatServer().start()
    down_url = down.url
    down.close()  # connection refused on 127.0.0.1
    refusing = ChatServer().start()
    refusing.push(*[fail(401, "invalid api key")] * 4)
    slow = ChatServer().start()
    slow.push(*[ok("{}", delay=5.0)] * 4)
    cases = tmp_path / "cases.jsonl"
    cases.write_text("".join(json.dumps(_case(id=f"c-{i}")) + "\n" for i in range(3)))
    common = ("--model", "openai:test-model", "--api-key-env", KEY_ENV, "--memory", str(memory0))
    runs = {
        "down": ("run", "a coffee here", "--table", "table_3", *common, "--base-url", down_url, "--retries", "1",
                 "--out", str(tmp_path / "down")),
        "refused": ("run", "--cases", str(cases), *common, "--base-url", refusing.url, "--out", str(tmp_path / "refused")),
        "slow": ("run", "a coffee here", *common, "--base-url", slow.url, "--timeout", "0.5", "--retries", "0",
                 "--out", str(tmp_path / "slow")),
    }
    try:
        with ThreadPoolExecutor(max_workers=3) as pool:
            done = dict(zip(runs, pool.map(lambda a: meia(*a, timeout=300), runs.values())))
    finally:
        refusing.close()
        slow.close()
    for name, failure in (("down", "ModelUnavailable"), ("refused", "ModelAuthError"), ("slow", "ModelTimeout")):
        p = done[name]
        line = one_line(p)
        assert p.returncode == 1, (name, line)
        assert line.startswith("error: model openai:test-model failed: " + failure), line
        folder = tmp_path / name
        result = json.loads((folder / "result.json").read_text())
        assert failure in result["failure"]
        assert (folder / "transcript.jsonl").exists() and not list(folder.glob(".*"))
        _no_key(p, folder)
    # the cases run stopped at the first case: the key will not be accepted by the next one either
    refused = json.loads((tmp_path / "refused" / "result.json").read_text())
    assert len(refused["cases"]) == 1 and refused["cases_not_run"] == 2
    assert [json.loads(x)["id"] for x in (tmp_path / "refused" / "cases.jsonl").read_text().splitlines()] == ["c-0"]
    assert len(refusing.requests) == 1  # a refused key is not retried
    assert len(slow.requests) == 1 and "ModelTimeout" in json.loads((tmp_path / "slow" / "result.json").read_text())["error"]


def test_a_bad_base_url_is_refused_at_once_not_retried(tmp_path):
    server = ChatServer().start()
    try:
        t0 = time.perf_counter()
        p = meia("run", "a coffee", "--model", "openai:m", "--base-url", "127.0.0.1:8000/v1", "--out", str(tmp_path / "o"))
        seconds = time.perf_counter() - t0
    finally:
        server.close()
    assert p.returncode == 2 and "base_url" in one_line(p) and seconds < 20
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------------------------------- signals
def _lines(path: Path) -> list[dict]:
    data = path.read_bytes() if path.exists() else b""
    if not data.endswith(b"\n"):
        data = data[: data.rfind(b"\n") + 1]
    return [json.loads(x) for x in data.splitlines() if x.strip()]


def _interrupt(args, watch: Path, min_lines: int, sig: int, cwd: Path, timeout: float = 240):
    """Start `meia ARGS`, wait until `watch` holds `min_lines` lines, send `sig`; (process, lines seen)."""
    proc = subprocess.Popen([sys.executable, "-m", "meia", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env(), cwd=cwd)
    t0 = time.monotonic()
    seen = []
    while time.monotonic() - t0 < timeout and proc.poll() is None:
        seen = _lines(watch)
        if len(seen) >= min_lines:
            break
        time.sleep(0.05)
    assert proc.poll() is None, f"finished before the signal: {proc.stderr.read().decode()}"
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    return subprocess.CompletedProcess(args, proc.returncode, stdout, stderr), seen


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_bench_after_saving_what_finished(tmp_path, sig, code):
    results = tmp_path / "oracle.jsonl"
    p, seen = _interrupt(("bench", "oracle-v1", "--opt", "n=20000", "--results", str(results), "--json"),
                         results, 6, sig, tmp_path)
    line = one_line(p)
    assert p.returncode == code and line.startswith(f"interrupted by {signal.Signals(sig).name}"), line
    data = results.read_bytes()
    assert data.endswith(b"\n")  # no torn line
    kept = _lines(results)
    assert kept[0]["meia_results"] == 1 and len(kept) >= len(seen)
    ids = [r["id"] for r in kept[1:]]
    assert ids == [f"oracle-0-{i:04d}" for i in range(len(ids))] and all(r["result"] for r in kept[1:])
    # a rerun over the finished episodes resumes them all: nothing runs, nothing is rewritten
    again = meia("bench", "oracle-v1", "--opt", f"n={len(ids)}", "--results", str(results), "--json", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["summary"]["episodes"] == len(ids) and results.read_bytes() == data


def test_ctrl_c_stops_run_cases_after_saving_what_finished(memory0, tmp_path, sig=signal.SIGINT, code=130):
    """(SIGTERM goes the same way, through the same handler: the bench test sends both.)"""
    # cases the builtin reasoner does not understand finish in a fraction of a second each
    cases = tmp_path / "cases.jsonl"
    cases.write_text("".join(json.dumps(_case(id=f"q-{i:03d}", instruction=f"hm {i}")) + "\n" for i in range(200)))
    out = tmp_path / "out"
    p, seen = _interrupt(("run", "--cases", str(cases), "--memory", str(memory0), "--out", str(out), "--json"),
                         out / ".cases.jsonl.partial", 2, sig, tmp_path)
    line = one_line(p)
    assert p.returncode == code and line.startswith(f"interrupted by {signal.Signals(sig).name}"), line
    rows = _lines(out / "cases.jsonl")
    assert (out / "cases.jsonl").read_bytes().endswith(b"\n") and len(rows) >= len(seen) >= 2
    assert [r["id"] for r in rows] == [f"q-{i:03d}" for i in range(len(rows))]
    result = json.loads((out / "result.json").read_text())
    assert result["interrupted"] == signal.Signals(sig).name
    assert [c["id"] for c in result["cases"]] == [r["id"] for r in rows]
    assert result["cases_not_run"] == 200 - len(rows) and result["cases_run"] == len(rows)
    assert (out / "transcript.jsonl").exists() and not list(out.glob(".*"))
