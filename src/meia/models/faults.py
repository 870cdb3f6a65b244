"""Model faults for ``--faults`` (the model kinds of `meia.sim.faults`): bad replies and a flaky server.

Two places, because the faults happen in two places:

* `FaultyModel(inner, rates, seed)` wraps any `ChatModel` and spoils replies: ``model_malformed``
  cuts the reply text in the middle of its JSON; ``model_unknown`` swaps the first table and the first
  other name in it for ones that do not exist (``table_99``, ``golden_espresso_machine``). The roles
  parse and validate every reply and repair once, so these test exactly that path.
* `FaultyTransport(rates, seed)` is an ``httpx`` transport for the OpenAI backend (``http_client=``):
  ``model_rate_limit`` answers a request with HTTP 429 and ``model_timeout`` with a read time-out, as a
  busy server does; the backend's own retry policy (back-off on 429, ``retry_timeouts``) is what copes.
  The built-in reasoner runs in-process and has no server, so these two kinds do not apply to it.

`with_faults(spec, rates, seed, **kwargs)` builds the model of a spec with both in place. Every fault
that fired is appended to ``log`` (kind and detail), so a result can name the fault behind a failure.
"""

from __future__ import annotations

import json
import random
import re
from typing import Any, Mapping, Sequence

from meia.models.base import ChatModel, Message, Reply

UNKNOWN_TABLE = "table_99"
UNKNOWN_NAME = "golden_espresso_machine"
_TABLE = re.compile(r"\btable_\d+\b")


class FaultyModel(ChatModel):
    """`inner` with spoiled replies (``model_malformed``, ``model_unknown``) at the given rates."""

    def __init__(self, inner: ChatModel, rates: Mapping[str, float], seed: int = 0, log: list | None = None):
        self.inner = inner
        self.name = inner.name
        self.rates = {k: float(v) for k, v in rates.items() if k in ("model_malformed", "model_unknown")}
        self.log = log if log is not None else []
        self._rng = random.Random(f"meia-model-faults-{seed}")

    def _fires(self, kind: str) -> bool:
        p = self.rates.get(kind, 0.0)
        return p > 0 and self._rng.random() < p

    def chat(self, messages: Sequence[Message], images: Sequence[Any] | None = None,
             schema: Mapping[str, Any] | None = None, **opts: Any) -> Reply:
        reply = self.inner.chat(messages, images=images, schema=schema, **opts)
        if self._fires("model_malformed") and len(reply.text) > 2:
            self.log.append({"kind": "model_malformed", "detail": f"reply cut at {len(reply.text) // 2} chars"})
            return _replace(reply, reply.text[: len(reply.text) // 2])
        if self._fires("model_unknown"):
            text = spoil_names(reply.text)
            if text != reply.text:
                self.log.append({"kind": "model_unknown", "detail": "a table and a name swapped for unknown ones"})
                return _replace(reply, text)
        return reply

    def secrets(self) -> list[str]:
        return self.inner.secrets()

    def close(self) -> None:
        self.inner.close()

    def __getattr__(self, item):  # role-specific capabilities of the inner model (payload answers, roles)
        if item in ("accepts_payload", "inner") or item.startswith("__"):
            raise AttributeError(item)  # `accepts_payload` walks `.inner` itself
        return getattr(self.inner, item)


def _replace(reply: Reply, text: str) -> Reply:
    return Reply(text=text, model=reply.model, usage=dict(reply.usage), latency_s=reply.latency_s,
                 finish_reason=reply.finish_reason, attempts=reply.attempts)


def spoil_names(text: str) -> str:
    """`text` with its first ``table_N`` made `UNKNOWN_TABLE` and, in a JSON reply, the first other
    name-like string value (``coffee_machine``) made `UNKNOWN_NAME`."""
    out = _TABLE.sub(UNKNOWN_TABLE, text, count=1)
    try:
        doc = json.loads(out)
    except ValueError:
        return out
    done = [False]

    def walk(x):
        if isinstance(x, dict):
            return {k: (x[k] if k in ("thoughts", "text", "predicate", "skill") else walk(x[k])) for k in x}
        if isinstance(x, list):
            return [walk(v) for v in x]
        if isinstance(x, str) and not done[0] and "_" in x and not x.startswith("table_") and " " not in x:
            done[0] = True
            return UNKNOWN_NAME
        return x

    spoiled = walk(doc)
    return json.dumps(spoiled) if done[0] else out


def httpx_module():
    """The HTTP library the installed OpenAI SDK is built on (``httpx2`` for SDK 3, ``httpx`` before)."""
    try:
        import httpx2 as httpx
    except ImportError:
        import httpx
    return httpx


def http_client(rates: Mapping[str, float], seed: int = 0, log: list | None = None):
    """An HTTP client for ``OpenAIChatModel(http_client=...)`` whose transport is a `FaultyTransport`."""
    return httpx_module().Client(transport=FaultyTransport(rates, seed, log))


class FaultyTransport:
    """An ``httpx`` transport that answers some requests with 429 or a read time-out (a busy server)."""

    def __init__(self, rates: Mapping[str, float], seed: int = 0, log: list | None = None, inner=None):
        httpx = httpx_module()
        self.rates = {k: float(v) for k, v in rates.items() if k in ("model_timeout", "model_rate_limit")}
        self.log = log if log is not None else []
        self._rng = random.Random(f"meia-server-faults-{seed}")
        self._inner = inner or httpx.HTTPTransport()

    def _fires(self, kind: str) -> bool:
        p = self.rates.get(kind, 0.0)
        return p > 0 and self._rng.random() < p

    def handle_request(self, request):
        httpx = httpx_module()
        if self._fires("model_rate_limit"):
            self.log.append({"kind": "model_rate_limit", "detail": "HTTP 429 from the server"})
            return httpx.Response(429, headers={"retry-after-ms": "50"}, request=request,
                                  json={"error": {"message": "rate limited (fault)", "type": "rate_limit"}})
        if self._fires("model_timeout"):
            self.log.append({"kind": "model_timeout", "detail": "no reply before the time-out"})
            raise httpx.ReadTimeout("fault: the server did not answer in time", request=request)
        return self._inner.handle_request(request)

    def close(self) -> None:
        self._inner.close()


def with_faults(spec: str, rates: Mapping[str, float], seed: int = 0, log: list | None = None,
                **kwargs: Any) -> ChatModel:
    """The model of `spec` (``builtin``, ``openai:<model>``) with the model faults of `rates`."""
    from meia.models import make_model

    log = log if log is not None else []
    if not rates:
        return make_model(spec, **kwargs)
    if spec.startswith("openai:") and any(k in rates for k in ("model_timeout", "model_rate_limit")):
        kwargs = {**kwargs, "http_client": http_client(rates, seed, log)}
    return FaultyModel(make_model(spec, **kwargs), rates, seed, log)
