"""A per-run transcript of every model call, saved as JSONL with secrets redacted.

Use it by wrapping each role's model once per run::

    transcript = Transcript(out_dir / "transcript.jsonl")
    planner = transcript.wrap(make_model("openai:gpt-4o"), role="planner")
    reply = planner.chat(messages, images=[floor_plan], schema=PLAN_SCHEMA)

Every call (successful or not) becomes one JSON line, written and flushed as it happens::

    {"seq": 1, "time": "2026-...Z", "role": "planner", "model": "openai:gpt-4o",
     "messages": [{"role": "user", "content": "...",
                   "images": [{"width": 64, "height": 48, "bytes": 1234, "sha256": "..."}]}],
     "schema": {...} | null, "options": {...}, "reply": "..." | null, "usage": {...},
     "latency_s": 1.2, "finish_reason": "stop", "attempts": 1,
     "error": null | {"type": "ModelTimeout", "message": "..."}}

Images are never stored, only their size and sha256. Before writing, every string is passed through
`meia.models.base.redact_obj` with the wrapped backend's own secrets added, so API keys and the
values of environment variables named *KEY*, *TOKEN* or *SECRET* never reach the file.
"""

from __future__ import annotations

import json
import threading
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from meia.models.base import ChatModel, Message, Reply, empty_usage, image_info, redact_obj, to_png


class Transcript:
    """Collects call records in memory and, when `path` is given, appends them to that JSONL file.

    The file is created (or truncated) when the transcript is created, so one transcript is one run.
    `secrets` are extra values to redact besides the registered and environment ones.
    """

    def __init__(self, path: str | Path | None = None, *, secrets: Iterable[str] = ()):
        self.path = Path(path) if path is not None else None
        self.entries: list[dict[str, Any]] = []
        self._secrets = [s for s in secrets if s]
        self._lock = threading.Lock()
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_text("", encoding="utf-8")

    def wrap(self, model: ChatModel, role: str) -> "RecordingModel":
        """Return a `ChatModel` that forwards to `model` and records each call under `role`."""
        return RecordingModel(model, self, role)

    def record(
        self,
        *,
        role: str,
        model: str,
        messages: Sequence[Message],
        images: Sequence[Any] | None = None,
        schema: Mapping[str, Any] | None = None,
        options: Mapping[str, Any] | None = None,
        reply: Reply | None = None,
        error: BaseException | None = None,
        latency_s: float | None = None,
        secrets: Iterable[str] = (),
    ) -> dict[str, Any]:
        """Add one call record (redacted) and append it to the file; return the stored record."""
        entry: dict[str, Any] = {
            "seq": 0,
            "time": datetime.now(timezone.utc).isoformat(timespec="milliseconds").replace("+00:00", "Z"),
            "role": role,
            "model": reply.model if reply is not None else model,
            "messages": _describe_messages(messages, images),
            "schema": dict(schema) if schema is not None else None,
            "options": {k: _jsonable(v) for k, v in (options or {}).items()},
            "reply": reply.text if reply is not None else None,
            "usage": dict(reply.usage) if reply is not None else empty_usage(),
            "latency_s": round(reply.latency_s if reply is not None else (latency_s or 0.0), 4),
            "finish_reason": reply.finish_reason if reply is not None else None,
            "attempts": reply.attempts if reply is not None else getattr(error, "attempts", None),
            "error": {"type": type(error).__name__, "message": str(error)} if error is not None else None,
        }
        entry = redact_obj(entry, extra=[*self._secrets, *secrets])
        with self._lock:
            entry["seq"] = len(self.entries) + 1
            self.entries.append(entry)
            if self.path is not None:
                with self.path.open("a", encoding="utf-8") as fh:
                    fh.write(json.dumps(entry, ensure_ascii=False) + "\n")
        return entry

    def save(self, path: str | Path) -> Path:
        """Write all records to `path` as JSONL (e.g. to copy an in-memory transcript); return it."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with self._lock:
            lines = [json.dumps(e, ensure_ascii=False) + "\n" for e in self.entries]
        path.write_text("".join(lines), encoding="utf-8")
        return path

    def summary(self) -> dict[str, Any]:
        """Calls, errors, tokens and latency per role and in total (for run reports)."""
        out: dict[str, Any] = {"calls": 0, "errors": 0, "total_tokens": 0, "latency_s": 0.0, "roles": {}}
        with self._lock:
            entries = list(self.entries)
        for e in entries:
            for bucket in (out, out["roles"].setdefault(
                    e["role"], {"calls": 0, "errors": 0, "total_tokens": 0, "latency_s": 0.0})):
                bucket["calls"] += 1
                bucket["errors"] += e["error"] is not None
                bucket["total_tokens"] += int(e["usage"].get("total_tokens", 0))
                bucket["latency_s"] = round(bucket["latency_s"] + e["latency_s"], 4)
        return out

    @staticmethod
    def load(path: str | Path) -> list[dict[str, Any]]:
        """Read a transcript file back as a list of records."""
        text = Path(path).read_text(encoding="utf-8")
        return [json.loads(line) for line in text.splitlines() if line.strip()]

    def __len__(self) -> int:
        return len(self.entries)

    def __repr__(self) -> str:
        return f"Transcript(path={str(self.path) if self.path else None!r}, calls={len(self.entries)})"


class RecordingModel(ChatModel):
    """A `ChatModel` that forwards to `inner` and records every call in `transcript` under `role`.

    Errors are recorded and then re-raised unchanged.
    """

    def __init__(self, inner: ChatModel, transcript: Transcript, role: str):
        self.inner = inner
        self.transcript = transcript
        self.role = role
        self.name = inner.name

    def chat(
        self,
        messages: Sequence[Message],
        images: Sequence[Any] | None = None,
        schema: Mapping[str, Any] | None = None,
        **opts: Any,
    ) -> Reply:
        started = time.perf_counter()
        common = dict(role=self.role, model=self.inner.name, messages=messages, images=images,
                      schema=schema, options=opts, secrets=self.inner.secrets())
        try:
            reply = self.inner.chat(messages, images=images, schema=schema, **opts)
        except Exception as exc:
            self.transcript.record(**common, error=exc, latency_s=time.perf_counter() - started)
            raise
        self.transcript.record(**common, reply=reply)
        return reply

    def secrets(self) -> list[str]:
        return self.inner.secrets()

    def close(self) -> None:
        self.inner.close()

    def __repr__(self) -> str:
        return f"RecordingModel(role={self.role!r}, inner={self.inner!r})"


def _describe_messages(messages: Sequence[Message], images: Sequence[Any] | None) -> list[dict[str, Any]]:
    """Plain copies of `messages`; the last one gets ``images``: size and sha256 of each image."""
    out: list[dict[str, Any]] = []
    for m in messages or ():
        if isinstance(m, Mapping):
            out.append({"role": str(m.get("role")), "content": _jsonable(m.get("content"))})
        else:
            out.append({"role": "?", "content": _jsonable(m)})
    if images:
        described = []
        for im in images:
            try:
                described.append(image_info(to_png(im)))
            except Exception as exc:  # the call itself reports the bad image; keep the record
                described.append({"invalid": str(exc)})
        if not out:
            out.append({"role": "user", "content": ""})
        out[-1]["images"] = described
    return out


def _jsonable(value: Any) -> Any:
    """`value` if JSON can hold it, else its repr (bytes are replaced by their length)."""
    if isinstance(value, (bytes, bytearray)):
        return f"<{len(value)} bytes>"
    try:
        json.dumps(value)
        return value
    except (TypeError, ValueError):
        return repr(value)
