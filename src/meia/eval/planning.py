"""The instruction-planning benchmark ``planning-v1``: SSL (DESIGN section 5), error taxonomy, table and figure.

A method's run of one case (see `meia.baselines`) is scored here, against the case's written goals:

* ``s_i`` - the fraction of the case's goals the simulator finds met after the run (`meia.eval.scoring.grade`);
* ``l_g`` - the length of the domain oracle's shortest plan from the case's setup (`meia.domain.oracle_length`);
* ``l_p`` - the length of the method's plan: every step it sent to the robot (over re-planning rounds), plus the
  steps of its last plan that were never reached; a plan the validator rejected counts with its full length;
* ``l_c`` - the correct steps, capped at ``l_g``: a step is correct when it executed successfully in physics and is
  not redundant. Redundant = removing it leaves a plan that still executes and meets the same goals, checked
  symbolically with the domain from the case's initial state after the physical run (steps that failed in physics
  are taken as having had no effect);
* ``SSL = s_i * min(l_c, l_g) / max(l_g, l_p)``, averaged over the cases (`meia.domain.ssl_case`).

ESR(a) = cases with every goal met / cases; ESR(b) = goals met / goals (DESIGN section 5).

Error taxonomy (a case counts once per kind): ``unknown_skill_or_object``, ``bad_argument``, ``missing_step``,
``wrong_order`` (from the validator's verdict on the method's plans), ``redundant_step`` (from the SSL check),
``execution_failure`` (a step that failed in physics), ``goal_not_met`` (a written goal unmet at the end).
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

from meia.errors import BadInput

ERROR_KINDS = ("unknown_skill_or_object", "bad_argument", "missing_step", "wrong_order", "redundant_step",
               "execution_failure", "goal_not_met")
VALIDATOR_KIND = {"unknown_skill": "unknown_skill_or_object", "unknown_object": "unknown_skill_or_object",
                  "bad_argument": "bad_argument", "affordance": "bad_argument", "missing_step": "missing_step",
                  "wrong_order": "wrong_order", "redundant_step": "redundant_step"}
KINDS = ("short", "long")

PAPER = {  # the paper's Table "instruction planning" (ESR(a) %, ESR(b) %, SSL %), short and long
    "MEIA (GPT-4)": {"short": (95.0, 97.5, 97.0), "long": (85.0, 94.2, 92.8)},
    "MEIA w/o MEM": {"short": (50.0, 70.0, 64.1), "long": (15.0, 56.3, 47.1)},
    "Language-Planner": {"short": (40.0, 71.7, 33.9), "long": (25.0, 64.7, 43.6)},
    "Robot-Prompt": {"short": (55.0, 78.3, 71.8), "long": (40.0, 80.3, 73.6)},
}

__all__ = ["ERROR_KINDS", "KINDS", "PAPER", "case_errors", "oracle_length_of", "redundant_steps", "score_run",
           "summarise", "table", "plot"]


def _domain_state_goals(case: Mapping):
    from meia.data.cases import case_domain
    from meia.domain import parse_goals

    domain = case_domain()
    state = domain.initial_state(case.get("setup") or {})
    return domain, state, parse_goals(domain, case.get("goals") or [])


def oracle_length_of(case: Mapping) -> int:
    """l_g of a case: the oracle's shortest plan from its setup to its written goals."""
    from meia.domain import solve

    domain, state, goals = _domain_state_goals(case)
    return len(solve(domain, state, goals))


def redundant_steps(case: Mapping, steps: Sequence[Mapping], ok: Sequence[bool]) -> list[int]:
    """Indices of the steps that ran successfully but could be left out (symbolically, from the case's setup):
    the plan without them still executes (no step that executed fails) and meets the same goals.

    Steps that failed in physics (``ok[i]`` false) or never ran are taken as having changed nothing.
    """
    from meia.domain import StepError, parse_plan, removable_steps

    if len(ok) != len(steps):
        raise BadInput(f"ok flags ({len(ok)}) and steps ({len(steps)}) differ in length")
    domain, state, goals = _domain_state_goals(case)
    plain = [{"skill": s.get("skill"), "args": dict(s.get("args") or {})} for s in steps]  # recorded steps carry ok/reason
    parsed = parse_plan(domain, plain, domain.known)
    parsed = [p if flag else StepError("execution_failure", "failed in physics") for p, flag in zip(parsed, ok)]
    return removable_steps(state, parsed, goals)


def score_run(case: Mapping, steps: Sequence[Mapping], ok: Sequence[bool], goals_met: Sequence[bool],
              l_p: int | None = None, l_g: int | None = None) -> dict:
    """SSL terms of one case run.

    Args:
        case: the instruction case (setup, goals).
        steps: the steps that ran on the robot, in order (``{"skill", "args"}``).
        ok: whether each of them executed successfully in physics.
        goals_met: one flag per written goal, as graded in the world.
        l_p: the plan length (default ``len(steps)``; more when planned steps were never reached or rejected).
        l_g: the oracle length (computed when None).
    """
    from meia.domain import ssl_case

    goals_met = [bool(m) for m in goals_met]
    if not goals_met:
        raise BadInput("a case has at least one goal")
    l_p = len(steps) if l_p is None else int(l_p)
    if l_p < len(steps):
        raise BadInput(f"l_p ({l_p}) cannot be shorter than the steps that ran ({len(steps)})")
    l_g = oracle_length_of(case) if l_g is None else int(l_g)
    redundant = redundant_steps(case, steps, ok) if steps else []
    correct = [i for i, flag in enumerate(ok) if flag and i not in redundant]
    s = sum(goals_met) / len(goals_met)
    return {"s": s, "l_g": l_g, "l_p": l_p, "l_c": len(correct), "correct": correct, "redundant": redundant,
            "failed": [i for i, flag in enumerate(ok) if not flag], "ssl": ssl_case(s, len(correct), l_g, l_p)}


def case_errors(validator_errors: Iterable[Mapping], score: Mapping, goals_met: Sequence[bool]) -> list[str]:
    """The error kinds of one case run (each at most once, in `ERROR_KINDS` order)."""
    found = {VALIDATOR_KIND.get(str(e.get("type")), "bad_argument") for e in validator_errors}
    if score.get("redundant"):
        found.add("redundant_step")
    if score.get("failed"):
        found.add("execution_failure")
    if not all(goals_met):
        found.add("goal_not_met")
    return [k for k in ERROR_KINDS if k in found]


# ---------------------------------------------------------------- summary, table, figure
def _block(rows: list[dict]) -> dict:
    goals = sum(r["goals_total"] for r in rows)
    n = len(rows)
    return {"esr_a": round(sum(r["success"] for r in rows) / n, 4) if n else 0.0,
            "esr_b": round(sum(r["goals_met"] for r in rows) / goals, 4) if goals else 0.0,
            "ssl": round(sum(r["ssl"] for r in rows) / n, 4) if n else 0.0, "n": n}


NO_MODEL = "none (no chat model: MiniLM retrieval only)"
"""What the summary says produced a method's rows when it called no chat model (``language-planner-retrieval``)."""


def summarise(records: Sequence[Mapping], cases: str = "planning-v1", model: str | None = None,
              methods: Sequence[str] | None = None) -> dict:
    """``{"benchmark", "cases", "model", "methods": {m: {"short", "long", "all", "errors", "model"}}, "per_case"}``.

    `records` are the runner's; an episode that raised is left out of the rates and listed in ``per_case``
    with its error.
    """
    per_case, by_method = [], {}
    for rec in records:
        res = rec.get("result")
        if res is None:
            method, _, cid = str(rec["id"]).partition("/")
            per_case.append({"method": method, "id": cid, "kind": None, "internal_error": rec.get("error")})
            by_method.setdefault(method, [])
            continue
        per_case.append(res)
        by_method.setdefault(res["method"], []).append(res)
    order = list(methods) if methods else list(by_method)
    out_methods = {}
    for m in order:
        rows = by_method.get(m, [])
        entry = {k: _block([r for r in rows if r["kind"] == k]) for k in KINDS}
        entry["all"] = _block(rows)
        entry["errors"] = {k: sum(k in r["errors"] for r in rows) for k in ERROR_KINDS}
        entry["model"] = next((r["model"] for r in rows if r.get("model")), NO_MODEL)
        out_methods[m] = entry
    return {"benchmark": "planning-v1", "cases": cases, "model": model or NO_MODEL, "methods": out_methods,
            "faults": fault_report([r for r in per_case if "internal_error" not in r]), "per_case": per_case}


def fault_report(results: Sequence[Mapping]) -> dict:
    """What the injected faults did: how many fired by kind, each failed case named with the faults it met,
    and the requests lost (failed with no reason given: neither an error nor a failed step's reason)."""
    fired: dict[str, int] = {}
    failures, lost = [], []
    for r in results:
        kinds = [f["kind"] for f in r.get("faults") or []]
        for k in kinds:
            fired[k] = fired.get(k, 0) + 1
        if r.get("success"):
            continue
        reason = r.get("error") or next((st.get("reason") for st in r.get("steps") or [] if not st.get("ok")
                                         and st.get("reason")), None)
        unmet = [g.get("predicate") for g in r.get("goals_checked") or [] if not g.get("met")]
        name = f"{r.get('method')}/{r.get('id')}"
        if not reason and unmet:
            reason = "goals the robot believed met were not: " + ", ".join(map(str, unmet))
        if not reason:
            lost.append(name)
        failures.append(f"{name}: {reason or 'no reason given'}" + (f" [faults: {', '.join(kinds)}]" if kinds else ""))
    return {"fired": fired, "failures": failures, "lost": lost}


def table(summary: Mapping) -> str:
    """The paper's layout: one row per method, ESR(a) / ESR(b) / SSL (%) for short and long, then the errors."""
    lines = [f"cases: {summary.get('cases')}   model: {summary.get('model')}",
             "| method | short ESR(a) | short ESR(b) | short SSL | n | long ESR(a) | long ESR(b) | long SSL | n |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for m, e in summary["methods"].items():
        cells = []
        for k in KINDS:
            b = e[k]
            cells += [f"{100 * b['esr_a']:.1f}", f"{100 * b['esr_b']:.1f}", f"{100 * b['ssl']:.1f}", str(b["n"])]
        name = m if e.get("model", NO_MODEL) == NO_MODEL else f"{m} ({e['model']})"
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    for m, (s, lo) in ((m, (v["short"], v["long"])) for m, v in PAPER.items()):
        lines.append(f"| paper: {m} | {s[0]:.1f} | {s[1]:.1f} | {s[2]:.1f} | 20 | {lo[0]:.1f} | {lo[1]:.1f} | "
                     f"{lo[2]:.1f} | 20 |")
    lines += ["", "| method | " + " | ".join(ERROR_KINDS) + " | tokens/case |",
              "|---|" + "---:|" * (len(ERROR_KINDS) + 1)]
    for m, e in summary["methods"].items():
        toks = [r.get("tokens") for r in summary.get("per_case", []) if r.get("method") == m and r.get("tokens") is not None]
        tok = f"{sum(toks) / len(toks):.0f}" if toks else "-"
        lines.append(f"| {m} | " + " | ".join(str(e["errors"][k]) for k in ERROR_KINDS) + f" | {tok} |")
    f = summary.get("faults") or {}
    if f.get("fired"):
        lines += ["", "faults fired: " + ", ".join(f"{k} {n}" for k, n in sorted(f["fired"].items()))
                  + f"; requests lost: {len(f.get('lost') or [])}"]
        lines += [f"- {x}" for x in f.get("failures") or []]
    return "\n".join(lines)


def plot(summary: Mapping, path, with_paper: bool = True) -> str:
    """A grouped bar chart in the style of the paper's figure: ESR(a), ESR(b), SSL (%) per method, short and long
    side by side; the paper's rows (hatched) next to the measured ones. Returns the path written (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [(f"{m} (n={e['short']['n']}+{e['long']['n']})",
             {k: (100 * e[k]["esr_a"], 100 * e[k]["esr_b"], 100 * e[k]["ssl"]) for k in KINDS}, False)
            for m, e in summary["methods"].items()]
    if with_paper:
        rows += [(f"{m} (paper)", v, True) for m, v in PAPER.items()]
    metrics = ("ESR(a)", "ESR(b)", "SSL")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    colors = plt.get_cmap("tab10")
    width = 0.8 / max(1, len(rows))
    for ax, kind in zip(axes, KINDS):
        for j, (name, vals, paper) in enumerate(rows):
            xs = [i + (j - (len(rows) - 1) / 2) * width for i in range(len(metrics))]
            ax.bar(xs, vals[kind], width, label=name, color=colors(j % 10), edgecolor="black", linewidth=0.5,
                   hatch="//" if paper else None, alpha=0.75 if paper else 1.0)
        ax.set_xticks(range(len(metrics)), metrics)
        ax.set_title(f"{kind} instructions")
        ax.set_ylim(0, 105)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("%")
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return str(path)


# ---------------------------------------------------------------- the planning-v1 benchmark (meia.eval.registry)
PACKAGED = "planning-v1"
DEFAULT_METHODS = "meia,meia-no-mem,language-planner-retrieval"
_MEMORY: dict = {}


def cases_path(cases: str):
    """The file of `cases`: ``planning-v1`` (packaged), another packaged set name, or a path."""
    from pathlib import Path

    import meia.data

    if cases == PACKAGED or cases in ("instructions", "heldout"):
        return Path(meia.data.__file__).parent / "cases" / f"{cases}.jsonl"
    return Path(cases)


def load_cases(cases: str) -> list[dict]:
    """The cases of `cases` as dicts; a missing file or a bad line is `BadInput` naming it."""
    from meia.common.inputs import check_json_lines
    from meia.data.cases import read_cases

    if not isinstance(cases, str) or not cases.strip():
        raise BadInput("--cases must name a cases file (JSON Lines) or planning-v1")
    path = cases_path(cases)
    check_json_lines(path, "cases file")  # a regular UTF-8 file, not too deep, not empty
    rows = read_cases(path)
    for _, _, error in rows:
        if error is not None:
            raise BadInput(f"--cases {cases}: {error}")
    return [c.to_dict() for _, c, _ in rows]


def interleave(rows: list[dict]) -> list[dict]:
    """Cases with the kinds alternating (short, long, short, ...), each kind in file order: the first n are balanced."""
    by_kind = {k: [r for r in rows if r["kind"] == k] for k in KINDS}
    out = []
    for i in range(max(len(v) for v in by_kind.values())):
        out += [by_kind[k][i] for k in KINDS if i < len(by_kind[k])]
    return out


def planning_episodes(cases: str = PACKAGED, methods=DEFAULT_METHODS, model: str = "builtin",
                      base_url: str | None = None, seed: int = 0, n: int | None = None,
                      nomem_viewpoints: int = 6, samples: int = 1, faults: str = "none") -> list[dict]:
    """One episode per (method, case); cases with kinds alternating (`interleave`), `n` takes the first n of them.
    Ids are ``method/case-id``; episodes are ordered by case, then method."""
    from meia import baselines

    names = baselines.parse_methods(methods)
    if not isinstance(model, str) or not model.strip():
        raise BadInput("--model must be a model string such as builtin or openai:<model>")
    chat = not model.strip().lower().startswith("builtin")
    for m in names:
        if baselines.get(m).needs_chat_model and not chat:
            raise BadInput(f"method {m} needs a chat model: give --model openai:<model> [--base-url URL]")
    if base_url and not chat:
        raise BadInput("--base-url is for openai:<model> backends; the builtin reasoner runs offline")
    if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
        raise BadInput(f"option n must be a positive integer, got {n!r}")
    from meia.sim.faults import parse_faults

    parse_faults(faults)  # a bad spec is refused before anything runs
    rows = interleave(load_cases(cases))
    rows = rows if n is None else rows[:n]
    return [{"id": f"{m}/{c['id']}", "method": m, "case": c} for c in rows for m in names]


def model_from_config(config: dict, rates=None, seed: int = 0, log=None):
    """The configured model; with `rates` (model faults of `meia.sim.faults`) the faults are in place."""
    from meia.models.faults import with_faults

    spec = config.get("model") or "builtin"
    if spec.strip().lower().startswith("builtin"):
        return with_faults(spec, rates or {}, seed, log)
    kwargs = {"api_key_env": "OPENAI_API_KEY", "timeout": float(config.get("timeout", 120.0)), "retry_timeouts": True}
    if config.get("base_url"):
        kwargs.update(base_url=config["base_url"], allow_no_key=True)
    return with_faults(spec, rates or {}, seed, log, **kwargs)


def fault_seed(case_id: str, seed: int) -> int:
    """The fault stream's seed of one case: the same case and seed always meet the same faults."""
    import zlib

    return zlib.crc32(f"{case_id}/{seed}".encode())


def explored_memory(seed: int):
    """The explored memory of the cafe of `seed` (once per process; on disk in the exploration cache)."""
    if seed not in _MEMORY:
        from meia.eval.gym_env import cached_memory

        _MEMORY[seed] = cached_memory(seed)[0]
    return _MEMORY[seed]


def run_method(method: str, case: dict, config: dict, model=None) -> dict:
    """One method on one case in a fresh physics world from the case's setup; graded and scored."""
    import copy
    import time

    from meia import baselines
    from meia.eval.scoring import grade
    from meia.sim.world import CafeWorld

    from meia.sim.faults import install, model_rates

    entry = baselines.get(method)
    seed = int(config.get("seed", 0))
    memory = copy.deepcopy(explored_memory(seed)) if entry.uses_memory else None
    spec = config.get("faults") or "none"
    model_log: list = []
    own_model = model is None
    model = model_from_config(config, model_rates(spec), fault_seed(case["id"], seed), model_log) if own_model else model
    t0 = time.perf_counter()
    try:
        with CafeWorld(seed) as world:
            world.set_up(case.get("setup") or {})
            world_faults = install(world, spec, fault_seed(case["id"], seed))
            table = (case.get("context") or {}).get("guest_table")
            if table is not None:
                world.check_table(table)
            ctx = {"model": model, "seed": seed, "nomem_viewpoints": int(config.get("nomem_viewpoints", 6)),
                   "samples": int(config.get("samples", 1))}
            out = entry.function()(world.robot_io(), memory, case["instruction"], table, ctx)
            graded = grade(world, case["goals"])
            fired = [*(world_faults.log if world_faults else []), *model_log]
    finally:
        if own_model:
            model.close()
    met = [g["met"] for g in graded]
    steps = out["steps"]
    score = score_run(case, steps, [s["ok"] for s in steps], met, l_p=max(int(out["plan_length"]), len(steps)))
    return {"method": method, "id": case["id"], "kind": case["kind"], "cases": config.get("cases"),
            "model": model.name if entry.needs_chat_model or method.startswith("meia") else None,
            "success": all(met), "goals_met": sum(met), "goals_total": len(met), "goals_checked": graded,
            "ssl": round(score["ssl"], 4), "l_g": score["l_g"], "l_p": score["l_p"], "l_c": score["l_c"],
            "redundant": score["redundant"], "errors": case_errors(out["validator_errors"], score, met),
            "validator_errors": out["validator_errors"][:8], "tokens": out.get("tokens"),
            "steps": steps, "plan": out["plan"], "error": out.get("error"), "extra": out.get("extra") or {},
            "seconds": round(time.perf_counter() - t0, 2), "faults": fired}


def planning_episode(episode: dict, config: dict) -> dict:
    return run_method(episode["method"], episode["case"], config)


def rescore(result: dict, case: Mapping) -> dict:
    """`result` with SSL, l_c, the redundant steps and the error kinds computed again from its recorded physical
    outcome (steps, their ok flags, the graded goals, l_p): the summary always applies the current metric."""
    steps = result.get("steps") or []
    met = [g["met"] for g in result.get("goals_checked") or []]
    if not met:
        return result
    score = score_run(case, steps, [bool(s.get("ok")) for s in steps], met, l_p=result.get("l_p"),
                      l_g=result.get("l_g"))
    return {**result, "ssl": round(score["ssl"], 4), "l_c": score["l_c"], "redundant": score["redundant"],
            "errors": case_errors(result.get("validator_errors") or [], score, met)}


def planning_summary(records: Sequence[Mapping]) -> dict:
    records = [dict(r) for r in records]
    by_set: dict = {}
    for r in records:
        res = r.get("result")
        if res and res.get("cases"):
            if res["cases"] not in by_set:
                try:
                    by_set[res["cases"]] = {c["id"]: c for c in load_cases(res["cases"])}
                except BadInput:
                    by_set[res["cases"]] = {}
            case = by_set[res["cases"]].get(res["id"])
            if case is not None:
                r["result"] = rescore(res, case)
    done = [r["result"] for r in records if r.get("result")]
    cases = done[0]["cases"] if done else None
    model = next((r["model"] for r in done if r.get("model")), None)
    methods = list(dict.fromkeys(str(r["id"]).partition("/")[0] for r in records))
    return summarise(records, cases, model, methods)


_model = model_from_config  # the name other modules used before it was public
