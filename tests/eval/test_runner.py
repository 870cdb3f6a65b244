"""The episode runner: resume after SIGKILL, torn lines, workers, Dask, config checks, errors, Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter

import pytest

from meia.errors import BadInput
from meia.eval import runner
from meia.eval.runner import read_results, run_episodes

from . import episodes as E

CONFIG = {"sleep": 0.0, "tag": "t"}


def lines(path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def results_of(records) -> dict:
    return {r["id"]: r["result"] for r in records}


def start(results, counter, n, sleep, workers) -> subprocess.Popen:
    code = f"import sys; from {E.__name__} import main; sys.exit(main(sys.argv[1:]))"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    # the runner gets SIGINT as a shell gives it (default disposition), whatever the test process inherited:
    # an ignored SIGINT survives exec, and a runner started with it ignored never sees Ctrl-C
    return subprocess.Popen([sys.executable, "-c", code, str(results), str(counter), str(n), str(sleep), str(workers)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def wait_records(path, k: int, proc: subprocess.Popen, timeout: float = 30.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout:
        if path.exists() and path.read_bytes().count(b"\n") >= k + 1:  # header + k records
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError("runner produced no records in time")


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_sigkill_mid_run_then_resume_runs_each_episode_once(tmp_path):
    clean = run_episodes(E.make(30), E.SPEC, tmp_path / "clean.jsonl", config=CONFIG, benchmark="test-v1")
    results, counter = tmp_path / "r.jsonl", tmp_path / "counter.txt"
    proc = start(results, counter, 30, 0.06, 1)
    wait_records(results, 8, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    _, before = read_results(results)
    assert 8 <= len(before) < 30
    records = run_episodes(E.make(30), E.SPEC, results, config={"counter": str(counter), "sleep": 0.06, "tag": "t"},
                           benchmark="test-v1")
    assert results_of(records) == results_of(clean)
    assert [r["id"] for r in records] == [e["id"] for e in E.make(30)]
    written = lines(results)
    assert "meia_results" in written[0]
    assert Counter(r["id"] for r in written[1:]) == Counter(e["id"] for e in E.make(30))  # each exactly once
    starts = Counter(line.split()[0] for line in counter.read_text().splitlines())
    assert all(starts[r["id"]] == 1 for r in before)  # nothing finished before the kill ran again
    assert set(starts) == {e["id"] for e in E.make(30)} and max(starts.values()) <= 2  # at most the one in flight


def test_torn_last_line_is_dropped_and_rerun(tmp_path):
    path = tmp_path / "r.jsonl"
    run_episodes(E.make(5), E.SPEC, path, config=CONFIG)
    with open(path, "ab") as f:
        f.write(b'{"id": "ep-005", "result": {"x": 5, "squ')
    header, recs = read_results(path)
    assert header["benchmark"] == "custom" and len(recs) == 5
    records = run_episodes(E.make(8), E.SPEC, path, config=CONFIG)
    assert [r["result"]["square"] for r in records] == [i * i for i in range(8)]
    assert path.read_bytes().endswith(b"\n") and len(lines(path)) == 9  # torn line gone, rewritten once
    assert Counter(r["id"] for r in lines(path)[1:]) == Counter(e["id"] for e in E.make(8))


def test_torn_header_and_foreign_or_corrupt_files(tmp_path):
    torn = tmp_path / "torn.jsonl"
    torn.write_bytes(b'{"benchmark":"cus')
    assert len(run_episodes(E.make(2), E.SPEC, torn, config=CONFIG)) == 2
    assert lines(torn)[0]["meia_results"] == 1
    csv = tmp_path / "data.csv"
    csv.write_text("a,b\n1,2\n")
    with pytest.raises(BadInput, match="not written by this runner"):
        run_episodes(E.make(2), E.SPEC, csv, config=CONFIG)
    assert csv.read_text() == "a,b\n1,2\n"  # left alone
    other = tmp_path / "other.jsonl"
    other.write_text('{"a": 1}\n')
    with pytest.raises(BadInput, match="not a meia results file"):
        run_episodes(E.make(2), E.SPEC, other, config=CONFIG)
    middle = tmp_path / "middle.jsonl"
    run_episodes(E.make(2), E.SPEC, middle, config=CONFIG)
    text = middle.read_text().splitlines()
    middle.write_text("\n".join([text[0], "garbage", *text[1:]]) + "\n")
    with pytest.raises(BadInput, match="line 2"):
        run_episodes(E.make(2), E.SPEC, middle, config=CONFIG)


def test_workers_two_match_in_process(tmp_path):
    eps = E.make(8)
    one = run_episodes(eps, E.SPEC, tmp_path / "w1.jsonl", config={**CONFIG, "sleep": 0.05})
    two = run_episodes(eps, E.SPEC, tmp_path / "w2.jsonl", config={**CONFIG, "sleep": 0.05}, workers=2)
    assert [r["id"] for r in two] == [e["id"] for e in eps]
    assert results_of(one) == results_of(two)
    _, reread = read_results(tmp_path / "w2.jsonl", order=[e["id"] for e in eps])
    assert results_of(reread) == results_of(one)


def test_dask_cluster_matches_in_process(tmp_path):
    distributed = pytest.importorskip("distributed")
    eps = E.make(10) + [{"id": "boom", "x": 0, "fail": True}]
    one = run_episodes(eps, E.SPEC, tmp_path / "w1.jsonl", config=CONFIG)
    with distributed.LocalCluster(host="127.0.0.1", protocol="tcp://", dashboard_address=None, n_workers=1,
                                  threads_per_worker=2, processes=False) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        dask = run_episodes(eps, E.SPEC, tmp_path / "dask.jsonl", config=CONFIG, scheduler=cluster.scheduler_address)
    assert [r["id"] for r in dask] == [e["id"] for e in eps]
    assert results_of(dask) == results_of(one)
    assert dask[-1]["error"] == one[-1]["error"] == "ValueError: episode boom fails on purpose"


def test_mismatched_results_file_is_refused(tmp_path):
    path = tmp_path / "r.jsonl"
    run_episodes(E.make(3), E.SPEC, path, config=CONFIG, benchmark="test-v1")
    before = path.read_bytes()
    with pytest.raises(BadInput, match=r"another config \(differs in tag\)"):
        run_episodes(E.make(3), E.SPEC, path, config={**CONFIG, "tag": "u"}, benchmark="test-v1")
    with pytest.raises(BadInput, match="another benchmark"):
        run_episodes(E.make(3), E.SPEC, path, config=CONFIG, benchmark="test-v2")
    with pytest.raises(BadInput, match="another episode function"):
        run_episodes(E.make(3), "meia.eval.registry:oracle_episode", path, config=CONFIG, benchmark="test-v1")
    header = json.loads(before.splitlines()[0])
    header["meia_version"] = "0.0.0"
    old = tmp_path / "old.jsonl"
    old.write_bytes(json.dumps(header).encode() + b"\n")
    with pytest.raises(BadInput, match="another meia version"):
        run_episodes(E.make(3), E.SPEC, old, config=CONFIG, benchmark="test-v1")
    assert path.read_bytes() == before
    # key order of the config does not matter
    assert len(run_episodes(E.make(3), E.SPEC, path, config=dict(reversed(list(CONFIG.items()))), benchmark="test-v1")) == 3


def test_raising_episode_becomes_an_error_record_and_is_not_rerun(tmp_path):
    path, counter = tmp_path / "r.jsonl", tmp_path / "c.txt"
    eps = E.make(4) + [{"id": "bad", "x": 1, "fail": True}, {"id": "odd", "x": 2, "bad_result": True}]
    config = {**CONFIG, "counter": str(counter)}
    records = run_episodes(eps, E.SPEC, path, config=config)
    assert [r["result"]["square"] for r in records[:4]] == [0, 1, 4, 9]
    assert records[4]["result"] is None and records[4]["error"] == "ValueError: episode bad fails on purpose"
    assert "ValueError" in records[4]["traceback"]
    assert records[5]["error"].startswith("TypeError") and "JSON" in records[5]["error"]
    assert len(lines(path)) == 7
    run_episodes(eps, E.SPEC, path, config=config)
    assert len(counter.read_text().splitlines()) == 6  # finished, errors included: not run again
    run_episodes(eps, E.SPEC, path, config=config, retry_errors=True)
    assert Counter(x.split()[0] for x in counter.read_text().splitlines())["bad"] == 2
    assert len(lines(path)) == 7


def test_keyboard_interrupt_in_process_saves_finished_and_reraises(tmp_path):
    path = tmp_path / "r.jsonl"
    eps = E.make(3) + [{"id": "stop", "x": 3, "interrupt": True}] + E.make(6)[3:]
    with pytest.raises(KeyboardInterrupt):
        run_episodes(eps, E.SPEC, path, config=CONFIG)
    assert [r["id"] for r in lines(path)[1:]] == ["ep-000", "ep-001", "ep-002"]
    eps[3] = {"id": "stop", "x": 3}
    assert len(run_episodes(eps, E.SPEC, path, config=CONFIG)) == 7


def test_sigint_with_workers_saves_finished_and_stops_the_workers(tmp_path):
    results, counter = tmp_path / "r.jsonl", tmp_path / "counter.txt"
    # 40 episodes of 1 s on 2 workers: ~20 s of work, so a loaded machine that is slow to send the signal
    # cannot let the run finish first
    proc = start(results, counter, 40, 1.0, 2)
    wait_records(results, 2, proc)
    proc.send_signal(signal.SIGINT)
    t0 = time.time()
    assert proc.wait(15) == 130, proc.communicate()
    assert time.time() - t0 < 5
    _, recs = read_results(results)
    assert 2 <= len(recs) < 40 and len(lines(results)) == len(recs) + 1
    pids = {int(line.split()[1]) for line in counter.read_text().splitlines()}
    time.sleep(0.3)
    assert not any(alive(p) for p in pids)


def test_bad_arguments(tmp_path):
    with pytest.raises(BadInput, match="module:function"):
        run_episodes(E.make(1), "no_colon", tmp_path / "r.jsonl")
    with pytest.raises(BadInput, match="cannot import"):
        run_episodes(E.make(1), "no.such.module:fn", tmp_path / "r.jsonl")
    with pytest.raises(BadInput, match="duplicate episode id"):
        run_episodes(E.make(2) + E.make(1), E.SPEC, tmp_path / "r.jsonl")
    with pytest.raises(BadInput, match="string 'id'"):
        run_episodes([{"x": 1}], E.SPEC, tmp_path / "r.jsonl")
    with pytest.raises(BadInput, match="workers"):
        run_episodes(E.make(1), E.SPEC, tmp_path / "r.jsonl", workers=0)
    assert not (tmp_path / "r.jsonl").exists()


def test_a_file_in_use_is_refused_and_progress_is_silent_off_a_terminal(tmp_path, capsys):
    path = tmp_path / "r.jsonl"
    held = runner._ResultsFile(path, runner.make_header("custom", E.SPEC, CONFIG), retry_errors=False)
    try:
        with pytest.raises(BadInput, match="another run"):
            run_episodes(E.make(1), E.SPEC, path, config=CONFIG)
    finally:
        held.close()
    run_episodes(E.make(2), E.SPEC, path, config=CONFIG, progress=True)
    assert capsys.readouterr().err == ""
