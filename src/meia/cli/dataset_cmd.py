"""``meia dataset eqa``: write the EQA dataset (DESIGN section 6) and check it.

    meia dataset eqa --out eqa.json                     # 70 scenes, 1,050 questions, seed 0 (= the packaged eqa-v1)
    meia dataset eqa --out small.json --scenes 4 --seed 3 --json
    meia dataset eqa --out fast.json --no-visibility     # skip the rendering check (~1 s a scene)
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput

dataset_app = typer.Typer(no_args_is_help=True, help="Write the datasets (EQA).")
app.add_typer(dataset_app, name="dataset")


@dataset_app.command("eqa")
def eqa(
    out: Path = typer.Option(..., "--out", help="file to write (JSON)"),
    scenes: int = typer.Option(70, "--scenes", help="number of scenes (15 questions each)"),
    seed: int = typer.Option(0, "--seed", help="dataset seed (scene i has seed 1000 * seed + i)"),
    visibility: bool = typer.Option(True, "--visibility/--no-visibility",
                                    help="record that every object is visible from where the robot can stand (renders)"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Generate the EQA dataset (seeded), check answers, uniqueness and balance, and write it."""
    from meia.common.inputs import check_out_file

    if out.exists() and out.is_dir():
        raise BadInput(f"--out {out} is a directory; give a file name")
    check_out_file(out, "--out file")  # an unwritable place is bad input before any scene is built
    from meia.eqa.dataset import NAME, check_dataset, generate_dataset, write_dataset
    from meia.eqa.visibility import record_visibility, visibility_summary

    t0 = time.perf_counter()
    data = generate_dataset(scenes, seed)
    vis_summary = None
    if visibility:
        data["visibility"] = record_visibility(data, progress=None if as_json else _progress())
        vis_summary = visibility_summary(data["visibility"])
    report = check_dataset(data, require_visibility=visibility)
    partial = out.with_name(f".{out.name}.partial")  # written whole: a temporary file, then renamed
    try:
        write_dataset(data, partial)
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)
    result = {
        "dataset": NAME, "out": str(out), "seed": seed,
        "scenes": report["counts"]["scenes"], "questions": report["counts"]["questions"],
        "by_type": report["counts"]["by_type"], "by_template": report["counts"]["by_template"],
        "balance": report["balance"], "checks_ok": report["ok"], "problems": report["problems"][:20],
        "visibility": vis_summary, "seconds": round(time.perf_counter() - t0, 1),
    }

    def human(r):
        typer.echo(f"wrote {r['out']}: {r['scenes']} scenes, {r['questions']} questions "
                   f"({', '.join(f'{k} {v}' for k, v in r['by_type'].items())}) in {r['seconds']} s")
        for t, b in r["balance"].items():
            typer.echo(f"  {t:<16} yes {b['yes']:>4}  no {b['no']:>4}  ({b['share_yes']:.0%} yes)")
        if r["visibility"]:
            v = r["visibility"]
            typer.echo(f"  visibility: {v['visible']}/{v['objects']} objects seen from a reachable pose "
                       f"(fewest {v['min_pixels_seen']} px, median {v['median_pixels']} px); "
                       f"largest settle drift {v['max_settle_mm']} mm")
        typer.echo("  checks: " + ("all passed" if r["checks_ok"] else f"{len(report['problems'])} problems"))
        for p in r["problems"]:
            typer.echo(f"    {p}")

    emit(result, as_json, human)
    if not report["ok"]:
        sys.stderr.write(f"error: the dataset failed {len(report['problems'])} checks, first: {report['problems'][0]}\n")
        raise typer.Exit(1)


def _progress():
    if not sys.stderr.isatty():
        return None
    from rich.progress import Progress  # noqa: PLC0415

    bar = Progress(transient=True)
    task = {}

    def step(done, total):
        if not task:
            bar.start()
            task["id"] = bar.add_task("visibility", total=total)
        bar.update(task["id"], completed=done)
        if done >= total:
            bar.stop()

    return step


@dataset_app.command("planning")
def planning(
    n: int = typer.Option(..., "--n", help="number of cases (even indices short, odd long)"),
    seed: int = typer.Option(0, "--seed", help="generator seed (case i depends only on seed and i)"),
    out: Path = typer.Option(None, "--out", help="file to write (JSON Lines); default: print the cases"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
) -> None:
    """Generate instruction-planning cases from the domain, worded from the template-and-paraphrase bank."""
    from meia.common.inputs import check_out_file

    if n < 1:
        raise BadInput(f"bad --n {n}: must be >= 1")
    if seed < 0:
        raise BadInput(f"bad --seed {seed}: must be >= 0")
    if out is not None:
        if out.exists() and out.is_dir():
            raise BadInput(f"--out {out} is a directory; give a file name")
        check_out_file(out, "--out file")
    from meia.data.planning_gen import generate_cases, write_cases

    cases = generate_cases(n, seed)
    if out is not None:
        write_cases(cases, out)
    result = {"dataset": "planning", "seed": seed, "n": len(cases), "out": None if out is None else str(out),
              "short": sum(c["kind"] == "short" for c in cases), "long": sum(c["kind"] == "long" for c in cases),
              "cases": cases}

    def human(r):
        if r["out"]:
            typer.echo(f"wrote {r['out']}: {r['n']} cases ({r['short']} short, {r['long']} long), seed {r['seed']}")
        else:
            import json as _json

            for c in r["cases"]:
                typer.echo(_json.dumps(c))

    emit(result, as_json, human)
