"""The ``meia`` command (DESIGN section 8; the contract in docs/cli_contract.md).

Exit codes: 0 on success; 2 on bad input (one line on stderr, no traceback, nothing written);
1 on an internal error or a model that cannot be reached, refuses the key or keeps timing out
(one line on stderr; a result file being written records the failure); 130 on SIGINT (Ctrl-C)
and 143 on SIGTERM, after saving what finished. Set ``MEIA_DEBUG=1`` to see the traceback of
an internal error.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
from contextlib import contextmanager

import typer

try:  # typer >= 0.24 vendors click
    from typer._click import exceptions as _cx
except ImportError:  # pragma: no cover - older typer on top of click
    from click import exceptions as _cx

from meia.errors import BadInput, DependencyMissing, Interrupted, MeiaError, ModelFailure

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
    from meia.cli import ask_cmd, bench_cmd, dataset_cmd, demo_cmd, exec_cmd, explore_cmd, run_cmd, world_cmds  # noqa: F401,PLC0415


def main(argv=None) -> int:
    """Entry point: runs the typer app and maps errors to exit codes (see the module docstring)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        argv = ["--help"]
    with _signals():
        try:
            from meia.common.inputs import check_argv

            check_argv(argv)
            _register()
            app(args=argv, standalone_mode=False, prog_name="meia")
        except Interrupted as exc:
            return _interrupted(exc.name, exc.code)
        except KeyboardInterrupt:
            return _interrupted("SIGINT", 130)
        except (BadInput, DependencyMissing) as exc:
            return _fail(2, exc)
        except ModelFailure as exc:
            return _fail(1, exc)
        except typer.Abort as exc:
            if isinstance(exc.__context__, KeyboardInterrupt):
                return _interrupted("SIGINT", 130)
            return _fail(1, "aborted")
        except typer.Exit as exc:
            return exc.exit_code
        except _cx.UsageError as exc:
            return _fail(2, exc.format_message())
        except _cx.ClickException as exc:
            return _fail(exc.exit_code, exc.format_message())
        except MeiaError as exc:
            return _fail(1, exc)
        except Exception as exc:  # noqa: BLE001 - the contract: one line, no traceback
            if os.environ.get("MEIA_DEBUG"):
                raise
            return _fail(1, f"internal error: {type(exc).__name__}: {exc} (MEIA_DEBUG=1 shows the traceback)")
    return 0


def _fail(code: int, what) -> int:
    sys.stderr.write(f"error: {_safe(_one_line(what))}\n")
    sys.stderr.flush()
    return code


def _interrupted(name: str, code: int) -> int:
    sys.stderr.write(f"interrupted by {name}: what finished is saved\n")
    sys.stderr.flush()
    return code


def _safe(text: str) -> str:
    """`text` with registered secrets and key-like environment values redacted."""
    try:
        if "meia.models.base" in sys.modules:  # secrets are registered there (importing it costs numpy)
            return sys.modules["meia.models.base"].redact_obj(text)
        for name, value in os.environ.items():
            if any(w in name.upper() for w in ("KEY", "TOKEN", "SECRET")) and len(value) >= 8 and value in text:
                text = text.replace(value, "[REDACTED]")
        return text
    except Exception:  # noqa: BLE001 - never fail while reporting a failure
        return text


@contextmanager
def _signals():
    """SIGINT and SIGTERM raise `Interrupted` (once; a repeated signal during the clean stop is ignored,
    a third one ends the process at once)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    count = [0]

    def handler(signum, frame):
        count[0] += 1
        if count[0] == 1:
            raise Interrupted(signum)
        if count[0] >= 3:
            os._exit(128 + signum)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _one_line(exc) -> str:
    return " ".join(str(exc).split())


def run() -> None:  # pragma: no cover - console script
    sys.exit(main())
