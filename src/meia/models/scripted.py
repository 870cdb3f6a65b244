"""`ScriptedModel`: a `ChatModel` that returns scripted replies in order (for agent-layer tests).

It stands in for a real server at the outer boundary: the agent code under test calls `chat` as it
would call any backend and gets the next scripted item:

* ``str``: returned as the reply text;
* ``dict`` / ``list``: returned as JSON text (``json.dumps``), handy for schema replies;
* an exception instance (e.g. ``ModelTimeout("...")``): raised, to test error handling;
* a callable ``f(messages, images, schema) -> str | dict | list``: called, its result used as above,
  to answer from the prompt.

Every call is kept in ``calls`` (messages, image count and sha256s, schema, options) so tests can
check what the agent sent. When the script is used up, `chat` raises `ModelError` naming the call
number, unless ``cycle=True`` (start again) or ``default`` is given (returned from then on).
Usage is estimated as one token per four characters, at least one per non-empty text.
"""

from __future__ import annotations

import json
import time
from collections import deque
from typing import Any, Iterable, Mapping, Sequence

from meia.models.base import (
    ChatModel,
    Message,
    ModelError,
    Reply,
    check_messages,
    image_info,
    to_png,
)

def estimate_tokens(text: str) -> int:
    """A rough token count: ceil(len/4), 0 for empty text."""
    return (len(text) + 3) // 4


class ScriptedModel(ChatModel):
    """Replies from a fixed script, in order; see the module docstring."""

    def __init__(
        self,
        replies: Iterable[Any] = (),
        *,
        name: str = "test",
        cycle: bool = False,
        default: Any = None,
        finish_reason: str = "stop",
    ):
        self.script = list(replies)
        self.name = f"scripted:{name}"
        self.cycle = cycle
        self.default = default
        self.finish_reason = finish_reason
        self._queue: deque[Any] = deque(self.script)
        self.calls: list[dict[str, Any]] = []

    @classmethod
    def from_spec(cls, arg: str | None, **kwargs: Any) -> "ScriptedModel":
        if arg:
            kwargs.setdefault("name", arg)
        return cls(**kwargs)

    def add(self, *replies: Any) -> None:
        """Append more replies to the end of the script."""
        self.script.extend(replies)
        self._queue.extend(replies)

    @property
    def remaining(self) -> int:
        """Scripted replies not yet used."""
        return len(self._queue)

    def chat(
        self,
        messages: Sequence[Message],
        images: Sequence[Any] | None = None,
        schema: Mapping[str, Any] | None = None,
        **opts: Any,
    ) -> Reply:
        started = time.perf_counter()
        plain = check_messages(messages, images)
        pngs = [to_png(im) for im in images or ()]
        self.calls.append({
            "messages": plain,
            "images": [image_info(p) for p in pngs],
            "schema": dict(schema) if schema is not None else None,
            "options": dict(opts),
        })
        item = self._next()
        if isinstance(item, BaseException):
            raise item
        if callable(item):
            item = item(plain, pngs, schema)
        text = item if isinstance(item, str) else json.dumps(item)
        prompt_tokens = sum(estimate_tokens(m["content"]) for m in plain) + 85 * len(pngs)
        completion_tokens = estimate_tokens(text)
        usage = {
            "prompt_tokens": prompt_tokens,
            "completion_tokens": completion_tokens,
            "total_tokens": prompt_tokens + completion_tokens,
        }
        return Reply(text=text, model=self.name, usage=usage, latency_s=time.perf_counter() - started,
                     finish_reason=self.finish_reason, attempts=1)

    def _next(self) -> Any:
        if not self._queue and self.cycle and self.script:
            self._queue.extend(self.script)
        if self._queue:
            return self._queue.popleft()
        if self.default is not None:
            return self.default
        raise ModelError(
            f"{self.name} ran out of scripted replies at call {len(self.calls)} "
            f"(script had {len(self.script)}); add replies, or pass cycle=True or default=..."
        )

    def __repr__(self) -> str:
        return f"ScriptedModel(name={self.name!r}, replies={len(self.script)}, remaining={self.remaining})"
