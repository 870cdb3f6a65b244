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

Every argument, input file and the ``--out`` folder is checked before anything is built (exit 2, one
line, an earlier run's files in ``--out`` untouched). With ``--out`` the transcript and, for cases, one
line per finished case (``cases.jsonl``) grow under hidden ``.partial`` names and are renamed into
place when the run ends; ``result.json`` is written whole. A model that cannot be reached, refuses the
key or keeps timing out ends the run with exit code 1 and one line on stderr; ``result.json`` then has
``"failure"`` (cases: the cases finished before it). SIGINT/SIGTERM: exit 130/143, ``result.json`` with
``"interrupted"`` and the cases that finished.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.cli.outputs import RunFolder, failures, watched
from meia.errors import BadInput, Interrupted, ModelFailure

def build_model(spec: str, base_url: str | None, api_key_env: str, timeout: float, retries: int | None = None):
    """The `ChatModel` for `spec`; LLM settings are refused for the builtin reasoner."""
    from meia.common.inputs import check_seconds
    from meia.models import make_model

    check_seconds(timeout, "--timeout")
    if retries is not None and (isinstance(retries, bool) or not isinstance(retries, int) or retries < 0):
        raise BadInput(f"bad --retries {retries!r}: must be an integer >= 0")
    backend = spec.strip().partition(":")[0].lower() if isinstance(spec, str) else ""
    if backend == "builtin":
        if base_url:
            raise BadInput("--base-url is for openai:<model> backends; the builtin reasoner runs offline")
        return make_model(spec)
    kwargs = {"api_key_env": api_key_env, "timeout": timeout}
    if base_url:
        kwargs["base_url"] = base_url
    if backend == "openai":
        kwargs["retry_timeouts"] = True  # a model that keeps timing out fails after its retries
        if retries is not None:
            kwargs["max_retries"] = retries
        if base_url:
            kwargs["allow_no_key"] = True
    return make_model(spec, **kwargs)


def read_cases(path: Path) -> list[tuple[int, dict | None, str | None]]:
    """(line number, case dict or None, error or None) for every non-empty line, parsed by the one case
    model (`meia.data.cases`) after the checked read (`meia.common.inputs`: a regular UTF-8 file within
    the size limit, no line nested too deeply); an unreadable file, or one where no line is a valid case,
    is `BadInput`."""
    from meia.common.inputs import check_json_lines
    from meia.data.cases import read_cases as parse_file

    lines = check_json_lines(path, "cases file")
    rows = parse_file(path)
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
    if not any(error is None for _, _, error in out):
        first = next(error for _, _, error in out)
        raise BadInput(f"no line of cases file {str(path)!r} is a valid case ({len(out)} line(s); {first})")
    return out


def run_cases(rows, model, summary_model, memory_dir, seed: int, transcript, max_replans: int,
              send_image: bool, quiet: bool, folder: RunFolder, path: Path) -> dict:
    """Run the parsed `rows`; each finished case is appended to ``cases.jsonl`` at once. A fatal model
    error stops the run (`ModelFailure`) and SIGINT/SIGTERM (`Interrupted`) too, after `result.json` got
    the cases that finished."""
    from meia.eval.cases import memory_for, run_cases as run_rows, summarise
    from meia.sim.world import CafeWorld

    with CafeWorld(seed) as world:
        memory = memory_for(world, memory_dir)
    progress = None
    finished: list[dict] = []

    def advance(row):
        finished.append(row)
        folder.append("cases.jsonl", row)
        if progress is not None:
            progress.advance(task)
        failure = failures(model, summary_model)
        if failure:
            raise ModelFailure(f"{failure}; stopped after {len(finished)} of {len(rows)} case(s)")

    if not quiet and sys.stderr.isatty():
        from rich.console import Console
        from rich.progress import Progress

        progress = Progress(transient=True, console=Console(stderr=True))
        progress.start()
        task = progress.add_task("cases", total=len(rows))
    try:
        result = run_rows(rows, model, summary_model, memory, seed, transcript, max_replans, send_image, advance)
    except (ModelFailure, Interrupted) as exc:
        partial = {**summarise(finished, model, summary_model), "cases_file": str(path),
                   "cases_not_run": len(rows) - len(finished)}
        if isinstance(exc, ModelFailure):
            partial["failure"] = str(exc)
        else:
            partial["interrupted"] = exc.name
        folder.write_json("result.json", partial)
        raise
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
    retries: int = typer.Option(None, "--retries", help="retries of a failed model call (default: the backend's, 3)"),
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
    from meia.common.inputs import check_instruction, check_memory_dir, check_seed

    if cases is None and instruction is None:
        raise BadInput("give an INSTRUCTION (what the guest says) or --cases FILE.jsonl")
    if cases is not None and instruction is not None:
        raise BadInput("give either an INSTRUCTION or --cases, not both")
    if cases is not None and table is not None:
        raise BadInput("--table is for one INSTRUCTION; each case names its guest table in 'context'")
    if instruction is not None:
        check_instruction(instruction)
    if limit is not None and limit < 1:
        raise BadInput(f"bad --limit {limit}: must be >= 1")
    if max_replans < 0:
        raise BadInput(f"bad --max-replans {max_replans}: must be >= 0")
    check_seed(seed)
    if table is not None:
        from meia.data.cases import case_domain

        case_domain().require_table(table, "--table")
    rows = read_cases(cases) if cases is not None else None  # an unreadable file is bad input before anything is built
    if rows is not None and limit is not None:
        rows = rows[:limit]
    if memory is not None:
        check_memory_dir(memory)
    folder = RunFolder(out)
    chat = watched(build_model(model, base_url, api_key_env, timeout, retries))
    summary_chat = watched(build_model(summary_model, base_url, api_key_env, timeout, retries)) if summary_model else None

    from meia.models.transcript import Transcript

    folder.open()
    transcript = Transcript(folder.partial("transcript.jsonl"))
    if rows is not None:
        folder.partial("cases.jsonl")
    try:
        if rows is not None:
            result = run_cases(rows, chat, summary_chat, memory, seed, transcript, max_replans, not no_image,
                               as_json, folder, cases)
        else:
            try:
                result = run_one(instruction, table, chat, summary_chat, memory, seed, transcript, max_replans,
                                 not no_image)
            except Interrupted as exc:
                folder.write_json("result.json", {"instruction": instruction, "guest_table": table,
                                                  "model": chat.name, "interrupted": exc.name})
                raise
    except BadInput:
        folder.discard()
        raise
    except BaseException:
        folder.finish()
        raise
    failure = failures(chat, summary_chat) if rows is None else None
    if failure:
        result["failure"] = failure
    folder.write_json("result.json", result)
    folder.finish()
    if failure:
        raise ModelFailure(failure)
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
