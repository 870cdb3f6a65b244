"""``meia explore``: build the Multimodal Environment Memory by frontier exploration."""

from __future__ import annotations

import json
import time
from pathlib import Path

import typer

from meia.cli import app, emit


def explore_world(world, memory=None, max_viewpoints: int = 40, progress=None):
    """`meia.eval.cases.explore_world` (re-exported for callers; imported when used)."""
    from meia.eval.cases import explore_world as explore

    return explore(world, memory, max_viewpoints=max_viewpoints, progress=progress)


@app.command()
def explore(
    seed: int = typer.Option(0, help="world seed"),
    out: Path = typer.Option(Path("out/explore"), help="output folder for floor_plan.png, floor_plan_labeled.png, memory.json"),
    max_viewpoints: int = typer.Option(40, help="bound on viewpoints after the first look"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Explore the cafe from the door and build MEM; score it against the simulator's ground truth."""
    from meia.common.inputs import atomic_write_text, check_out_dir
    from meia.errors import BadInput
    from meia.common.inputs import check_seed

    check_seed(seed)
    if max_viewpoints < 0:
        raise BadInput(f"bad --max-viewpoints {max_viewpoints}: must be >= 0")
    check_out_dir(out)  # before exploring, not after
    import numpy as np

    from meia.eval.memory_eval import score_memory
    from meia.sim.world import CafeWorld

    from meia.control.explore import explore_progress

    t0 = time.perf_counter()
    with CafeWorld(seed) as world:
        # a progress bar on stderr when stdout is a terminal; none under --json or when piped
        with explore_progress(max_viewpoints, enabled=False if as_json else None) as progress:
            memory, rep = explore_world(world, max_viewpoints=max_viewpoints, progress=progress)
        _save_whole(memory, Path(out))
        score = score_memory(world, memory)
    result = {
        "model": "builtin frontier explorer (no LLM)",
        "seed": seed,
        "objects_found": score["objects_found"],
        "key_objects_found": score["key_objects_found"],
        "key_objects_total": score["key_objects_total"],
        "key_objects_missing": score["key_objects_missing"],
        "median_error_m": score["median_error_m"],
        "p90_error_m": score["p90_error_m"],
        "paper_estimator": score["paper_estimator"],
        "coverage": score["coverage"],
        "occupancy_iou": score["occupancy_iou"],
        "frames": rep.frames,
        "viewpoints": rep.viewpoints,
        "path_m": round(rep.path_m, 2),
        "update_ms_median": round(float(np.median(memory.update_ms)), 2) if memory.update_ms else None,
        "seconds": round(time.perf_counter() - t0, 2),
        "out": str(out),
    }
    atomic_write_text(Path(out) / "explore.json", json.dumps(result, indent=2))

    def human(r):
        typer.echo(f"explored {r['viewpoints']} viewpoints, {r['frames']} frames, {r['path_m']} m in {r['seconds']} s")
        typer.echo(f"objects found: {r['objects_found']}; key objects {r['key_objects_found']}/{r['key_objects_total']}")
        typer.echo(f"position error: median {r['median_error_m']} m, p90 {r['p90_error_m']} m "
                   f"(paper's single-pixel estimator: {r['paper_estimator']['median_error_m']} / {r['paper_estimator']['p90_error_m']})")
        typer.echo(f"coverage {r['coverage']}, occupancy IoU {r['occupancy_iou']}, update {r['update_ms_median']} ms/frame")
        typer.echo(f"wrote {out}/floor_plan.png, floor_plan_labeled.png, memory.json, cloud.ply")

    emit(result, as_json, human)


def _save_whole(memory, out: Path) -> None:
    """`memory.save` into a hidden folder inside `out`, then each file renamed into place (whole files only)."""
    import os
    import shutil
    import tempfile

    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".explore-", dir=out))
    try:
        memory.save(tmp)
        memory.image.save_point_cloud(tmp / "cloud.ply")  # the fused cloud, for Open3D's viewer / MeshLab
        for f in sorted(tmp.iterdir()):
            os.replace(f, out / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
