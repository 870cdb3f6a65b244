"""`make_model(spec)`: build a `ChatModel` from a model string such as ``builtin`` or ``openai:gpt-4o``.

A model string is ``<backend>`` or ``<backend>:<argument>``. Each backend is a ``"module:Class"``
path in `BACKENDS`, imported only when that backend is asked for, so ``import meia.models`` never
loads the OpenAI SDK or the built-in reasoner. The class is built with
``Class.from_spec(argument, **kwargs)`` (`ChatModel.from_spec` calls ``Class(argument, **kwargs)``,
or ``Class(**kwargs)`` without an argument).

Backends:
  * ``builtin`` -> ``meia.agent.builtin:BuiltinModel``: the offline, deterministic reasoner (default).
  * ``openai:<model>`` -> ``meia.models.openai_backend:OpenAIChatModel``: any OpenAI-compatible
    server; keyword arguments such as ``base_url``, ``timeout``, ``api_key_env``, ``allow_no_key``
    go to its constructor.

Add a backend with `register_backend(name, "module:Class")`.
"""

from __future__ import annotations

import importlib
import re
from typing import Any

from meia.errors import BadInput, DependencyMissing
from meia.models.base import ChatModel, ModelError

DEFAULT_MODEL = "builtin"

BACKENDS: dict[str, str] = {
    "builtin": "meia.agent.builtin:BuiltinModel",
    "openai": "meia.models.openai_backend:OpenAIChatModel",
}

# Backends that need the part after the colon (the model name on the server).
NEEDS_ARGUMENT = {"openai"}

_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


def register_backend(name: str, target: str, *, needs_argument: bool = False) -> None:
    """Make `make_model` accept ``name`` (or ``name:arg``), building the class at ``"module:Class"``."""
    if not _NAME.match(name) or target.count(":") != 1:
        raise BadInput(f"backend name must be lowercase letters/digits and target 'module:Class', "
                       f"got {name!r} -> {target!r}")
    BACKENDS[name] = target
    if needs_argument:
        NEEDS_ARGUMENT.add(name)
    else:
        NEEDS_ARGUMENT.discard(name)


def parse_spec(spec: str) -> tuple[str, str | None]:
    """Split ``backend[:argument]`` and check the backend is known; raise `BadInput` otherwise."""
    if not isinstance(spec, str) or not spec.strip():
        raise BadInput(f"model string must be non-empty; allowed backends: {allowed()}")
    backend, sep, arg = spec.strip().partition(":")
    backend = backend.strip().lower()
    if backend not in BACKENDS:
        raise BadInput(f"unknown model backend {backend!r} in {spec!r}; allowed: {allowed()}")
    arg = arg.strip() if sep else None
    if backend in NEEDS_ARGUMENT and not arg:
        raise BadInput(f"model string {spec!r} needs a model name, e.g. '{backend}:gpt-4o'")
    return backend, arg or None


def allowed() -> str:
    """The accepted model strings, for error messages and help texts."""
    return ", ".join(f"{b}:<model>" if b in NEEDS_ARGUMENT else b for b in sorted(BACKENDS))


def resolve(backend: str) -> type:
    """Import and return the class registered for `backend` (a known name)."""
    target = BACKENDS[backend]
    module_name, _, class_name = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except DependencyMissing:
        raise
    except ImportError as exc:
        raise ModelError(f"model backend {backend!r} cannot be loaded from {target}: {exc}") from None
    try:
        return getattr(module, class_name)
    except AttributeError:
        raise ModelError(f"model backend {backend!r}: {module_name} has no {class_name}") from None


def make_model(spec: str = DEFAULT_MODEL, **kwargs: Any) -> ChatModel:
    """Build the `ChatModel` named by `spec` (``builtin``, ``openai:<model>``, ...).

    Raises `BadInput` for an unknown backend or a missing model name, `DependencyMissing` when the
    backend's optional dependency is not installed, and whatever the backend raises for bad kwargs.
    """
    backend, arg = parse_spec(spec)
    cls = resolve(backend)
    factory = getattr(cls, "from_spec", None)
    if factory is not None:
        model = factory(arg, **kwargs)
    else:
        model = cls(**kwargs) if arg is None else cls(arg, **kwargs)
    if not callable(getattr(model, "chat", None)):
        raise ModelError(f"model backend {backend!r} built {type(model).__name__}, which has no chat()")
    return model
