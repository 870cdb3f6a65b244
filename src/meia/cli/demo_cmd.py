"""``meia demo``: the main job. The robot explores the cafe, then serves rounds of guest requests.

Each round sets up the cafe (a mess, a device state), a guest at a table says what they want in
everyday words, and the agent summarises, plans, validates and carries the plan out in the
physics world. Everything lands in the output folder: the floor plans and memory from
exploration, each round's plan and step results, the model transcript, camera images and a
Markdown report; each round is graded on the goals written for it (`meia/data/demo_rounds.json`).
The library behind it is `meia.eval.demo`. (Guests arriving and seating guidance are not part of
the demo yet.)
"""

from __future__ import annotations

import json
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput, ModelFailure


def _rounds() -> tuple:
    from meia.eval.demo import demo_rounds

    return tuple(demo_rounds())


ROUNDS = _rounds()


@app.command()
def demo(
    out: Path = typer.Option(Path("out/demo"), help="output folder"),
    rounds: int = typer.Option(len(ROUNDS), help=f"rounds of guest requests (1..{len(ROUNDS)})"),
    seed: int = typer.Option(0, help="world seed"),
    model: str = typer.Option("builtin", help="model: builtin (offline) or openai:<model>"),
    base_url: str = typer.Option(None, "--base-url", help="OpenAI-compatible server for openai:<model>"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Explore the cafe, then serve rounds of guest requests end to end; write a report."""
    from meia.cli.outputs import failures, watched
    from meia.cli.run_cmd import build_model
    from meia.common.inputs import atomic_write_text, check_out_dir
    from meia.common.inputs import check_seed

    check_seed(seed)
    if not 1 <= rounds <= len(ROUNDS):
        raise BadInput(f"bad --rounds {rounds}: choose 1..{len(ROUNDS)}")
    check_out_dir(out)
    chat = watched(build_model(model, base_url, "OPENAI_API_KEY", 60.0))
    from meia.eval.demo import run_demo

    out.mkdir(parents=True, exist_ok=True)
    summary, results = run_demo(out, chat, rounds, seed)
    failure = failures(chat)
    if failure:  # the model could not be reached, refused the key or kept timing out: the summary says so
        summary["failure"] = failure
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
        raise ModelFailure(failure)

    def human(s):
        typer.echo(f"model: {s['model']}")
        e = s["explore"]
        typer.echo(f"explored: {e['key_objects_found']}/{e['key_objects_total']} tables and stations, "
                   f"median error {e['median_error_m']} m, coverage {e['coverage']} ({e['frames']} frames, {e['seconds']} s)")
        for r in results:
            typer.echo(f"round {r['round']} at {r['table']}: \"{r['guest_says']}\"")
            typer.echo(f"  plan: {' -> '.join(_step(s) for s in (r['plan'] or []))}")
            typer.echo(f"  {'done' if r['success'] else 'FAILED: ' + str(r['error'])} "
                       f"({r['goals_met']}/{r['goals_total']} goals, {r['path_cm']} cm)")
        typer.echo(f"ESR {s['esr']} over {s['rounds']} rounds; report: {s['report']}")

    emit(summary, as_json, human)


def _step(s: dict) -> str:
    args = ",".join(str(v) for v in (s.get("args") or {}).values())
    return f"{s['skill']}({args})"


