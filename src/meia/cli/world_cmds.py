"""``meia info`` and ``meia demo``."""

from __future__ import annotations

import json
import time
from pathlib import Path

import typer

from meia.cli import app, emit


def world_info(world) -> dict:
    from meia.sim.catalogue import ADDABLE
    from meia.sim.robot import BODY_JOINTS, HAND_JOINTS
    from meia.sim.types import MODALITIES

    cats = {}
    for o in world.objects.values():
        cats[o.category] = cats.get(o.category, 0) + 1
    return {
        "categories": len(cats),
        "category_counts": dict(sorted(cats.items())),
        "objects": len(world.objects),
        "addable_categories": len(ADDABLE),
        "tables": world.table_names(),
        "table_seats": {n: t.seats for n, t in world.tables.items()},
        "stations": world.stations(),
        "robot": {
            "body_joints": len(BODY_JOINTS),
            "hand_joints": len(HAND_JOINTS),
            "body_joint_names": list(BODY_JOINTS),
            "hand_joint_names": list(HAND_JOINTS),
            "cameras": {cam: list(mods) for cam, mods in MODALITIES.items()},
        },
        "seed": world.seed,
    }


@app.command()
def info(
    seed: int = typer.Option(0, help="world seed"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Describe the default cafe and the robot."""
    from meia.common.inputs import check_seed
    from meia.sim.world import CafeWorld

    check_seed(seed)
    with CafeWorld(seed) as world:
        data = world_info(world)

    def human(d):
        typer.echo(f"cafe: {d['objects']} objects in {d['categories']} categories; {d['addable_categories']} addable categories")
        seats = d["table_seats"]
        typer.echo("tables: " + ", ".join(f"{t} ({seats[t]} seats)" for t in d["tables"]))
        typer.echo(f"stations: {', '.join(d['stations'])}")
        r = d["robot"]
        typer.echo(f"robot: {r['body_joints']} torso/arm joints, {r['hand_joints']} hand joints")
        for cam, mods in r["cameras"].items():
            typer.echo(f"  {cam} camera: {', '.join(mods)}")

    emit(data, as_json, human)
