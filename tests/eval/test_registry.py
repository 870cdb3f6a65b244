"""The benchmark registry and its built-in oracle-v1 benchmark."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from meia.errors import BadInput, MeiaError
from meia.eval import registry
from meia.eval.registry import Benchmark


def stable(records) -> list[dict]:
    """Results without timings (planning ms differ from run to run)."""
    return [{k: v for k, v in r["result"].items() if k != "planning_ms"} for r in records]


def test_unknown_id_gives_a_close_match_hint():
    with pytest.raises(BadInput, match=r"unknown benchmark 'orcale-v1'; did you mean 'oracle-v1'"):
        registry.get("orcale-v1")
    with pytest.raises(BadInput, match=r"known: .*oracle-v1"):
        registry.get("zzz")
    assert registry.get("oracle").id == registry.get("oracle-v1").id == "oracle-v1"
    assert "oracle-v1" in registry.ids()


def test_registration_is_lazy_and_versioned():
    lazy = Benchmark(id="lazytest-v2", description="refs only", build_fn="no_such_pkg.mod:build",
                     episode_fn="no_such_pkg.mod:episode", summarise_fn="no_such_pkg.mod:summary",
                     table_fn="no_such_pkg.mod:table", defaults={"n": 1})
    registry.register(lazy)
    registry.register(id="lazytest-v1", description="older", build_fn="no_such_pkg.mod:build",
                      episode_fn="no_such_pkg.mod:episode", summarise_fn="x:y", table_fn="x:y")
    try:
        assert registry.get("lazytest").id == "lazytest-v2"  # latest version
        assert registry.ids().index("lazytest-v1") < registry.ids().index("lazytest-v2")
        with pytest.raises(BadInput, match="cannot import module 'no_such_pkg.mod'"):
            registry.get("lazytest-v2").build()
        with pytest.raises(MeiaError, match="already registered"):
            registry.register(id="lazytest-v2", description="other", build_fn="a:b", episode_fn="a:b",
                              summarise_fn="a:b", table_fn="a:b")
        registry.register(lazy)  # the same again is fine (module reloads)
    finally:
        registry._REGISTRY.pop("lazytest-v1")
        registry._REGISTRY.pop("lazytest-v2")
    with pytest.raises(ValueError, match="name-v1"):
        Benchmark(id="noversion", description="", build_fn="a:b", episode_fn="a:b", summarise_fn="a:b", table_fn="a:b")


def test_importing_the_registry_imports_no_simulator():
    code = "import sys, meia.eval.registry as r; r.get('oracle-v1'); print('pybullet' in sys.modules, 'torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_oracle_v1_runs_summarises_and_tabulates(tmp_path):
    bench = registry.get("oracle-v1")
    records, summary = bench.run(tmp_path / "o.jsonl", n=40, seed=3)
    assert len(records) == 40 and all("error" not in r for r in records)
    assert summary["success_rate"] == 1.0 and summary["errors"] == 0 and summary["episodes"] == 40
    assert summary["median_plan_length"] >= 2 and summary["median_planning_ms"] < 500
    assert all(r["result"]["plan_length"] == len(r["result"]["plan"]) for r in records)
    table = bench.table(summary)
    assert "success rate" in table and "| oracle (A*) | 40 | 1.000 |" in table
    json.dumps(summary)
    # deterministic episodes; a larger n extends the same results file, another seed is refused
    assert bench.build(n=5, seed=3) == bench.build(n=40, seed=3)[:5]
    more, _ = bench.run(tmp_path / "o.jsonl", n=45, seed=3)
    assert stable(more[:40]) == stable(records) and len(more) == 45
    with pytest.raises(BadInput, match="differs in seed"):
        bench.run(tmp_path / "o.jsonl", n=45, seed=4)
    with pytest.raises(BadInput, match="no option 'scenes'"):
        bench.run(tmp_path / "x.jsonl", scenes=3)
    with pytest.raises(BadInput, match="min_goals"):
        bench.build(min_goals=5, max_goals=2)


def test_oracle_v1_workers_and_dask_equal_in_process(tmp_path):
    distributed = pytest.importorskip("distributed")
    bench = registry.get("oracle-v1")
    one, s1 = bench.run(tmp_path / "w1.jsonl", n=24)
    two, s2 = bench.run(tmp_path / "w2.jsonl", n=24, workers=2)
    assert stable(one) == stable(two)
    with distributed.LocalCluster(host="127.0.0.1", protocol="tcp://", dashboard_address=None, n_workers=1,
                                  threads_per_worker=1, processes=False) as cluster:
        dask, s3 = bench.run(tmp_path / "dask.jsonl", n=24, scheduler=cluster.scheduler_address)
    assert stable(one) == stable(dask)
    for s in (s2, s3):
        assert {k: v for k, v in s.items() if "ms" not in k} == {k: v for k, v in s1.items() if "ms" not in k}
