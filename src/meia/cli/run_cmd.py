"""``meia run``: understand, plan, check and execute one instruction, or a file of instruction cases.

    meia run "Could I get a latte here? It's too bright." --table table_3 [--model M] [--json]
    meia run --cases cases.jsonl [--model M] [--memory DIR] [--json]

One instruction: the robot explores the cafe (or loads ``--memory``), then `InstructionAgent`
handles the words; ``--out DIR`` gets ``transcript.jsonl`` (every model call, secrets redacted) and
``result.json``. Cases (DESIGN section 4, one JSON object a line): the memory is built once (or
loaded) and deep-copied per case; each case runs in a fresh ``CafeWorld(seed)`` with its ``setup``
and is scored on its own gold ``goals`` in the world. A case that cannot be read (bad JSON, unknown
key, bad setup) is reported with its error and the rest still run; such cases are counted in
``cases_invalid`` and left out of ESR(a) (cases with all goals met / cases run) and ESR(b) (goals met
/ goals of the cases run); a case that crashes inside the agent counts as run and failed, with the
error in its row. With ``--base-url`` and no key in ``--api-key-env`` the placeholder key "none" is
sent (local servers such as vLLM, Ollama or llama.cpp need none). The model string is reported as
the backend names it (``builtin`` for the offline reasoner, which is not an LLM).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput

def build_model(spec: str, base_url: str | None, api_key_env: str, timeout: float):
    """The `ChatModel` for `spec`; LLM settings are refused for the builtin reasoner."""
    from meia.models import make_model

    backend = spec.strip().partition(":")[0].lower() if isinstance(spec, str) else ""
    if backend == "builtin":
        if base_url:
            raise BadInput("--base-url is for openai:<model> backends; the builtin reasoner runs offline")
        return make_model(spec)
    kwargs = {"api_key_env": api_key_env, "timeout": timeout}
    if base_url:
        kwargs["base_url"] = base_url
    if backend == "openai" and base_url:
        kwargs["allow_no_key"] = True
    return make_model(spec, **kwargs)


def read_cases(path: Path) -> list[tuple[int, dict | None, str | None]]:
    """(line number, case dict or None, error or None) for every non-empty line, parsed by the one case
    model (`meia.data.cases`); an unreadable file is `BadInput`."""
    from meia.data.cases import read_cases as parse_file

    rows = parse_file(path)
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    out = []
    for n, case, error in rows:
        if case is not None:
            out.append((n, case.to_dict(), error))
            continue
        try:  # a bad case keeps its id in the report when it has one
            raw = json.loads(lines[n - 1])
            raw = {"id": raw["id"]} if isinstance(raw, dict) and isinstance(raw.get("id"), str) else None
        except (json.JSONDecodeError, IndexError):
            raw = None
        out.append((n, raw, error))
    return out


def run_cases(path: Path, model, summary_model, memory_dir, seed: int, transcript, max_replans: int,
              send_image: bool, limit: int | None, quiet: bool) -> dict:
    from meia.eval.cases import memory_for, run_cases as run_rows
    from meia.sim.world import CafeWorld

    rows = read_cases(path)
    if limit is not None:
        rows = rows[:limit]
    with CafeWorld(seed) as world:
        memory = memory_for(world, memory_dir)
    progress = None

    def advance(_row):
        if progress is not None:
            progress.advance(task)

    if not quiet and sys.stderr.isatty():
        from rich.console import Console
        from rich.progress import Progress

        progress = Progress(transient=True, console=Console(stderr=True))
        progress.start()
        task = progress.add_task("cases", total=len(rows))
    try:
        result = run_rows(rows, model, summary_model, memory, seed, transcript, max_replans, send_image, advance)
    finally:
        if progress is not None:
            progress.stop()
    return {**result, "cases_file": str(path)}


def _step_text(step: dict) -> str:
    args = ", ".join(f"{k}={v}" for k, v in (step.get("args") or {}).items())
    return f"{step.get('skill')}({args})"


@app.command("run")
def run(
    instruction: str = typer.Argument(None, help="what the guest says (omit with --cases)"),
    table: str = typer.Option(None, "--table", help="the speaking guest's table ('here', 'my table')"),
    model: str = typer.Option("builtin", "--model", help="builtin (offline reasoner) or openai:<model>"),
    summary_model: str = typer.Option(None, "--summary-model", help="a separate model for the dialogue summary"),
    base_url: str = typer.Option(None, "--base-url", help="OpenAI-compatible server, e.g. http://127.0.0.1:8000/v1"),
    api_key_env: str = typer.Option("OPENAI_API_KEY", "--api-key-env", help="environment variable holding the API key"),
    timeout: float = typer.Option(60.0, "--timeout", help="seconds to wait for one model reply"),
    memory: Path = typer.Option(None, "--memory", help="a saved memory folder (from meia explore) instead of exploring"),
    seed: int = typer.Option(0, help="world seed"),
    out: Path = typer.Option(None, "--out", help="folder for transcript.jsonl and result.json"),
    cases: Path = typer.Option(None, "--cases", help="a .jsonl file of instruction cases to run"),
    limit: int = typer.Option(None, "--limit", help="run only the first N cases"),
    max_replans: int = typer.Option(2, "--max-replans", help="re-planning rounds after an execution failure"),
    no_image: bool = typer.Option(False, "--no-image", help="do not send the floor plan image to the planner"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Plan and execute one instruction, or run a file of instruction cases and report ESR."""
    from meia.sim.layout import check_seed
    from meia.models.transcript import Transcript

    if cases is None and instruction is None:
        raise BadInput("give an INSTRUCTION (what the guest says) or --cases FILE.jsonl")
    if cases is not None and instruction is not None:
        raise BadInput("give either an INSTRUCTION or --cases, not both")
    if cases is not None and table is not None:
        raise BadInput("--table is for one INSTRUCTION; each case names its guest table in 'context'")
    if instruction is not None and not instruction.strip():
        raise BadInput("the instruction is empty: say what the guest wants")
    if limit is not None and limit < 1:
        raise BadInput(f"bad --limit {limit}: must be >= 1")
    if max_replans < 0:
        raise BadInput(f"bad --max-replans {max_replans}: must be >= 0")
    if timeout <= 0:
        raise BadInput(f"bad --timeout {timeout}: must be > 0")
    check_seed(seed)
    if cases is not None:
        read_cases(cases)  # an unreadable file is bad input before anything is built
    chat = build_model(model, base_url, api_key_env, timeout)
    summary_chat = build_model(summary_model, base_url, api_key_env, timeout) if summary_model else None
    transcript = Transcript(Path(out) / "transcript.jsonl" if out is not None else None)
    if cases is not None:
        result = run_cases(cases, chat, summary_chat, memory, seed, transcript, max_replans, not no_image, limit, as_json)
    else:
        result = run_one(instruction, table, chat, summary_chat, memory, seed, transcript, max_replans, not no_image)
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    emit(result, as_json, _human_cases if cases is not None else _human_one)


def run_one(instruction, table, chat, summary_chat, memory_dir, seed, transcript, max_replans, send_image) -> dict:
    """One free instruction: no goals are written for it, so the result says what the robot
    understood and what it believes it did; the simulator's check of the understood goals is
    reported beside it, labelled as such (it is not a grade of understanding)."""
    from meia.agent.instruct import InstructionAgent
    from meia.eval.cases import memory_for
    from meia.eval.scoring import grade
    from meia.sim.world import CafeWorld

    with CafeWorld(seed) as world:
        if table is not None:
            world.check_table(table)
        mem = memory_for(world, memory_dir)
        agent = InstructionAgent(chat, world.robot_io(), mem, transcript, max_replans, summary_model=summary_chat,
                                 send_floor_plan=send_image)
        res = agent.handle(instruction, table)
        res["understood_goals_in_world"] = grade(world, res["goals"])
        return res


def _human_one(r: dict) -> None:
    typer.echo(f"model: {r['model']}" + (f" (summary: {r['summary_model']})" if r["summary_model"] != r["model"] else ""))
    typer.echo("understood: " + (", ".join(json.dumps(g) for g in r["goals"]) or "nothing"))
    if r["unknown"]:
        typer.echo("not understood: " + "; ".join(r["unknown"]))
    for a in r["attempts"]:
        state = "valid" if a["valid"] else "REJECTED"
        parse = f", parse error: {a['parse_error']}" if a["parse_error"] else ""
        typer.echo(f"attempt {a['attempt']} ({a['kind']}): {state}{parse}")
        for p in a.get("problems", [])[:5]:
            typer.echo(f"    {p}")
    typer.echo("plan:")
    for i, s in enumerate(r["plan"]):
        typer.echo(f"  {i}: {_step_text(s)}")
    typer.echo("executed:")
    for s in r["steps"]:
        typer.echo(f"  [{s['attempt']}] {s['skill']}: {'ok' if s['ok'] else 'FAILED: ' + s['reason']}")
    typer.echo(f"goals the robot sees met: {r['goals_believed']}/{len(r['goals'])}"
               f" ({'done' if r['believed_success'] else 'not done'}, as the robot judges it)")
    world = r.get("understood_goals_in_world") or []
    if world:
        typer.echo(f"understood goals met in the simulator: {sum(g['met'] for g in world)}/{len(world)}")
    if r["error"]:
        typer.echo(f"error: {r['error']}")


def _human_cases(r: dict) -> None:
    typer.echo(f"model: {r['model']}")
    for c in r["cases"]:
        mark = "ok  " if c["success"] else "FAIL"
        typer.echo(f"  {mark} {c['id']}: goals {c['goals_met']}/{c['goals_total']}, {len(c['plan'])} steps"
                   + (f" - {c['error']}" if c["error"] else ""))
    typer.echo(f"ESR(a) {r['esr_a']:.3f}  ESR(b) {r['esr_b']:.3f}  over {r['cases_run']} cases"
               + (f" ({r['cases_invalid']} invalid)" if r["cases_invalid"] else ""))
