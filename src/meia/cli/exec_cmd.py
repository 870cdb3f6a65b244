"""``meia exec --plan FILE``: validate a plan and carry it out in the cafe.

The plan file is ``{"setup", "context", "steps", "goals"}`` (only ``steps`` is required), read through
`meia.common.inputs.load_plan`: `setup`, `context` and `goals` must be what a case may hold
(`meia.data.cases`), each step an object; whether its skill and names make sense is the validator's
judgement, reported (and not executed unless ``--force``), not bad input.
"""

from __future__ import annotations

from pathlib import Path

import typer

from meia.cli import app, emit


def load_plan(path: Path) -> dict:
    """The plan file through the one checked path (`meia.common.inputs.load_plan`: UTF-8, size, depth, the
    plan model with `setup`, `context` and `goals` as a case has them)."""
    from meia.common.inputs import load_plan as checked

    return checked(path)


def prepare_world(seed: int, memory_dir: Path | None, setup: dict | None):
    """A world with `setup` applied and the robot's memory (loaded, or built by exploring)."""
    from meia.eval.cases import memory_for
    from meia.common.inputs import check_seed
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
    from meia.common.inputs import check_memory_dir, check_seed

    check_seed(seed)
    p = load_plan(plan)
    if memory is not None:
        check_memory_dir(memory)
    from meia.agent.instruct import belief_state
    from meia.control.executor import Executor
    from meia.eval.scoring import grade, world_cross_check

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
