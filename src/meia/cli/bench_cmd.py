"""``meia bench ID``: run (or resume) a registered benchmark and print its table.

    meia bench oracle-v1 --opt n=200 --workers 2
    meia bench cases-v1 --opt case_set=heldout --results out/heldout.jsonl [--scheduler tcp://127.0.0.1:8786]

Results go to ``--results`` (JSON Lines, one line per finished episode; a rerun resumes). The results
file is checked before anything runs (a folder, an unwritable place, a file another run or benchmark
wrote: exit 2, the file untouched); SIGINT/SIGTERM stop the run with exit code 130/143 after every
finished episode is in the file.
"""

from __future__ import annotations

import json
from pathlib import Path

import typer

from meia.cli import app, emit
from meia.errors import BadInput


def _options(pairs: list[str]) -> dict:
    """``key=value`` pairs; a value is JSON when it parses as JSON (no NaN/Infinity), else a string."""
    from meia.common.inputs import check_depth

    out = {}
    for p in pairs or []:
        key, sep, value = p.partition("=")
        if not sep or not key.strip():
            raise BadInput(f"bad --opt {p!r}: use key=value")
        key = key.strip()
        if key in out:
            raise BadInput(f"--opt {key} is given twice")
        check_depth(value, f"--opt {key}")
        try:
            out[key] = json.loads(value, parse_constant=_not_a_number)
        except ValueError:
            out[key] = value
    return out


def _not_a_number(name: str):
    raise ValueError(name)


@app.command()
def bench(
    benchmark: str = typer.Argument(..., help="benchmark id, e.g. oracle-v1 or cases-v1 (see --list)"),
    results: Path = typer.Option(None, "--results", help="results file (JSON Lines); default out/bench/<id>.jsonl"),
    opt: list[str] = typer.Option(None, "--opt", help="benchmark option key=value (repeatable)"),
    workers: int = typer.Option(1, "--workers", help="parallel processes on this machine"),
    scheduler: str = typer.Option(None, "--scheduler", help="a Dask distributed scheduler address tcp://host:port"),
    as_json: bool = typer.Option(False, "--json", help="print JSON"),
    dataset: Path = typer.Option(None, "--dataset", help="eqa: a dataset file (default: the packaged eqa-v1)"),
    scenes: int = typer.Option(None, "--scenes", help="eqa: the first K scenes (default 6, the paper's protocol)"),
    mode: str = typer.Option(None, "--mode", help="eqa: single, multi or single,multi"),
    ablations: bool = typer.Option(False, "--ablations", help="eqa: also run w/o MEM, ELM, EIM (single-round)"),
    model: str = typer.Option(None, "--model", help="eqa, planning: builtin or openai:<model>"),
    cases: str = typer.Option(None, "--cases", help="planning: a cases file (JSON Lines) or planning-v1 (default)"),
    methods: str = typer.Option(None, "--methods", help="planning: comma-separated methods of meia.baselines"),
    base_url: str = typer.Option(None, "--base-url", help="planning, eqa, subtasks, pipeline: an OpenAI-compatible server for openai:<model>"),
    plot: Path = typer.Option(None, "--plot", help="planning: the bar plot PNG (default: next to the results file)"),
    trials: int = typer.Option(None, "--trials", help="subtasks: trials per sub-task (default 50, the paper's)"),
    rounds: int = typer.Option(None, "--rounds", help="pipeline: rounds (default 20, the paper's)"),
    split: str = typer.Option(None, "--split", help="pipeline: guest phrasings, train or heldout"),
    faults: str = typer.Option(None, "--faults", help="planning, pipeline: none, default or kind=p,... (meia.sim.faults)"),
) -> None:
    """Run a registered benchmark; print the table in the paper's layout (``meia bench eqa --scenes 6``)."""
    from meia.eval import registry

    if benchmark == "list":
        emit({"benchmarks": registry.ids()}, as_json, lambda d: typer.echo("\n".join(d["benchmarks"])))
        return
    from meia.common.inputs import check_out_file

    bench_ = registry.get(benchmark)
    if workers < 1:
        raise BadInput(f"bad --workers {workers}: must be >= 1")
    if scheduler is not None and not scheduler.strip():
        raise BadInput("bad --scheduler '': give a Dask scheduler address like tcp://127.0.0.1:8786")
    flags = {k: v for k, v in {"dataset": str(dataset) if dataset is not None else None, "scenes": scenes,
                                "mode": mode, "ablations": ablations or None, "model": model, "cases": cases,
                                "methods": methods, "base_url": base_url, "trials": trials, "rounds": rounds,
                                "split": split, "faults": faults}.items() if v is not None}
    for name, value in (("--trials", trials), ("--rounds", rounds)):
        if value is not None and value < 1:
            raise BadInput(f"bad {name} {value}: must be >= 1")
    given = _options(opt)
    for k in set(given) & set(flags):
        raise BadInput(f"--{k} and --opt {k}=... both given: use one")
    options = bench_.options(**given, **flags)
    path = results or Path("out/bench") / f"{bench_.id}.jsonl"
    check_out_file(path)  # before any episode is built or run
    path.parent.mkdir(parents=True, exist_ok=True)
    if bench_.name == "planning":
        plot = check_out_file(plot or path.with_suffix(".png"), "--plot file")
    records, summary = bench_.run(path, workers=workers, scheduler=scheduler, progress=not as_json, **options)
    if bench_.name == "planning":  # --json prints the planning table's own shape (issue 10)
        from meia.eval.planning import plot as bar_plot

        bar_plot(summary, plot)
        emit(summary, as_json, lambda d: typer.echo(bench_.table(d) + f"\nplot: {plot}\nresults: {path}"))
        return
    if bench_.name in ("subtasks", "pipeline", "injection"):  # --json prints the issue-12 layout: the summary itself
        emit(summary, as_json, lambda d: typer.echo(bench_.table(d) + f"\nresults: {path}"))
        return
    out = {"benchmark": bench_.id, "results": str(path), "summary": summary}
    emit(out, as_json, lambda d: typer.echo(bench_.table(d["summary"])))
