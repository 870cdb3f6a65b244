"""``meia demo``: the main job (for now: the cafe seen from the robot's cameras)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import typer

from meia.cli import app, emit

TOUR = (
    ("door", (2.0, 1.0, math.pi / 2)),
    ("dining_room", (6.5, 4.6, 0.0)),
    ("bar", (4.5, 11.6, math.pi / 2)),
    ("ac_panel", (19.3, 6.4, 0.0)),
)


@app.command()
def demo(
    out: Path = typer.Option(Path("out/demo"), help="output folder"),
    seed: int = typer.Option(0, help="world seed"),
    width: int = typer.Option(320, help="image width"),
    height: int = typer.Option(240, help="image height"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Build the cafe, drive the robot round it and write what its cameras see."""
    from meia.cli.world_cmds import world_info
    from meia.sim.layout import check_seed
    from meia.sim.render import save_observation
    from meia.sim.world import CafeWorld

    check_seed(seed)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    world = CafeWorld(seed)
    build_s = time.perf_counter() - t0
    stops = []
    with world:
        world.robot.say("Hello! I am the cafe robot. Let me look around.")
        for name, pose in TOUR:
            res = world.move_robot(*pose)
            files = []
            for cam in ("head", "chest", "waist"):
                files += save_observation(world.robot.observe(cam, width, height), out, f"{name}_{cam}")
            stops.append({"stop": name, "reached": res.ok, "reason": res.reason, "pose": world.robot.pose, "files": files})
        # devices: lights off and curtains closed, seen from the dining room
        world.move_robot(*TOUR[1][1])
        world.devices.set_lights("off")
        world.devices.set_curtains("closed")
        save_observation(world.robot.observe("head", width, height), out, "dining_room_lights_off_curtains_closed")
        summary = {
            "model": "none (world tour; no planning)",
            "world": world_info(world),
            "build_seconds": round(build_s, 3),
            "stops": stops,
            "path_m": round(world.robot.path_length_m, 3),
            "speech": world.robot.speech_log,
            "devices": world.devices.state(),
        }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))

    def human(s):
        typer.echo(f"cafe: {s['world']['objects']} objects, built in {s['build_seconds']} s")
        for st in s["stops"]:
            typer.echo(f"  {st['stop']}: {'reached' if st['reached'] else 'not reached: ' + st['reason']}, {len(st['files'])} images")
        typer.echo(f"wrote {out}/summary.json and the images")

    emit(summary, as_json, human)
