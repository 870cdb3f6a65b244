"""The chat-model contract every backend implements, its reply, its errors and secret redaction.

Contract (what callers may rely on)
-----------------------------------
``ChatModel.chat(messages, images=None, schema=None, **opts) -> Reply``

* ``messages``: a non-empty list of ``{"role": "system" | "user" | "assistant", "content": str}``.
* ``images``: optional list of PNG bytes or ``H x W x 3`` ``uint8`` numpy arrays. They are attached
  to the **last** message, which must then have role ``user``. Use `to_png` / `image_info` to
  normalise and describe them.
* ``schema``: optional JSON schema (a dict). The reply text must then be a JSON document following
  it; the backend passes it to the server in the strongest form the server accepts. Callers still
  validate: use `Reply.json()` to parse and their own checks for the content.
* ``opts``: per-call generation options (``temperature``, ``max_tokens``, ``seed``, ...); a backend
  raises `BadInput` for an option it does not know.
* Returns a `Reply`; raises only `ModelError` subclasses (or `BadInput` for malformed arguments).
  Error messages are one line and never contain a secret (`redact` runs in `ModelError.__init__`).

Secrets: `register_secret` adds a value (e.g. an API key) that `redact` replaces from then on, in
addition to the value of every environment variable whose name contains KEY, TOKEN or SECRET.
"""

from __future__ import annotations

import abc
import hashlib
import io
import json
import os
import re
import threading
from dataclasses import asdict, dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from meia.errors import BadInput, MeiaError

Message = Mapping[str, str]

ROLES = ("system", "user", "assistant")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
REDACTED = "[REDACTED]"
SECRET_ENV_MARKERS = ("KEY", "TOKEN", "SECRET")
MIN_SECRET_LEN = 6  # shorter values ("none", "1") are placeholders, not secrets

# ----------------------------------------------------------------------------- secrets

_secrets: set[str] = set()
_secrets_lock = threading.Lock()


def register_secret(value: str | None) -> None:
    """Make `redact` replace `value` from now on (ignored when empty or shorter than 6 chars)."""
    if value and len(value) >= MIN_SECRET_LEN:
        with _secrets_lock:
            _secrets.add(value)


def secret_values(extra: Iterable[str | None] = ()) -> list[str]:
    """All values to hide: registered ones, secret-looking env vars and `extra`, longest first."""
    values = set(v for v in extra if v and len(v) >= MIN_SECRET_LEN)
    with _secrets_lock:
        values |= _secrets
    for name, value in os.environ.items():
        upper = name.upper()
        if value and len(value) >= MIN_SECRET_LEN and any(m in upper for m in SECRET_ENV_MARKERS):
            values.add(value)
    return sorted(values, key=len, reverse=True)


def redact(text: str, extra: Iterable[str | None] = ()) -> str:
    """Return `text` with every secret (see `secret_values`) replaced by ``[REDACTED]``."""
    if not text:
        return text
    for value in secret_values(extra):
        if value in text:
            text = text.replace(value, REDACTED)
    return text


def redact_obj(obj: Any, extra: Iterable[str | None] = ()) -> Any:
    """Apply `redact` to every string inside nested dicts, lists and tuples (keys included)."""
    secrets = secret_values(extra)

    def walk(x: Any) -> Any:
        if isinstance(x, str):
            for value in secrets:
                if value in x:
                    x = x.replace(value, REDACTED)
            return x
        if isinstance(x, Mapping):
            return {walk(k): walk(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [walk(v) for v in x]
        return x

    return walk(obj)


# ----------------------------------------------------------------------------- errors


def one_line(text: str, limit: int = 400) -> str:
    """Collapse whitespace to single spaces and cut to `limit` characters."""
    text = re.sub(r"\s+", " ", str(text)).strip()
    return text if len(text) <= limit else text[: limit - 3] + "..."


class ModelError(MeiaError):
    """A model call failed. The message is one line, names what failed and has no secrets."""

    def __init__(self, message: str, *, status_code: int | None = None, attempts: int | None = None):
        super().__init__(redact(one_line(message)))
        self.status_code = status_code
        self.attempts = attempts


class ModelTimeout(ModelError):
    """The server did not answer within the configured time-out."""


class ModelRateLimited(ModelError):
    """The server kept answering HTTP 429 until the retries were used up."""


class ModelUnavailable(ModelError):
    """The server could not be reached or kept failing (5xx) until the retries were used up."""


class ModelAuthError(ModelError):
    """The server rejected the credentials (HTTP 401/403)."""


class ModelBadResponse(ModelError):
    """The server answered, but not with a usable completion (or the text is not the JSON asked for)."""


class MissingApiKey(ModelError, BadInput):
    """No API key in the environment; the message says which variable to set."""


# ----------------------------------------------------------------------------- reply


def empty_usage() -> dict[str, int]:
    return {"prompt_tokens": 0, "completion_tokens": 0, "total_tokens": 0}


@dataclass
class Reply:
    """One model answer.

    ``model`` names backend and model ("openai:gpt-4o", "builtin", "scripted:test"); ``usage`` has
    ``prompt_tokens``, ``completion_tokens``, ``total_tokens``; ``finish_reason`` is the raw value
    the server gave ("stop", "length", ...); ``attempts`` counts HTTP requests made for this reply.
    """

    text: str
    model: str
    usage: dict[str, int] = field(default_factory=empty_usage)
    latency_s: float = 0.0
    finish_reason: str | None = None
    attempts: int = 1

    def json(self) -> Any:
        """Parse the text as JSON (tolerating a ```json fence or prose around one object/array).

        Raises `ModelBadResponse` with the parse error when no JSON document can be found.
        """
        return parse_json_text(self.text, source=self.model)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def parse_json_text(text: str, source: str = "model") -> Any:
    """Extract and parse the JSON document in `text`; raise `ModelBadResponse` if there is none."""
    candidate = text.strip()
    fence = re.search(r"```(?:json)?\s*(.*?)```", candidate, re.DOTALL)
    if fence:
        candidate = fence.group(1).strip()
    try:
        return json.loads(candidate)
    except json.JSONDecodeError as first:
        starts = [i for i in (candidate.find("{"), candidate.find("[")) if i >= 0]
        if starts:
            try:
                value, _ = json.JSONDecoder().raw_decode(candidate[min(starts):])
                return value
            except json.JSONDecodeError:
                pass
        raise ModelBadResponse(
            f"{source} reply is not valid JSON ({first.msg} at char {first.pos}): {text[:120]!r}"
        ) from None


# ----------------------------------------------------------------------------- inputs


def check_messages(messages: Sequence[Message], images: Sequence[Any] | None = None) -> list[dict[str, str]]:
    """Validate `messages` (and that images go with a final user message); return plain dict copies."""
    if not isinstance(messages, Sequence) or isinstance(messages, (str, bytes)) or not messages:
        raise BadInput("messages must be a non-empty list of {'role', 'content'} dicts")
    out = []
    for i, m in enumerate(messages):
        if not isinstance(m, Mapping) or "role" not in m or "content" not in m:
            raise BadInput(f"message {i} must be a dict with 'role' and 'content', got {m!r:.80}")
        if m["role"] not in ROLES:
            raise BadInput(f"message {i} has role {m['role']!r}; allowed: {', '.join(ROLES)}")
        if not isinstance(m["content"], str):
            raise BadInput(f"message {i} content must be text (str), got {type(m['content']).__name__}")
        out.append({"role": m["role"], "content": m["content"]})
    if images and out[-1]["role"] != "user":
        raise BadInput("images are attached to the last message, which must have role 'user'")
    return out


def to_png(image: Any) -> bytes:
    """Return PNG bytes for PNG bytes (checked, unchanged) or an HxWx3 uint8 numpy array (encoded)."""
    if isinstance(image, (bytes, bytearray, memoryview)):
        data = bytes(image)
        if not data.startswith(PNG_SIGNATURE):
            raise BadInput("image bytes must be a PNG file (they do not start with the PNG signature)")
        return data
    if isinstance(image, np.ndarray):
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise BadInput(f"image array must be HxWx3 uint8, got shape {image.shape} dtype {image.dtype}")
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(image), mode="RGB").save(buf, format="PNG")
        return buf.getvalue()
    raise BadInput(f"an image must be PNG bytes or an HxWx3 uint8 array, got {type(image).__name__}")


def image_info(png: bytes) -> dict[str, Any]:
    """Describe a PNG without its bytes: width, height, byte count and sha256 (for transcripts)."""
    width = height = None
    if png.startswith(PNG_SIGNATURE) and len(png) >= 24:  # IHDR holds width, height big-endian
        width = int.from_bytes(png[16:20], "big")
        height = int.from_bytes(png[20:24], "big")
    return {"width": width, "height": height, "bytes": len(png), "sha256": hashlib.sha256(png).hexdigest()}


# ----------------------------------------------------------------------------- interface


class ChatModel(abc.ABC):
    """A chat model backend. Subclasses implement `chat` following the module contract.

    ``name`` is the model string reported in replies and transcripts. The registry builds backends
    with ``cls.from_spec(arg, **kwargs)``, where ``arg`` is the text after ``backend:`` (or None).
    """

    name: str = "model"

    @classmethod
    def from_spec(cls, arg: str | None, **kwargs: Any) -> "ChatModel":
        """Build from the part of the model string after the colon; override for other signatures."""
        return cls(**kwargs) if arg is None else cls(arg, **kwargs)

    @abc.abstractmethod
    def chat(
        self,
        messages: Sequence[Message],
        images: Sequence[Any] | None = None,
        schema: Mapping[str, Any] | None = None,
        **opts: Any,
    ) -> Reply:
        """Answer `messages` (with `images` on the last user message) following `schema` if given."""

    def secrets(self) -> list[str]:
        """Values this backend holds that must never be written anywhere (e.g. its API key)."""
        return []

    def close(self) -> None:
        """Release network resources; the default does nothing."""

    def __enter__(self) -> "ChatModel":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"
