"""``meia demo``: the main job, the closed-loop cafe pipeline for a few rounds, with a report.

The robot explores the cafe (or loads ``--memory``), then for each round waits near the door, greets a
group of guests, guides them to a table that suits them, talks with them (asking when something is
unclear), plans and carries out what they asked for while anomalies turn up, answers their questions
about the space, and sees them off. Each round is graded on the scenario's own goals
(`meia.eval.pipeline`). Everything lands in the output folder: the memory and floor plans, the round
records, the model transcript, camera frames, ``report.md`` and the self-contained ``report.html``.
The library behind it is `meia.eval.demo`.
"""

from __future__ import annotations

import json
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput, ModelFailure

MAX_ROUNDS = 20


@app.command()
def demo(
    out: Path = typer.Option(Path("out/demo"), help="output folder"),
    rounds: int = typer.Option(3, help=f"rounds of guests (1..{MAX_ROUNDS})"),
    seed: int = typer.Option(0, help="scenario seed (rounds and scene)"),
    split: str = typer.Option("train", help="guest phrasings: train or heldout"),
    profiles: Path = typer.Option(None, "--profiles", help="a guest-profile file (default: the packaged one)"),
    memory: Path = typer.Option(None, "--memory", help="a saved memory folder to use instead of exploring"),
    model: str = typer.Option("builtin", help="model: builtin (offline) or openai:<model>"),
    base_url: str = typer.Option(None, "--base-url", help="OpenAI-compatible server for openai:<model>"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Explore the cafe, then run rounds of the closed-loop pipeline with guests; write report.html."""
    from meia.cli.outputs import failures, watched
    from meia.cli.run_cmd import build_model
    from meia.common.inputs import atomic_write_text, check_out_dir, check_seed

    check_seed(seed)
    if not 1 <= rounds <= MAX_ROUNDS:
        raise BadInput(f"bad --rounds {rounds}: choose 1..{MAX_ROUNDS}")
    if split not in ("train", "heldout"):
        raise BadInput(f"bad --split {split!r}: use train or heldout")
    from meia.data.guests import load_profiles

    load_profiles(profiles)  # a missing or malformed file is bad input, before anything runs
    if memory is not None and not (memory / "memory.json").is_file():
        raise BadInput(f"bad --memory {str(memory)!r}: no memory.json there (write one with meia explore --out DIR)")
    check_out_dir(out)
    chat = watched(build_model(model, base_url, "OPENAI_API_KEY", 60.0))
    from meia.eval.demo import run_demo

    out.mkdir(parents=True, exist_ok=True)
    summary, records = run_demo(out, chat, rounds, seed, split, profiles, memory)
    failure = failures(chat)
    if failure:  # the model could not be reached, refused the key or kept timing out: the summary says so
        summary["failure"] = failure
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
        raise ModelFailure(failure)

    def human(s):
        typer.echo(f"model: {s['model']}")
        e = s["explore"]
        if "loaded_from" in e:
            typer.echo(f"memory: loaded from {e['loaded_from']}")
        else:
            typer.echo(f"explored: {e.get('key_objects_found')}/{e.get('key_objects_total')} tables and stations, "
                       f"median error {e.get('median_error_m')} m, coverage {e.get('coverage')} "
                       f"({e.get('frames')} frames, {e.get('seconds')} s)")
        for r in records:
            typer.echo(f"round {r['round']} ({r['id']}): {len(r['group'])} guest(s), wish {r['wish'] or 'none'} "
                       f"-> {r['table']}")
            for p in r["plans"]:
                typer.echo(f"  \"{p['request']}\": {' -> '.join(_step(x) for x in p['steps']) or '(no plan)'}")
            typer.echo(f"  {'done' if r['success'] else 'FAILED: ' + '; '.join(r['failures'])} "
                       f"(needs {r['needs_met']}/{r['needs_total']}, questions {r['questions_correct']}/"
                       f"{r['questions_total']}, anomalies {r['anomalies_handled']}/{r['anomalies_total']}, "
                       f"{r['seconds']} s, {r['path_m']} m)")
        typer.echo(f"ESR {s['esr']} over {s['rounds']} rounds; report: {s['report_html']}")

    emit(summary, as_json, human)


def _step(s: dict) -> str:
    args = ",".join(str(v) for v in (s.get("args") or {}).values())
    return f"{s['skill']}({args})" + ("" if s.get("ok") else " FAILED")
