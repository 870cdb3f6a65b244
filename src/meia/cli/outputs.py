"""What the commands share for the CLI contract: an output folder written only by whole files, and a
watch on the model that tells a failed model (unreachable, key refused, timing out) from a bad answer.

`RunFolder` is checked before any work starts; files that grow during a run (the transcript, one line
per finished case) are written under a hidden ``.NAME.partial`` name and renamed into place when the run
ends (success, model failure, interruption), so an earlier run's files stay untouched if this one stops
on bad input, and a reader never sees a half-finished ``result.json`` (it is written by
`meia.common.inputs.atomic_write_text`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from meia.common.inputs import append_line, atomic_write_text, check_out_dir


class RunFolder:
    """The ``--out`` folder of one run (or None: nothing is written)."""

    def __init__(self, path: Path | None):
        self.path = None if path is None else check_out_dir(path)
        self._created = False
        self._partial: dict[str, Path] = {}

    def open(self) -> "RunFolder":
        """Create the folder (after every argument has been checked)."""
        if self.path is not None and not self.path.exists():
            self.path.mkdir(parents=True)
            self._created = True
        return self

    def partial(self, name: str) -> Path | None:
        """The temporary path a growing file `name` is written to (empty to begin with)."""
        if self.path is None:
            return None
        tmp = self.path / f".{name}.partial"
        tmp.write_text("", encoding="utf-8")
        self._partial[name] = tmp
        return tmp

    def append(self, name: str, obj: Any) -> None:
        if name in self._partial:
            append_line(self._partial[name], obj)

    def write_json(self, name: str, obj: Any) -> None:
        if self.path is not None:
            import json

            atomic_write_text(self.path / name, json.dumps(obj, indent=2, default=str) + "\n")

    def finish(self) -> None:
        """Rename the growing files into place."""
        for name, tmp in self._partial.items():
            if tmp.exists():
                os.replace(tmp, self.path / name)
        self._partial.clear()

    def discard(self) -> None:
        """Bad input after all: remove this run's temporary files (and the folder if this run made it)."""
        for tmp in self._partial.values():
            try:
                tmp.unlink()
            except OSError:
                pass
        self._partial.clear()
        if self._created:
            try:
                self.path.rmdir()
            except OSError:
                pass


def fatal(exc: BaseException) -> bool:
    """A model error that ends a run: the model cannot be reached, refuses the key, times out or keeps
    failing (not a reply that was merely malformed: the agent repairs or reports those)."""
    from meia.models.base import ModelBadResponse, ModelError

    return isinstance(exc, ModelError) and not isinstance(exc, ModelBadResponse)


class ModelWatch:
    """A `ChatModel` forwarding to `inner` that remembers the first fatal model error (`failure`)."""

    def __init__(self, inner):
        self.inner = inner
        self.name = inner.name
        self.failure: BaseException | None = None

    def chat(self, messages, images=None, schema=None, **opts):
        try:
            return self.inner.chat(messages, images=images, schema=schema, **opts)
        except Exception as exc:
            if self.failure is None and fatal(exc):
                self.failure = exc
            raise

    def secrets(self) -> list[str]:
        return self.inner.secrets()

    def close(self) -> None:
        self.inner.close()

    def __getattr__(self, name):  # anything else the agent asks of a model
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)

    def __repr__(self) -> str:
        return f"ModelWatch({self.inner!r})"

    def failure_text(self) -> str | None:
        """One line naming the failure (no secrets), or None."""
        if self.failure is None:
            return None
        from meia.models.base import one_line, redact_obj

        return redact_obj(f"model {self.name} failed: {type(self.failure).__name__}: {one_line(str(self.failure))}",
                          extra=self.secrets())


def watched(model):
    """`model` under a `ModelWatch`, unless it is the offline reasoner (which never fails to answer)."""
    if model is None or getattr(model, "accepts_payload", False):
        return model
    return ModelWatch(model)


def failures(*models) -> str | None:
    for m in models:
        text = m.failure_text() if isinstance(m, ModelWatch) else None
        if text:
            return text
    return None


__all__ = ["ModelWatch", "RunFolder", "failures", "fatal", "watched"]
