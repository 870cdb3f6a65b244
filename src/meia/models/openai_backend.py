"""`OpenAIChatModel`: a `ChatModel` for any OpenAI-compatible chat-completions server.

Works with OpenAI itself and with local servers that speak the same protocol (vLLM, Ollama,
llama.cpp server): pass ``base_url="http://127.0.0.1:8000/v1"``.

The API key comes from the environment only: ``OPENAI_API_KEY`` or the variable named by
``api_key_env``. A local server that needs no key is reached with an explicit ``base_url`` and
``allow_no_key=True``, which sends the placeholder key "none". The key is registered with
`meia.models.base.register_secret`, so no error message, transcript or repr contains it.

Images go as ``data:image/png;base64,...`` ``image_url`` parts of the last user message.
Time-outs raise `ModelTimeout` (not retried unless ``retry_timeouts=True``). HTTP 429, 408, 409,
5xx and connection failures are retried up to ``max_retries`` times with exponential back-off
(``backoff_s * 2**n`` capped at ``max_backoff_s``; a Retry-After header within the cap wins); the
SDK's own retries are switched off so this loop is the only one.

Schemas (``schema_mode``):
  * ``"json_schema"``: ``response_format={"type": "json_schema", ...}`` (OpenAI, vLLM, recent Ollama);
  * ``"json_object"``: ``response_format={"type": "json_object"}`` plus the schema in the system prompt;
  * ``"prompt"``: no response_format, the schema only in the system prompt (any server);
  * ``"auto"`` (default): json_schema, and on HTTP 400/422 fall back to json_object, then prompt;
    the mode that worked is kept for later calls.
"""

from __future__ import annotations

import base64
import json
import logging
import math
import os
import re
import time
from typing import Any, Mapping, Sequence

from meia.errors import BadInput, require
from meia.models.base import (
    REDACTED,
    ChatModel,
    Message,
    MissingApiKey,
    ModelAuthError,
    ModelBadResponse,
    ModelError,
    ModelRateLimited,
    ModelTimeout,
    ModelUnavailable,
    Reply,
    check_messages,
    empty_usage,
    one_line,
    register_secret,
    to_png,
)

log = logging.getLogger(__name__)

SCHEMA_MODES = ("auto", "json_schema", "json_object", "prompt")
FALLBACK_ORDER = ("json_schema", "json_object", "prompt")
CALL_OPTIONS = (
    "temperature", "top_p", "max_tokens", "max_completion_tokens", "seed", "stop",
    "frequency_penalty", "presence_penalty", "timeout", "extra_body",
)
NO_KEY_PLACEHOLDER = "none"
RETRY_STATUS = (408, 409)


def schema_instruction(schema: Mapping[str, Any]) -> str:
    """The system-prompt text that asks for JSON following `schema` (json_object / prompt modes)."""
    return (
        "Reply with exactly one JSON document and nothing else (no prose, no code fence). "
        "It must follow this JSON schema:\n" + json.dumps(schema, sort_keys=True)
    )


def _schema_name(schema: Mapping[str, Any]) -> str:
    name = re.sub(r"[^A-Za-z0-9_-]", "_", str(schema.get("title") or "reply"))[:64]
    return name or "reply"


def _server_message(exc: Any) -> str:
    """The error text the server sent (its JSON 'error.message' if any), on one line."""
    body = getattr(exc, "body", None)
    if isinstance(body, Mapping):
        err = body.get("error", body)
        if isinstance(err, Mapping) and err.get("message"):
            return one_line(str(err["message"]), 200)
        if isinstance(err, str):
            return one_line(err, 200)
    return one_line(str(getattr(exc, "message", exc)), 200)


def _retry_after(exc: Any) -> float | None:
    response = getattr(exc, "response", None)
    headers = getattr(response, "headers", None) or {}
    for header, divisor in (("retry-after-ms", 1000.0), ("retry-after", 1.0)):
        value = headers.get(header)
        if value is not None:
            try:
                return max(0.0, float(value) / divisor)
            except ValueError:
                return None
    return None


class OpenAIChatModel(ChatModel):
    """Chat completions over the official OpenAI SDK; see the module docstring for behaviour."""

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key_env: str = "OPENAI_API_KEY",
        allow_no_key: bool = False,
        timeout: float = 60.0,
        max_retries: int = 3,
        backoff_s: float = 1.0,
        max_backoff_s: float = 30.0,
        retry_timeouts: bool = False,
        schema_mode: str = "auto",
        strict_schema: bool = False,
        image_detail: str = "auto",
        temperature: float | None = None,
        max_tokens: int | None = None,
        http_client: Any = None,
    ):
        if not model or not isinstance(model, str):
            raise BadInput("an OpenAI model name is required, e.g. 'openai:gpt-4o'")
        if schema_mode not in SCHEMA_MODES:
            raise BadInput(f"unknown schema_mode {schema_mode!r}; allowed: {', '.join(SCHEMA_MODES)}")
        if not _finite(timeout) or timeout <= 0:
            raise BadInput(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
        if isinstance(max_retries, bool) or not isinstance(max_retries, int) or max_retries < 0:
            raise BadInput(f"max_retries must be an integer >= 0, got {max_retries!r}")
        if not _finite(backoff_s) or backoff_s < 0 or not _finite(max_backoff_s) or max_backoff_s < 0:
            raise BadInput("backoff_s and max_backoff_s must be finite numbers >= 0")
        if base_url is not None:
            base_url = check_base_url(base_url)
        key = _read_key(api_key_env, allow_no_key, base_url)
        register_secret(key)
        openai = require("openai", "llm")
        self.model = model
        self.name = f"openai:{model}"
        self.api_key_env = api_key_env
        self.uses_placeholder_key = key == NO_KEY_PLACEHOLDER
        self.timeout = float(timeout)
        self.max_retries = int(max_retries)
        self.backoff_s = float(backoff_s)
        self.max_backoff_s = float(max_backoff_s)
        self.retry_timeouts = retry_timeouts
        self.schema_mode = schema_mode
        self.strict_schema = strict_schema
        self.image_detail = image_detail
        defaults = {"temperature": temperature, "max_tokens": max_tokens}
        self.defaults = {k: v for k, v in defaults.items() if v is not None}
        self._active_mode = "json_schema" if schema_mode == "auto" else schema_mode
        self._openai = openai
        self._api_key = key
        extra = {"http_client": http_client} if http_client is not None else {}  # e.g. a fault-injecting transport
        self._client = openai.OpenAI(base_url=base_url, api_key=key, timeout=self.timeout, max_retries=0, **extra)
        self.base_url = str(self._client.base_url).rstrip("/")

    # ------------------------------------------------------------------ public

    def chat(
        self,
        messages: Sequence[Message],
        images: Sequence[Any] | None = None,
        schema: Mapping[str, Any] | None = None,
        **opts: Any,
    ) -> Reply:
        """Send one chat completion request (with retries) and return its `Reply`."""
        unknown = sorted(set(opts) - set(CALL_OPTIONS))
        if unknown:
            raise BadInput(f"unknown option(s) {', '.join(unknown)} for {self.name}; "
                           f"allowed: {', '.join(CALL_OPTIONS)}")
        plain = check_messages(messages, images)
        pngs = [to_png(im) for im in images or ()]
        call = {**self.defaults, **opts}
        started = time.perf_counter()
        attempts = 0
        while True:
            mode = self._active_mode if schema is not None else None
            payload = self._payload(plain, pngs, schema, mode, call)
            try:
                completion, used = self._send(payload, call.get("timeout", self.timeout))
                attempts += used
                break
            except ModelError as exc:
                attempts += exc.attempts or 1
                if not self._fall_back(exc, mode):
                    raise
        return self._reply(completion, time.perf_counter() - started, attempts)

    def secrets(self) -> list[str]:
        return [self._api_key]

    def close(self) -> None:
        self._client.close()

    def __repr__(self) -> str:
        key = "none (placeholder)" if self.uses_placeholder_key else f"from ${self.api_key_env}"
        return (
            f"OpenAIChatModel(model={self.model!r}, base_url={self.base_url!r}, key={key}, "
            f"timeout={self.timeout}, max_retries={self.max_retries}, schema_mode={self.schema_mode!r})"
        )

    __str__ = __repr__

    # ------------------------------------------------------------------ request building

    def _payload(self, messages, pngs, schema, mode, call) -> dict[str, Any]:
        msgs: list[dict[str, Any]] = [dict(m) for m in messages]
        if schema is not None and mode in ("json_object", "prompt"):
            text = schema_instruction(schema)
            if msgs[0]["role"] == "system":
                msgs[0]["content"] = msgs[0]["content"].rstrip() + "\n\n" + text
            else:
                msgs.insert(0, {"role": "system", "content": text})
        if pngs:
            parts: list[dict[str, Any]] = [{"type": "text", "text": msgs[-1]["content"]}]
            for png in pngs:
                url = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
                parts.append({"type": "image_url", "image_url": {"url": url, "detail": self.image_detail}})
            msgs[-1] = {"role": "user", "content": parts}
        payload: dict[str, Any] = {"model": self.model, "messages": msgs}
        payload.update({k: v for k, v in call.items() if k != "timeout"})
        if schema is not None and mode == "json_schema":
            payload["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": _schema_name(schema), "schema": dict(schema),
                                "strict": self.strict_schema},
            }
        elif schema is not None and mode == "json_object":
            payload["response_format"] = {"type": "json_object"}
        return payload

    def _fall_back(self, exc: ModelError, mode: str | None) -> bool:
        """In auto mode, after a 400/422 caused by a response_format, switch to the next mode."""
        if self.schema_mode != "auto" or mode not in ("json_schema", "json_object"):
            return False
        if exc.status_code not in (400, 422):
            return False
        self._active_mode = FALLBACK_ORDER[FALLBACK_ORDER.index(mode) + 1]
        log.info("%s rejected response_format %s (HTTP %s); falling back to %s",
                 self.base_url, mode, exc.status_code, self._active_mode)
        return True

    # ------------------------------------------------------------------ sending

    def _send(self, payload: dict[str, Any], timeout: float):
        """POST with retries; return (completion, attempts) or raise a `ModelError` subclass."""
        oa = self._openai
        where = f"{self.base_url} (model {self.model})"
        attempt = 0
        while True:
            attempt += 1
            try:
                log.debug("chat request to %s, attempt %d", where, attempt)
                return self._client.chat.completions.create(**payload, timeout=timeout), attempt
            except oa.APITimeoutError:
                error: ModelError = ModelTimeout(
                    f"no reply from {where} within {timeout:g} s (attempt {attempt}); "
                    "raise the timeout or use a smaller/faster model", attempts=attempt)
                retry = self.retry_timeouts
                wait = None
            except oa.APIConnectionError as exc:
                error = ModelUnavailable(
                    f"cannot connect to {where} after {attempt} attempt(s): {_server_message(exc)}; "
                    "check that the server is running and base_url is right", attempts=attempt)
                retry, wait = True, None
            except oa.RateLimitError as exc:
                error = ModelRateLimited(
                    f"rate limited by {where}: HTTP 429 on {attempt} attempt(s) in a row "
                    f"({_server_message(exc)}); wait, lower the request rate or raise max_retries",
                    status_code=429, attempts=attempt)
                retry, wait = True, _retry_after(exc)
            except oa.APIStatusError as exc:
                status = exc.status_code
                msg = _server_message(exc)
                if status >= 500 or status in RETRY_STATUS:
                    error = ModelUnavailable(f"{where} failed with HTTP {status} on {attempt} attempt(s): {msg}",
                                             status_code=status, attempts=attempt)
                    retry, wait = True, _retry_after(exc)
                elif status in (401, 403):
                    raise ModelAuthError(
                        f"{where} rejected the API key from ${self.api_key_env} (HTTP {status}): {msg}",
                        status_code=status, attempts=attempt) from None
                else:
                    raise ModelError(f"{where} refused the request with HTTP {status}: {msg}",
                                     status_code=status, attempts=attempt) from None
            except oa.APIResponseValidationError as exc:
                raise ModelBadResponse(f"{where} sent a malformed completion: {_server_message(exc)}",
                                       attempts=attempt) from None
            except ValueError as exc:  # a 200 whose body is not JSON (json.JSONDecodeError)
                raise ModelBadResponse(
                    f"{where} sent a body that is not a JSON completion: {one_line(str(exc), 120)}",
                    attempts=attempt) from None
            except oa.OpenAIError as exc:
                raise ModelError(f"request to {where} failed: {type(exc).__name__}: {one_line(str(exc), 200)}",
                                 attempts=attempt) from None
            if not retry or attempt > self.max_retries:
                raise error from None
            delay = min(self.backoff_s * 2 ** (attempt - 1), self.max_backoff_s)
            if wait is not None and wait <= self.max_backoff_s:
                delay = wait
            log.info("%s; retrying in %.2f s", error, delay)
            time.sleep(delay)

    def _reply(self, completion: Any, latency: float, attempts: int) -> Reply:
        where = f"{self.base_url} (model {self.model})"
        choices = getattr(completion, "choices", None)
        if not choices:
            shown = f": {completion[:80]!r}" if isinstance(completion, str) else ""
            raise ModelBadResponse(f"{where} returned a completion without choices{shown}", attempts=attempts)
        choice = choices[0]
        message = getattr(choice, "message", None)
        text = getattr(message, "content", None)
        finish = getattr(choice, "finish_reason", None)
        if not isinstance(text, str):
            refusal = getattr(message, "refusal", None)
            detail = f"refusal: {refusal}" if refusal else f"finish_reason={finish}"
            raise ModelBadResponse(f"{where} returned no text ({detail})", attempts=attempts)
        usage = empty_usage()
        raw_usage = getattr(completion, "usage", None)
        if raw_usage is not None:
            for k in usage:
                usage[k] = int(getattr(raw_usage, k, 0) or 0)
            if not usage["total_tokens"]:
                usage["total_tokens"] = usage["prompt_tokens"] + usage["completion_tokens"]
        served = getattr(completion, "model", None) or self.model
        if not self.uses_placeholder_key and self._api_key in text:  # a server echoing the key
            text = text.replace(self._api_key, REDACTED)
        return Reply(text=text, model=f"openai:{served}", usage=usage, latency_s=latency,
                     finish_reason=finish, attempts=attempts)


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def check_base_url(url) -> str:
    """`url` if it is an http(s) URL with a host (checked at once: a bad one is `BadInput`, never retried)."""
    from urllib.parse import urlsplit

    if not isinstance(url, str) or not url.strip():
        raise BadInput("base_url must be an http(s) URL such as http://127.0.0.1:8000/v1")
    text = url.strip()
    try:
        parts = urlsplit(text)
        port = parts.port  # ValueError for a port that is not a number in 0..65535
    except ValueError as exc:
        raise BadInput(f"bad base_url {url!r}: {exc}") from None
    if parts.scheme not in ("http", "https") or not parts.hostname or any(c.isspace() for c in text):
        raise BadInput(f"bad base_url {url!r}: expected an http(s) URL with a host, such as http://127.0.0.1:8000/v1")
    del port
    return text


def _read_key(api_key_env: str, allow_no_key: bool, base_url: str | None) -> str:
    """The key from the environment, the placeholder for an opted-in local server, or `MissingApiKey`."""
    if not api_key_env or not isinstance(api_key_env, str):
        raise BadInput("api_key_env must name an environment variable, e.g. 'OPENAI_API_KEY'")
    key = os.environ.get(api_key_env, "").strip()
    if key:
        return key
    if allow_no_key:
        if not base_url:
            raise BadInput("allow_no_key needs an explicit base_url (a local server); OpenAI itself needs a key")
        return NO_KEY_PLACEHOLDER
    raise MissingApiKey(
        f"${api_key_env} is not set: export your API key in it, name another variable with api_key_env, "
        "or for a local server that needs no key pass base_url=... with allow_no_key=True"
    )
