"""The episode runner every benchmark uses: resumable JSON Lines results, processes or a Dask cluster.

Contract (what `meia bench` wires)::

    from meia.eval.runner import run_episodes, read_results

    episodes = [{"id": "ep-000", "seed": 0}, {"id": "ep-001", "seed": 1}]   # JSON-able, unique str ids
    records = run_episodes(
        episodes,
        "my.module:episode",          # def episode(episode: dict, config: dict) -> dict (JSON-able)
        "out/results.jsonl",          # appended to, one line per finished episode; resumed on a rerun
        config={"model": "builtin"},  # passed to every call; hashed into the file's header
        benchmark="planning-v1",      # stored in the header: another benchmark's file is refused
        workers=1,                    # N > 1: N spawned processes on this machine
        scheduler=None,               # "tcp://host:port": an existing Dask distributed cluster
        progress=True,                # rich progress bar on stderr when it is a terminal
    )
    # records, in episode order: {"id": ..., "result": {...} | None, "seconds": float
    #                              [, "error": "Type: msg", "traceback": "..."]}
    header, records = read_results("out/results.jsonl", order=[e["id"] for e in episodes])

    # a registered benchmark does all of it: build episodes from options, run, summarise, tabulate
    from meia.eval import registry
    bench = registry.get("oracle-v1")                   # BadInput with a hint for an unknown id
    records, summary = bench.run("out/oracle.jsonl", n=50, workers=2, progress=True)
    print(bench.table(summary))

The results file (JSON Lines): line 1 is a header ``{"meia_results": 1, "benchmark", "episode_fn",
"config_hash", "config", "meia_version"}``; every further line is one finished episode's record,
written with a single ``write`` on an ``O_APPEND`` descriptor, so a kill leaves at most a torn
last line. On the next run a torn (unterminated or unparsable) last line is dropped by truncating
the file before it; a header that does not match this run (benchmark, episode function, config
hash or package version) raises `BadInput`; finished episodes are skipped (error records too,
unless ``retry_errors=True``). The file is locked while a run writes it (where `fcntl` exists).

An episode that raises (an `Exception`) becomes an error record. KeyboardInterrupt, or any other
`BaseException` such as the CLI's `meia.errors.Interrupted` (raised by its SIGINT/SIGTERM handlers),
saves what finished, stops the workers and re-raises; the episodes that were running rerun on resume. A worker process that dies (e.g. a crash inside a native library) or a
lost cluster stops the run with `MeiaError` after saving what finished; a rerun resumes.
SIGTERM is the caller's: a handler that raises (e.g. ``SystemExit(143)``) gets the same clean stop.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import sys
import time
import traceback
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

from meia.errors import BadInput, MeiaError, require

FORMAT = 1

__all__ = ["FORMAT", "config_hash", "load_function", "make_header", "read_results", "run_episodes"]


# ---- pieces --------------------------------------------------------------------------------------
def load_function(spec: str) -> Callable:
    """Import ``"package.module:function"``; `BadInput` naming what is wrong."""
    if not isinstance(spec, str) or spec.count(":") != 1 or not all(spec.split(":")):
        raise BadInput(f"episode function must be given as 'module:function', got {spec!r}")
    module_name, attr = spec.split(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise BadInput(f"cannot import module {module_name!r} of episode function {spec!r}: {exc}") from exc
    fn = module
    for part in attr.split("."):
        fn = getattr(fn, part, None)
        if fn is None:
            raise BadInput(f"module {module_name!r} has no {attr!r} (episode function {spec!r})")
    if not callable(fn):
        raise BadInput(f"episode function {spec!r} is not callable")
    return fn


def _dumps(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def config_hash(config: Mapping) -> str:
    """A short stable hash of a JSON-able config (key order does not matter)."""
    try:
        text = _dumps(config)
    except (TypeError, ValueError) as exc:
        raise BadInput(f"config must be JSON-able: {exc}") from exc
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def make_header(benchmark: str, episode_fn: str, config: Mapping) -> dict:
    from meia import __version__

    return {"meia_results": FORMAT, "benchmark": benchmark, "episode_fn": episode_fn,
            "config_hash": config_hash(config), "config": dict(config), "meia_version": __version__}


def _call_episode(spec: str, episode: dict, config: dict) -> dict:
    """Runs in the worker: one episode -> its record. Exceptions (not KeyboardInterrupt) -> error record."""
    t0 = time.perf_counter()
    try:
        result = load_function(spec)(episode, config)
        if not isinstance(result, dict):
            raise TypeError(f"episode function returned {type(result).__name__}, not a dict")
        _dumps(result)  # not JSON-able -> an error record, not a crash when writing
        record = {"id": episode["id"], "result": result}
    except Exception as exc:  # noqa: BLE001 - recorded, the run goes on
        tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
        record = {"id": episode["id"], "result": None, "error": f"{type(exc).__name__}: {exc}",
                  "traceback": "".join(tb[-3:])[-2000:]}
    record["seconds"] = round(time.perf_counter() - t0, 4)
    return record


def _worker_init() -> None:
    """Workers leave SIGINT to the parent, which saves what finished and then stops them."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


# ---- the results file ----------------------------------------------------------------------------
def _parse(data: bytes, path: Path) -> tuple[dict | None, list[dict], int]:
    """(header, records, length of the valid prefix). A torn last line is left out of the prefix."""
    header, records, pos = None, [], 0
    while pos < len(data):
        nl = data.find(b"\n", pos)
        end = len(data) if nl < 0 else nl + 1
        raw = data[pos:end]
        if raw.strip():
            try:
                obj = json.loads(raw) if nl >= 0 else None  # unterminated: torn, even if it parses
            except ValueError:
                obj = None
            line = data.count(b"\n", 0, pos) + 1
            if not isinstance(obj, dict):
                if data[end:].strip() or (header is None and not raw.lstrip().startswith(b"{")):
                    raise BadInput(f"results file {str(path)!r}: line {line} is not a JSON object, so it was not "
                                   "written by this runner; move it away or pick another results file")
                return header, records, pos  # torn last line: dropped
            if header is None:
                if obj.get("meia_results") != FORMAT:
                    raise BadInput(f"{str(path)!r} is not a meia results file (its first line is no header); "
                                   "pick another results file")
                header = obj
            elif not isinstance(obj.get("id"), str):
                raise BadInput(f"results file {str(path)!r}: line {line} has no episode id")
            else:
                records.append(obj)
        pos = end
    return header, records, len(data)


def read_results(path: str | os.PathLike, order: Sequence[str] | None = None) -> tuple[dict | None, list[dict]]:
    """(header, records) of a results file without changing it; a torn last line is ignored.

    Records are sorted by `order` (episode ids) when given (ids not in it are left out), else
    by first appearance; a later record of the same id replaces an earlier one.
    """
    path = Path(path)
    if not path.exists():
        return None, []
    header, records, _ = _parse(path.read_bytes(), path)
    by_id = {}
    for r in records:
        by_id[r["id"]] = r
    if order is None:
        return header, list(by_id.values())
    return header, [by_id[i] for i in order if i in by_id]


def _check_header(found: dict, wanted: dict, path: Path) -> None:
    for key, what in (("benchmark", "benchmark"), ("episode_fn", "episode function"),
                      ("config_hash", "config"), ("meia_version", "meia version")):
        if found.get(key) != wanted[key]:
            detail = f"{found.get(key)!r}, this run {wanted[key]!r}"
            if key == "config_hash":
                old = found.get("config") or {}
                diff = sorted(k for k in set(old) | set(wanted["config"]) if old.get(k) != wanted["config"].get(k))
                detail = f"differs in {', '.join(diff) or 'its values'}"
            raise BadInput(f"results file {str(path)!r} was written for another {what} ({detail}); "
                           "use another results file, or delete this one to start over")


class _ResultsFile:
    """Open, lock, repair and append to one results file."""

    def __init__(self, path: Path, header: dict, retry_errors: bool):
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self.fd = self._open()
        try:
            self._load(header, retry_errors)
        except BaseException:
            os.close(self.fd)
            raise

    def _load(self, header: dict, retry_errors: bool) -> None:
        data = b""
        while chunk := os.read(self.fd, 1 << 20):
            data += chunk
        found, records, good = _parse(data, self.path)
        if found is not None:
            _check_header(found, header, self.path)
            if good < len(data):
                os.ftruncate(self.fd, good)  # drop the torn last line
        else:
            os.ftruncate(self.fd, 0)  # empty, blank or a torn header
            self.append(header)
        self.done = {r["id"]: r for r in records}
        if retry_errors and any("error" in r for r in self.done.values()):
            self.done = {k: r for k, r in self.done.items() if "error" not in r}
            self._rewrite([header, *self.done.values()])

    def _open(self) -> int:
        fd = os.open(self.path, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not on POSIX
            return fd
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise BadInput(f"results file {str(self.path)!r} is being written by another run") from None
        return fd

    def _rewrite(self, objs: Iterable[dict]) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        tmp.write_text("".join(_dumps(o) + "\n" for o in objs))
        os.replace(tmp, self.path)
        old, self.fd = self.fd, self._open()
        os.close(old)

    def append(self, obj: dict) -> None:
        os.write(self.fd, (_dumps(obj) + "\n").encode())

    def close(self) -> None:
        os.close(self.fd)


# ---- running -------------------------------------------------------------------------------------
def _check_episodes(episodes) -> list[dict]:
    out, seen = [], set()
    for k, ep in enumerate(episodes):
        if not isinstance(ep, Mapping) or not isinstance(ep.get("id"), str) or not ep["id"]:
            raise BadInput(f"episode {k} must be an object with a non-empty string 'id', got {ep!r:.80}")
        if ep["id"] in seen:
            raise BadInput(f"duplicate episode id {ep['id']!r}")
        seen.add(ep["id"])
        try:
            _dumps(ep)
        except (TypeError, ValueError) as exc:
            raise BadInput(f"episode {ep['id']!r} is not JSON-able: {exc}") from exc
        out.append(dict(ep))
    return out


def _progress(enabled: bool, total: int, done: int, label: str):
    if not enabled or not sys.stderr.isatty():
        return None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                   console=Console(stderr=True), transient=False)
    bar.start()
    bar.add_task(label, total=total, completed=done)
    return bar


def run_episodes(episodes: Sequence[Mapping], episode_fn: str, results: str | os.PathLike, *,
                 config: Mapping | None = None, benchmark: str = "custom", workers: int = 1,
                 scheduler: str | None = None, progress: bool = False, retry_errors: bool = False) -> list[dict]:
    """Run the episodes not yet in `results`, append a record per finished one; all records in episode order."""
    episodes = _check_episodes(episodes)
    config = dict(config or {})
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise BadInput(f"workers must be a positive integer, got {workers!r}")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise BadInput(f"scheduler must be a Dask scheduler address like tcp://host:8786, got {scheduler!r}")
    load_function(episode_fn)  # fail early and clearly, before any file is touched
    path = Path(results)
    file = _ResultsFile(path, make_header(benchmark, episode_fn, config), retry_errors)
    try:
        todo = [ep for ep in episodes if ep["id"] not in file.done]
        bar = _progress(progress, len(episodes), len(episodes) - len(todo), benchmark)

        def save(record: dict) -> None:
            file.append(record)
            file.done[record["id"]] = record
            if bar is not None:
                bar.advance(bar.task_ids[0])

        try:
            if todo and scheduler is not None:
                _run_dask(scheduler, todo, episode_fn, config, save)
            elif todo and workers > 1:
                _run_pool(min(workers, len(todo)), todo, episode_fn, config, save)
            else:
                for ep in todo:
                    save(_call_episode(episode_fn, ep, config))
        finally:
            if bar is not None:
                bar.stop()
        return [file.done[ep["id"]] for ep in episodes]
    finally:
        file.close()


def _run_pool(workers: int, todo: list[dict], spec: str, config: dict, save) -> None:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_worker_init)
    pending = {pool.submit(_call_episode, spec, ep, config) for ep in todo}
    clean = False
    try:
        while pending:
            done, _ = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in done:
                record = f.result()
                pending.discard(f)
                save(record)
        clean = True
    except BrokenProcessPool as exc:
        _drain(pending, save, lambda f: not f.cancelled() and f.exception() is None)
        raise MeiaError(f"a worker process died ({exc}); finished episodes are saved, rerun to resume") from exc
    except BaseException:
        _drain(pending, save, lambda f: not f.cancelled() and f.exception() is None)
        raise
    finally:
        if not clean:
            for f in pending:
                f.cancel()
            for p in list((getattr(pool, "_processes", None) or {}).values()):
                p.terminate()  # running episodes are dropped: they rerun on resume
        pool.shutdown(wait=clean, cancel_futures=True)


def _drain(pending: set, save, ok: Callable) -> None:
    """Save the finished, successful futures left in `pending` (after an interruption or a failure)."""
    for f in list(pending):
        if f.done() and ok(f):
            pending.discard(f)
            save(f.result())


def _run_dask(address: str, todo: list[dict], spec: str, config: dict, save) -> None:
    import uuid

    distributed = require("distributed", "dist")
    try:
        client = distributed.Client(address, timeout="15s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise MeiaError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from exc
    except ValueError as exc:
        raise BadInput(f"bad Dask scheduler address {address!r}: {exc}") from exc
    run = uuid.uuid4().hex[:8]
    pending = set()
    try:
        futures = [client.submit(_call_episode, spec, ep, config, pure=False, key=f"meia-{run}-{ep['id']}")
                   for ep in todo]
        pending = set(futures)
        for f in distributed.as_completed(futures, loop=client.loop):
            pending.discard(f)
            if f.status != "finished":  # a worker lost, a cluster gone: not the episode's fault
                exc = f.exception() if f.status == "error" else f.status
                raise MeiaError(f"the Dask cluster failed on an episode ({type(exc).__name__}: {exc}); "
                                "finished episodes are saved, rerun to resume")
            save(f.result())
    except BaseException:
        _drain(pending, save, lambda f: f.status == "finished")
        raise
    finally:
        if pending:
            client.cancel(list(pending))
        client.close()
