"""The one checked path for what users hand the ``meia`` command: input files, output places, argv text.

Every input file (plan, cases, memory folder) is read by `read_text`: it must be a regular file, at most
`max_bytes` long (read with a bound, so ``/dev/zero`` or a huge file cannot fill memory) and UTF-8; JSON is
decoded by `load_json` / `json_lines` after `check_depth` (a document nested 100,000 deep is refused before
the decoder recurses) and without ``NaN``/``Infinity``; a schema is checked by the pydantic models
(`meia.data.cases.Case`, `PlanFile` here) with the first problem as one line. Output folders and files are
checked by `check_out_dir` / `check_out_file` before any work starts (a regular file where a folder is
expected, a path under ``/proc``, a read-only place), and written by `atomic_write_text` (a temporary file in
the same folder, then ``os.replace``), so an interrupted run never leaves a half-written result. Every
failure is `BadInput` with one line naming the path and what is wrong.

    >>> from meia.common.inputs import check_depth
    >>> check_depth('{"a": [1, [2]]}', "x")
    3
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import tempfile
from pathlib import Path
from typing import Any, Iterable

from meia.errors import BadInput

MAX_DEPTH = 64
"""Deepest nesting of arrays/objects accepted in an input JSON document (a plan or case needs 4)."""

MiB = 1 << 20
LIMITS = {"plan file": 4 * MiB, "cases file": 64 * MiB, "memory file": 1024 * MiB}
"""Size limits in bytes by what the file is (`read_text` takes another `max_bytes` too)."""

MAX_INSTRUCTION_CHARS = 4000
"""Longest instruction (what a guest says) taken on the command line."""

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)
_BRACKET = re.compile(r"[\[\]{}]")


def _show(path) -> str:
    return repr(str(path))


# ------------------------------------------------------------------------------------- reading files
def read_text(path, what: str, max_bytes: int | None = None) -> str:
    """The UTF-8 text of the regular file `path`; `BadInput` if it is missing, not a file, too big or not UTF-8."""
    limit = LIMITS.get(what, 64 * MiB) if max_bytes is None else int(max_bytes)
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise BadInput(f"cannot read {what} {_show(p)}: no such file") from None
    except OSError as exc:
        raise BadInput(f"cannot read {what} {_show(p)}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise BadInput(f"cannot read {what} {_show(p)}: it is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise BadInput(f"cannot read {what} {_show(p)}: not a regular file")
    if st.st_size > limit:
        raise BadInput(f"{what} {_show(p)} is too large ({st.st_size} bytes; the limit is {limit} bytes)")
    try:
        with open(p, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise BadInput(f"cannot read {what} {_show(p)}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise BadInput(f"{what} {_show(p)} is too large (more than {limit} bytes)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise BadInput(f"{what} {_show(p)} is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}, "
                       f"line {line}); save it as UTF-8") from None
    return text[1:] if text.startswith("\ufeff") else text


def check_depth(text: str, what: str, limit: int = MAX_DEPTH) -> int:
    """The nesting depth of the JSON text `text`; `BadInput` beyond `limit` (checked without recursion)."""
    depth = deepest = 0
    for m in _BRACKET.finditer(_STRING.sub('""', text) if '"' in text else text):
        if m.group() in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > limit:
                    raise BadInput(f"{what} is nested too deeply (more than {limit} levels of arrays/objects)")
        else:
            depth -= 1
    return deepest


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


def parse_json(text: str, what: str, limit: int = MAX_DEPTH):
    """Decode one JSON document (depth-checked, no NaN/Infinity); `BadInput` naming line and column."""
    check_depth(text, what, limit)
    if not text.strip():
        raise BadInput(f"{what} is empty (expected a JSON document)")
    try:
        return json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise BadInput(f"{what} is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
    except ValueError as exc:
        raise BadInput(f"{what} is not valid JSON: {exc}") from None
    except RecursionError:  # pragma: no cover - check_depth refuses this first
        raise BadInput(f"{what} is nested too deeply") from None


def load_json(path, what: str, max_bytes: int | None = None):
    """`read_text` then `parse_json` of one file."""
    return parse_json(read_text(path, what, max_bytes), f"{what} {_show(path)}")


def check_json_lines(path, what: str = "cases file", max_bytes: int | None = None) -> list[str]:
    """The lines of a JSON Lines file, read by `read_text`; a line nested too deeply is `BadInput` (the
    decoder would recurse on it), the rest is left to the caller's per-line reader. A file without any
    non-blank line is `BadInput`."""
    lines = read_text(path, what, max_bytes).splitlines()
    for n, line in enumerate(lines, 1):
        check_depth(line, f"{what} {_show(path)} line {n}")
    if not any(line.strip() for line in lines):
        raise BadInput(f"{what} {_show(path)} is empty (expected one JSON object a line)")
    return lines


def check_memory_dir(path) -> Path:
    """A saved memory folder (from ``meia explore``): a folder with a readable, well-formed ``memory.json``."""
    p = Path(path)
    if not p.exists():
        raise BadInput(f"memory folder {_show(p)} does not exist (save one with: meia explore --out DIR)")
    if not p.is_dir():
        raise BadInput(f"memory folder {_show(p)} is not a folder (give the folder meia explore --out wrote)")
    data = load_json(p / "memory.json", "memory file")
    if not isinstance(data, dict):
        raise BadInput(f"memory file {_show(p / 'memory.json')} is not a meia memory file (not a JSON object)")
    return p


# ------------------------------------------------------------------------------------- the plan file
def _case_context(tables: Iterable[str] | None) -> dict:
    from meia.data.cases import case_domain

    return {"tables": tuple(case_domain(tables).tables)}


def _plan_model():
    from pydantic import BaseModel, ConfigDict

    from meia.data.cases import CaseGoal, Context, Setup

    class PlanFile(BaseModel):
        """``meia exec --plan FILE``: ``{"setup", "context", "steps", "goals"}`` (only ``steps`` required)."""

        model_config = ConfigDict(extra="forbid", strict=True)
        setup: Setup = Setup()
        context: Context = Context()
        steps: list[dict[str, Any]]  # each an object; skills, arguments and names are the validator's to judge
        goals: list[CaseGoal] = []

    return PlanFile


_PLAN = None


def plan_model():
    """The pydantic model of a plan file (built on first use: it imports the case model and the domain)."""
    global _PLAN
    if _PLAN is None:
        _PLAN = _plan_model()
    return _PLAN


def load_plan(path, tables: Iterable[str] | None = None) -> dict:
    """A plan file as ``{"setup": {...}, "context": {...}, "steps": [...], "goals": [...]}`` (keys the file
    left out are filled with empty values); `BadInput` naming the first problem."""
    from pydantic import ValidationError

    from meia.data.cases import error_line

    data = load_json(path, "plan file")
    where = f"plan file {_show(path)}"
    if not isinstance(data, dict):
        raise BadInput(f"{where} must hold a JSON object {{setup, context, steps, goals}}, got {type(data).__name__}")
    try:
        plan = plan_model().model_validate(data, context=_case_context(tables))
    except ValidationError as exc:
        raise BadInput(f"{where}: {error_line(exc)}") from None
    except BadInput as exc:
        raise BadInput(f"{where}: {' '.join(str(exc).split())}") from None
    return {"setup": plan.setup.to_dict(), "context": plan.context.model_dump(exclude_none=True),
            "steps": [dict(s) for s in plan.steps], "goals": [g.to_dict() for g in plan.goals]}


# ------------------------------------------------------------------------------------- outputs
def _nearest_existing(p: Path) -> Path:
    p = Path(os.path.abspath(p))
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    return p


def _probe(folder: Path, what: str, target: Path) -> None:
    """Create and remove a file in `folder` (the honest test that a run could write there)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".meia-probe-", dir=folder)
    except OSError as exc:
        raise BadInput(f"cannot write {what} {_show(target)}: {exc.strerror or exc} (in {_show(folder)})") from None
    os.close(fd)
    os.unlink(name)


def check_out_dir(path, what: str = "output folder") -> Path:
    """`path` can be (or become) a folder this run writes to; nothing is created. `BadInput` otherwise."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise BadInput(f"{what} {_show(p)} exists and is not a folder; give a folder path")
    base = _nearest_existing(p)
    if not base.is_dir():
        raise BadInput(f"{what} {_show(p)} cannot be created: {_show(base)} is not a folder")
    _probe(base, what, p)
    return p


def check_out_file(path, what: str = "results file") -> Path:
    """`path` can be (or become) a regular file this run writes to; an existing file is not changed."""
    p = Path(path)
    if p.exists():
        if p.is_dir():
            raise BadInput(f"{what} {_show(p)} is a folder; give a file path")
        if not p.is_file():
            raise BadInput(f"{what} {_show(p)} is not a regular file")
        try:
            with open(p, "ab"):
                pass
        except OSError as exc:
            raise BadInput(f"cannot write {what} {_show(p)}: {exc.strerror or exc}") from None
    base = _nearest_existing(p.parent if str(p.parent) else Path("."))
    if not base.is_dir():
        raise BadInput(f"{what} {_show(p)} cannot be created: {_show(base)} is not a folder")
    _probe(base, what, p)
    return p


def atomic_write_text(path, text: str) -> None:
    """Write `text` to `path` through a temporary file in the same folder and ``os.replace``."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _umask() -> int:
    old = os.umask(0o022)
    os.umask(old)
    return old


def append_line(path, obj) -> None:
    """Append one JSON line with a single ``write`` (a kill leaves at most a torn last line)."""
    data = (json.dumps(obj, separators=(",", ":"), default=str) + "\n").encode("utf-8")
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, data)
    finally:
        os.close(fd)


# ------------------------------------------------------------------------------------- argv text and numbers
def check_argv(argv: Iterable[str]) -> None:
    """Every command-line argument must be text: bytes that are not UTF-8 arrive surrogate-escaped."""
    for k, arg in enumerate(argv, 1):
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError as exc:
            bad = arg[exc.start]
            byte = f"0x{ord(bad) - 0xDC00:02x}" if 0xDC80 <= ord(bad) <= 0xDCFF else repr(bad)
            raise BadInput(f"command-line argument {k} is not UTF-8 text (byte {byte} at character {exc.start}); "
                           "write it in UTF-8") from None


def check_instruction(text: str) -> str:
    if not text.strip():
        raise BadInput("the instruction is empty: say what the guest wants")
    if len(text) > MAX_INSTRUCTION_CHARS:
        raise BadInput(f"the instruction is too long ({len(text)} characters; the limit is {MAX_INSTRUCTION_CHARS})")
    return text


def check_seed(seed) -> int:
    """A world seed: an integer in [0, 2**32) (the simulator's `check_seed`, without importing it)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0 or seed >= 2**32:
        raise BadInput(f"bad seed {seed!r}: expected an integer in [0, 2**32)")
    return seed


def check_seconds(value: float, flag: str) -> float:
    """A time-out in seconds: finite and > 0."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value <= 0:
        raise BadInput(f"bad {flag} {value!r}: must be a finite number of seconds > 0")
    return float(value)


__all__ = ["LIMITS", "MAX_DEPTH", "MAX_INSTRUCTION_CHARS", "append_line", "atomic_write_text", "check_argv",
           "check_depth", "check_instruction", "check_json_lines", "check_memory_dir", "check_out_dir",
           "check_out_file", "check_seconds", "check_seed", "load_json", "load_plan", "parse_json", "plan_model", "read_text"]
