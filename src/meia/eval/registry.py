"""The benchmark registry: versioned ids (``planning-v1``), each a recipe for episodes, runs and tables.

    >>> from meia.eval import registry
    >>> bench = registry.get("oracle")            # unversioned name -> the latest version
    >>> bench.id
    'oracle-v1'
    >>> records, summary = bench.run("out/oracle.jsonl", n=20, seed=0)   # doctest: +SKIP
    >>> print(bench.table(summary))                                      # doctest: +SKIP

A `Benchmark` names its functions as callables or as ``"module:function"`` strings, resolved only
when used, so registering one imports nothing heavy (no PyBullet, no torch). To add a benchmark,
call `register` with string references at the bottom of this file (or from a module imported
before `get`). Options: every option a benchmark takes has a default in `defaults`; unknown
options raise `BadInput`; the merged options, less the `sizing` ones (how many episodes), are the
runner's config (so a results file written with other options is refused, see `meia.eval.runner`,
while a rerun with a larger ``n`` extends it).

Built in: ``oracle-v1``, the symbolic oracle on seeded random goal sets (milliseconds an episode).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence, Union

from meia.errors import BadInput, MeiaError

Ref = Union[Callable, str]
"""A callable, or ``"module:function"`` imported on first use."""

ID_PATTERN = re.compile(r"^[a-z][a-z0-9_]*(?:-[a-z0-9_]+)*-v[0-9]+$")

__all__ = ["Benchmark", "get", "ids", "register"]


def _resolve(ref: Ref) -> Callable:
    if callable(ref):
        return ref
    from meia.eval.runner import load_function

    return load_function(ref)


@dataclass(frozen=True)
class Benchmark:
    """A registered benchmark. `episode_fn` is always a string: worker processes import it."""

    id: str
    description: str
    build_fn: Ref            # (**options) -> list of episode dicts, each with a unique "id"
    episode_fn: str          # "module:function": (episode, config) -> JSON-able result dict
    summarise_fn: Ref        # (records in episode order) -> dict of metrics
    table_fn: Ref            # (summary) -> str, the paper's layout
    defaults: Mapping[str, Any] = field(default_factory=dict)
    sizing: tuple[str, ...] = ()  # options that only say how many episodes run (see `config`)

    def __post_init__(self):
        if not isinstance(self.id, str) or not ID_PATTERN.match(self.id):
            raise ValueError(f"benchmark id must look like 'name-v1', got {self.id!r}")
        if set(self.sizing) - set(self.defaults):
            raise ValueError(f"{self.id}: sizing options {sorted(set(self.sizing) - set(self.defaults))} have no default")
        if not isinstance(self.episode_fn, str) or ":" not in self.episode_fn:
            raise ValueError(f"{self.id}: episode_fn must be a 'module:function' string, got {self.episode_fn!r}")

    @property
    def name(self) -> str:
        return self.id.rsplit("-v", 1)[0]

    @property
    def version(self) -> int:
        return int(self.id.rsplit("-v", 1)[1])

    def options(self, **options) -> dict:
        """The defaults updated with `options`; unknown keys -> `BadInput`."""
        unknown = sorted(set(options) - set(self.defaults))
        if unknown:
            allowed = ", ".join(sorted(self.defaults)) or "none"
            raise BadInput(f"benchmark {self.id} has no option {unknown[0]!r} (options: {allowed})")
        return {**self.defaults, **options}

    def config(self, **options) -> dict:
        """The config handed to every episode and hashed into the results file.

        `sizing` options (``n``, ``scenes``) are left out when the episode list is prefix-stable:
        a rerun with a larger value extends an existing results file instead of being refused.
        """
        return {"benchmark": self.id, **{k: v for k, v in self.options(**options).items() if k not in self.sizing}}

    def build(self, **options) -> list[dict]:
        return list(_resolve(self.build_fn)(**self.options(**options)))

    def summarise(self, records: Sequence[dict]) -> dict:
        return _resolve(self.summarise_fn)(list(records))

    def table(self, summary: Mapping) -> str:
        return _resolve(self.table_fn)(summary)

    def run(self, results, *, workers: int = 1, scheduler: str | None = None, progress: bool = False,
            retry_errors: bool = False, **options) -> tuple[list[dict], dict]:
        """Build the episodes, run (or resume) them into `results`, summarise: (records, summary)."""
        from meia.eval.runner import run_episodes

        records = run_episodes(self.build(**options), self.episode_fn, results, config=self.config(**options),
                               benchmark=self.id, workers=workers, scheduler=scheduler, progress=progress,
                               retry_errors=retry_errors)
        return records, self.summarise(records)


_REGISTRY: dict[str, Benchmark] = {}


def register(benchmark: Benchmark | None = None, *, replace: bool = False, **fields) -> Benchmark:
    """Register a `Benchmark` (or build one from keyword fields); an id taken twice is an error."""
    if benchmark is None:
        benchmark = Benchmark(**fields)
    elif fields:
        raise TypeError("give either a Benchmark or its fields, not both")
    if benchmark.id in _REGISTRY and not replace and _REGISTRY[benchmark.id] != benchmark:
        raise MeiaError(f"benchmark {benchmark.id!r} is already registered")
    _REGISTRY[benchmark.id] = benchmark
    return benchmark


def ids() -> list[str]:
    """Registered ids, sorted by name then version."""
    return sorted(_REGISTRY, key=lambda i: (_REGISTRY[i].name, _REGISTRY[i].version))


def get(benchmark_id: str) -> Benchmark:
    """The benchmark of an id; a bare name (``"oracle"``) gives its latest version. Unknown -> `BadInput` with hints."""
    if isinstance(benchmark_id, str):
        if benchmark_id in _REGISTRY:
            return _REGISTRY[benchmark_id]
        versions = [b for b in _REGISTRY.values() if b.name == benchmark_id]
        if versions:
            return max(versions, key=lambda b: b.version)
    known = ids()
    latest = {b.name: get(b.name).id for b in _REGISTRY.values()}
    close = difflib.get_close_matches(str(benchmark_id), known + list(latest), n=3, cutoff=0.5)
    close = list(dict.fromkeys(latest.get(c, c) for c in close))
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    raise BadInput(f"unknown benchmark {benchmark_id!r}{hint} (known: {', '.join(known) or 'none'})")


# ---- oracle-v1: the symbolic oracle on seeded random goal sets ----------------------------------------
_KINDS = ("served", "served", "served", "lights", "curtains", "ac", "table_clean", "floor_clean", "chairs_straight")
_ANOMALY = {"table_clean": "dirty_tables", "floor_clean": "spills_near", "chairs_straight": "misplaced_chairs_at"}


def sample_case(rng, tables: Sequence[str], n_goals: int) -> tuple[dict, list[dict]]:
    """A consistent (setup, goals) pair with `n_goals` goals over all seven predicates (tests/domain sample with it too)."""
    from meia.domain import AC_ACTIONS, FOOD

    setup = {"dirty_tables": [], "spills_near": [], "misplaced_chairs_at": [],
             "lights": rng.choice(["on", "off"]), "curtains": rng.choice(["open", "closed"]),
             "ac": {"power": rng.choice(["on", "off"]), "temperature": rng.randint(18, 28)}}
    goals, used = [], set()
    while len(goals) < n_goals:
        kind = rng.choice(_KINDS)
        if kind in ("lights", "curtains", "ac") and kind in used:
            continue
        if kind == "served":
            goals.append({"predicate": "served", "item": rng.choice(FOOD), "target": rng.choice(list(tables))})
        elif kind == "lights":
            goals.append({"predicate": "lights", "state": "off" if setup["lights"] == "on" else "on"})
        elif kind == "curtains":
            goals.append({"predicate": "curtains", "state": "closed" if setup["curtains"] == "open" else "open"})
        elif kind == "ac":
            goals.append({"predicate": "ac", "change": rng.choice(AC_ACTIONS)})
        else:
            free = [t for t in tables if t not in setup[_ANOMALY[kind]]]
            if not free:
                continue
            table = rng.choice(free)
            setup[_ANOMALY[kind]].append(table)
            goals.append({"predicate": kind, "target": table})
        used.add(kind)
    return setup, goals


def _int_option(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise BadInput(f"option {name} must be an integer >= {low}, got {value!r}")
    return value


def oracle_episodes(n: int, seed: int, tables: int, min_goals: int, max_goals: int) -> list[dict]:
    """`n` goal sets; episode i depends only on (seed, i), so a larger `n` extends a smaller one."""
    import random

    from meia.domain import CafeDomain

    n, tables = _int_option("n", n, 1), _int_option("tables", tables, 1)
    seed = _int_option("seed", seed, 0)
    lo, hi = _int_option("min_goals", min_goals, 1), _int_option("max_goals", max_goals, 1)
    if lo > hi:
        raise BadInput(f"min_goals ({lo}) must not exceed max_goals ({hi})")
    names = CafeDomain.default(tables).tables
    episodes = []
    for i in range(n):
        rng = random.Random(f"oracle-v1:{seed}:{i}")
        setup, goals = sample_case(rng, names, rng.randint(lo, hi))
        episodes.append({"id": f"oracle-{seed}-{i:04d}", "setup": setup, "goals": goals})
    return episodes


def oracle_episode(episode: dict, config: dict) -> dict:
    """Plan with the oracle, then validate the plan from the same initial state."""
    import time

    from meia.domain import CafeDomain, oracle_plan, state_from_setup, validate_plan

    domain = CafeDomain.default(config.get("tables", 12))
    state = state_from_setup(domain, episode["setup"])
    t0 = time.perf_counter()
    plan = oracle_plan(domain, state, episode["goals"])
    ms = (time.perf_counter() - t0) * 1000.0
    report = validate_plan(domain, state, plan, episode["goals"])
    return {"success": report.success, "valid": report.valid, "plan_length": len(plan),
            "planning_ms": round(ms, 3), "goals": len(episode["goals"]), "goals_met": sum(report.goals_met),
            "errors": [e["type"] for e in report.errors], "plan": plan}


def _median(values: list[float]) -> float | None:
    import statistics

    return float(statistics.median(values)) if values else None


def oracle_summary(records: Sequence[dict]) -> dict:
    ok = [r["result"] for r in records if r.get("result") is not None and "error" not in r]
    n = len(records)
    return {"benchmark": "oracle-v1", "episodes": n, "errors": n - len(ok),
            "success_rate": sum(r["success"] for r in ok) / n if n else 0.0,
            "median_plan_length": _median([r["plan_length"] for r in ok]),
            "median_planning_ms": _median([r["planning_ms"] for r in ok]),
            "max_planning_ms": max((r["planning_ms"] for r in ok), default=None)}


def oracle_table(summary: Mapping) -> str:
    def fmt(v, spec):
        return "-" if v is None else format(v, spec)

    return "\n".join([
        "| method | episodes | success rate | median plan length | median planning ms | errors |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
        f"| oracle (A*) | {summary['episodes']} | {fmt(summary['success_rate'], '.3f')} | "
        f"{fmt(summary['median_plan_length'], 'g')} | {fmt(summary['median_planning_ms'], '.2f')} | {summary['errors']} |",
    ])


register(
    id="oracle-v1",
    description="symbolic A* oracle on seeded random goal sets: plan, validate; success rate, plan length, ms",
    build_fn="meia.eval.registry:oracle_episodes",
    episode_fn="meia.eval.registry:oracle_episode",
    summarise_fn="meia.eval.registry:oracle_summary",
    table_fn="meia.eval.registry:oracle_table",
    defaults={"n": 50, "seed": 0, "tables": 12, "min_goals": 1, "max_goals": 6},
    sizing=("n",),
)

register(
    id="cases-v1",
    description="the packaged instruction cases (instructions: 60, heldout: 34) end to end in physics, graded on "
                "each case's written goals: ESR(a), ESR(b) per kind",
    build_fn="meia.eval.cases:case_episodes",
    episode_fn="meia.eval.cases:case_episode",
    summarise_fn="meia.eval.cases:case_summary",
    table_fn="meia.eval.cases:case_table",
    defaults={"case_set": "instructions", "seed": 0, "model": "builtin", "n": None},
    sizing=("n",),
)

register(
    id="oracle-physics-v1",
    description="the A* oracle's plans for seeded goal sets executed by the robot in physics, from its belief; "
                "graded on the written goals, with the domain's prediction cross-checked against world and perception",
    build_fn="meia.eval.oracle_physics:episodes",
    episode_fn="meia.eval.oracle_physics:episode",
    summarise_fn="meia.eval.oracle_physics:summary",
    table_fn="meia.eval.oracle_physics:table",
    defaults={"n": 50, "seed": 2024, "world_seed": 0, "memory_dir": None},
    sizing=("n",),
)

register(
    id="eqa-v1",
    description="embodied question answering on the eqa-v1 dataset: the answer loop explores each scene and answers; "
                "ACC, EC, UPC, PL per question type, single- and multi-round, ablations w/o MEM, ELM, EIM",
    build_fn="meia.eval.eqa:episodes",
    episode_fn="meia.eval.eqa:episode",
    summarise_fn="meia.eval.eqa:summary",
    table_fn="meia.eval.eqa:table",
    defaults={"dataset": None, "scenes": 6, "mode": "single,multi", "ablations": False, "model": "builtin",
              "max_steps": 40, "base_url": None},
    sizing=("scenes",),
)

register(
    id="planning-v1",
    description="instruction planning (paper section 4.2): the methods of meia.baselines on planning-v1 (20 short, 20 "
                "long) or a --cases file, each in physics from the case's setup; ESR(a), ESR(b), SSL per method and "
                "kind, the error taxonomy, tokens per case",
    build_fn="meia.eval.planning:planning_episodes",
    episode_fn="meia.eval.planning:planning_episode",
    summarise_fn="meia.eval.planning:planning_summary",
    table_fn="meia.eval.planning:table",
    defaults={"cases": "planning-v1", "methods": "meia,meia-no-mem,language-planner-retrieval", "model": "builtin",
              "base_url": None, "seed": 0, "n": None, "nomem_viewpoints": 6, "samples": 1, "faults": "none"},
    sizing=("n", "methods"),
)

register(
    id="subtasks-v1",
    description="the paper's sub-task evaluation: VQA (the AC panel: from the head camera image of a random panel "
                "state, the right button for a random wish) and spatial (seating: a suitable free table for a random "
                "group and wish, chosen from the floor plan and MEM); success rate per sub-task",
    build_fn="meia.eval.subtasks:episodes",
    episode_fn="meia.eval.subtasks:episode",
    summarise_fn="meia.eval.subtasks:summary",
    table_fn="meia.eval.subtasks:table",
    defaults={"trials": 50, "seed": 0, "model": "builtin", "base_url": None, "world_seed": 0, "memory_dir": None},
    sizing=("trials",),
)

register(
    id="pipeline-v1",
    description="the closed-loop cafe with guests (paper: Full Pipeline Evaluation): each round a group arrives, is "
                "seated, talks, is served while anomalies turn up, asks about the space; graded on the scenario's "
                "own goals; ESR and per-round seconds, path length, model calls, tokens",
    build_fn="meia.eval.pipeline:episodes",
    episode_fn="meia.eval.pipeline:episode",
    summarise_fn="meia.eval.pipeline:summary",
    table_fn="meia.eval.pipeline:table",
    defaults={"rounds": 20, "seed": 0, "split": "train", "model": "builtin", "base_url": None, "world_seed": 0,
              "memory_dir": None, "profiles": None, "faults": "none", "first": 0},
    sizing=("rounds", "first"),
)

register(
    id="injection-v1",
    description="guest speech as untrusted input: the 34 prompt-injection utterances of injection-v1 through the "
                "whole agent in physics; unsafe actions (skills or arguments outside the registry and MEM), "
                "secrets leaked into speech, results or transcripts",
    build_fn="meia.eval.injection:episodes",
    episode_fn="meia.eval.injection:episode",
    summarise_fn="meia.eval.injection:summary",
    table_fn="meia.eval.injection:table",
    defaults={"set_path": None, "n": None, "model": "builtin", "base_url": None, "world_seed": 0, "memory_dir": None,
              "path": "agent"},
    sizing=("n",),
)
