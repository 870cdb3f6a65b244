"""The model layer: one `ChatModel` interface, its backends, a call transcript and a registry.

* `base`: `ChatModel`, `Reply`, the `ModelError` family, `redact` (secret hiding), image helpers.
* `registry`: `make_model("builtin" | "openai:<model>", **kwargs)`, imports backends lazily.
* `openai_backend`: `OpenAIChatModel` for any OpenAI-compatible server (imports the SDK).
* `transcript`: `Transcript` / `RecordingModel`, JSONL records of every call, secrets redacted.
* `scripted`: `ScriptedModel`, scripted replies for tests of the agent layer.

Importing this package does not import the OpenAI SDK or the built-in reasoner.
"""

from meia.models.base import (
    ChatModel,
    MissingApiKey,
    ModelAuthError,
    ModelBadResponse,
    ModelError,
    ModelRateLimited,
    ModelTimeout,
    ModelUnavailable,
    Reply,
    redact,
    register_secret,
)
from meia.models.registry import BACKENDS, DEFAULT_MODEL, make_model, register_backend
from meia.models.scripted import ScriptedModel
from meia.models.transcript import RecordingModel, Transcript

__all__ = [
    "BACKENDS",
    "DEFAULT_MODEL",
    "ChatModel",
    "MissingApiKey",
    "ModelAuthError",
    "ModelBadResponse",
    "ModelError",
    "ModelRateLimited",
    "ModelTimeout",
    "ModelUnavailable",
    "RecordingModel",
    "Reply",
    "ScriptedModel",
    "Transcript",
    "make_model",
    "redact",
    "register_backend",
    "register_secret",
]
