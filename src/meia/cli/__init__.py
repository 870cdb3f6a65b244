"""The ``meia`` command (DESIGN section 8).

Exit codes: 0 on success, 2 on bad input (one line on stderr, no traceback),
1 on an internal error.
"""

from __future__ import annotations

import json
import sys

import typer

try:  # typer >= 0.24 vendors click
    from typer._click import exceptions as _cx
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as _cx

from meia.errors import BadInput, DependencyMissing

app = typer.Typer(add_completion=False, no_args_is_help=True, help="MEIA: a multimodal embodied agent in a simulated cafe.")


@app.callback()
def _root() -> None:
    """MEIA: a multimodal embodied agent in a simulated cafe."""


def emit(data, as_json: bool, human=None) -> None:
    """Print `data` as JSON (``--json``) or through `human(data)` for people."""
    if as_json:
        sys.stdout.write(json.dumps(data, indent=2, default=_jsonable) + "\n")
    elif human is not None:
        human(data)
    else:
        sys.stdout.write(json.dumps(data, indent=2, default=_jsonable) + "\n")
    sys.stdout.flush()


def _jsonable(v):
    import numpy as np

    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


def _register() -> None:
    from meia.cli import bench_cmd, dataset_cmd, demo_cmd, exec_cmd, explore_cmd, run_cmd, world_cmds  # noqa: F401,PLC0415


def main(argv=None) -> int:
    """Entry point: runs the typer app and maps errors to exit codes."""
    _register()
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        argv = ["--help"]
    try:
        app(args=argv, standalone_mode=False, prog_name="meia")
    except BadInput as exc:
        sys.stderr.write(f"error: {_one_line(exc)}\n")
        return 2
    except DependencyMissing as exc:
        sys.stderr.write(f"error: {_one_line(exc)}\n")
        return 2
    except typer.Abort:
        sys.stderr.write("error: aborted\n")
        return 1
    except typer.Exit as exc:
        return exc.exit_code
    except _cx.UsageError as exc:
        sys.stderr.write(f"error: {_one_line(exc.format_message())}\n")
        return 2
    except _cx.ClickException as exc:
        sys.stderr.write(f"error: {_one_line(exc.format_message())}\n")
        return exc.exit_code
    return 0


def _one_line(exc) -> str:
    return " ".join(str(exc).split())


def run() -> None:  # pragma: no cover - console script
    sys.exit(main())
