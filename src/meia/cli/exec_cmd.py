"""``meia exec --plan FILE``: validate a plan and carry it out in the cafe."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput


def read_json_file(path: Path, what: str):
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise BadInput(f"cannot read {what} {str(path)!r}: {exc.strerror or exc}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise BadInput(f"{what} {str(path)!r} is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None


def load_plan(path: Path) -> dict:
    plan = read_json_file(path, "plan file")
    if not isinstance(plan, dict):
        raise BadInput(f"plan file {str(path)!r} must hold an object with 'steps'")
    extra = set(plan) - {"setup", "context", "steps", "goals"}
    if extra:
        raise BadInput(f"plan file {str(path)!r} has unknown key(s) {', '.join(sorted(extra))} (allowed: setup, context, steps, goals)")
    if not isinstance(plan.get("steps"), list):
        raise BadInput(f"plan file {str(path)!r} needs a list 'steps'")
    if not isinstance(plan.get("goals", []), list):
        raise BadInput(f"plan file {str(path)!r}: 'goals' must be a list")
    return plan


def prepare_world(seed: int, memory_dir: Path | None, setup: dict | None):
    """A world with `setup` applied and the robot's memory (loaded, or built by exploring)."""
    from meia.eval.cases import memory_for
    from meia.sim.layout import check_seed
    from meia.sim.world import CafeWorld

    check_seed(seed)
    world = CafeWorld(seed)
    try:
        world.set_up(setup or {})
        memory = memory_for(world, memory_dir)
    except Exception:
        world.close()
        raise
    return world, memory


@app.command("exec")
def exec_(
    plan: Path = typer.Option(..., "--plan", help="plan file: {setup, context, steps, goals}"),
    seed: int = typer.Option(0, help="world seed"),
    memory: Path = typer.Option(None, "--memory", help="a saved memory folder (from meia explore) instead of exploring"),
    force: bool = typer.Option(False, "--force", help="execute even when the validator rejects the plan"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Validate a plan against the symbolic domain and execute it in the physics world."""
    from meia.agent.instruct import belief_state
    from meia.control.executor import Executor
    from meia.eval.scoring import grade, world_cross_check

    p = load_plan(plan)
    world, mem = prepare_world(seed, memory, p.get("setup"))
    with world:
        ex = Executor(world.robot_io(), mem, cross_check=world_cross_check(world))
        ex.note_request()
        # the plan's goals are what was reported (a dirty table, a spill): the robot's belief adds them
        state = belief_state(ex.perceived(), p.get("goals", []))
        rep = ex.run(p["steps"], p.get("goals", []), force=force, state=state)
        graded = grade(world, p.get("goals", []))
    out = {"model": "none (given plan)", **rep.to_dict(), "goals": [{**g, "believed_met": b["believed_met"]}
                                                                     for g, b in zip(graded, rep.goals)],
           "goals_met": sum(g["met"] for g in graded)}

    def human(d):
        v = d["validation"]
        typer.echo(f"validation: {'valid' if v['valid'] else 'INVALID'}")
        for e in v["errors"]:
            typer.echo(f"  step {e['step']}: {e['type']}: {e['detail']}")
        for i, s in enumerate(d["steps"]):
            typer.echo(f"  {i}: {s['skill']}: {'ok' if s['ok'] else 'FAILED: ' + s['reason']}")
        if not d["executed"]:
            typer.echo("not executed (use --force to run an invalid plan)")
        typer.echo(f"goals met {d['goals_met']}/{d['goals_total']}, path {d['path_cm']} cm")

    emit(out, as_json, human)
