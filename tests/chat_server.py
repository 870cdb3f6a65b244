"""A real chat-completions HTTP server on 127.0.0.1 with scripted answers, and the pytest fixtures on it.

One server class, `ChatServer`, for every test of the LLM path (``tests/models`` and ``tests/agent``
import the fixtures into their conftest.py). It is http.server in a daemon thread on port 0; each
POST takes the next scripted answer; every request is kept in ``requests`` with its path, headers
(lower-case names), parsed JSON body (None if it is not JSON) and arrival time (``time.monotonic``).

Answers are dicts ``{"status", "body", "delay", "headers"}`` built by the static methods (so test
modules never import this file): ``ok(...)``, ``fail(...)``, ``raw(...)`` and, with the agent tests'
defaults, ``reply(...)`` and ``error(...)``; or callables ``(body, headers) -> answer``.

Fixtures:
- ``chat_server``, ``api_key``, ``make_backend`` (the models tests): an empty script answers
  ``ok("ok")``, paths other than /v1/chat/completions get a 404.
- ``llm_server``, ``secret``, ``llm`` (the agent tests): an empty script answers
  ``error(500, "script exhausted")``, every path is answered from the script.
"""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

CHAT_PATH = "/v1/chat/completions"

TEST_KEY = "sk-meia-TEST-9f8e7d6c5b4a3f2e1d0c"  # `api_key`: OPENAI_API_KEY of the models tests
AGENT_KEY_ENV = "MEIA_AGENT_TEST_KEY"  # `secret`: the agent tests' variable and value
AGENT_KEY = "sk-agent-SECRET-4b1d9e77c2a0f3"

_USAGE = {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18}
_AGENT_USAGE = {"prompt_tokens": 1000, "completion_tokens": 50, "total_tokens": 1050}


def ok(text: str = "ok", *, delay: float = 0.0, model: str = "served-model", finish_reason: str = "stop",
       usage: dict | None = None, content: Any = "__text__", choices: list | None = None,
       completion_id: str = "chatcmpl-test") -> dict:
    """A 200 completion with `text` (or `content`, which may be None) and usage."""
    message = {"role": "assistant", "content": text if content == "__text__" else content}
    body = {
        "id": completion_id, "object": "chat.completion", "created": int(time.time()), "model": model,
        "choices": choices if choices is not None else [
            {"index": 0, "message": message, "finish_reason": finish_reason}],
        "usage": usage if usage is not None else dict(_USAGE),
    }
    return {"status": 200, "body": json.dumps(body).encode(), "delay": delay, "headers": {}}


def fail(status: int, message: str = "failure", *, headers: dict | None = None, delay: float = 0.0,
         error_type: str = "test_error") -> dict:
    """An error status with an OpenAI-style JSON error body."""
    body = {"error": {"message": message, "type": error_type, "code": str(status)}}
    return {"status": status, "body": json.dumps(body).encode(), "delay": delay, "headers": headers or {}}


def raw(status: int, body: bytes, content_type: str = "application/json") -> dict:
    """Any status with a literal body."""
    return {"status": status, "body": body, "delay": 0.0, "headers": {"Content-Type": content_type}}


def reply(content: Any, *, delay: float = 0.0, model: str = "served-model") -> dict:
    """The agent tests' 200 completion: message text `content` (dicts and lists are JSON-encoded)."""
    text = content if isinstance(content, str) else json.dumps(content)
    return ok(text, delay=delay, model=model, usage=dict(_AGENT_USAGE), completion_id="chatcmpl-agent")


def error(status: int, message: str = "slow down", headers: dict | None = None) -> dict:
    """The agent tests' error answer (headers may be given positionally)."""
    return fail(status, message, headers=headers, error_type="test")


class ChatServer:
    """The scripted server; `url` is the base_url to give the client (ends in /v1).

    `when_empty` is the answer (or callable) once the script is used up, by default a fresh
    ``ok("ok")``; `route`, if not None, is the only path answered from the script (others are
    recorded, then get a 404).
    """

    ok = staticmethod(ok)
    fail = staticmethod(fail)
    raw = staticmethod(raw)
    reply = staticmethod(reply)
    error = staticmethod(error)

    def __init__(self, *, when_empty: Any = None, route: str | None = CHAT_PATH) -> None:
        self.requests: list[dict[str, Any]] = []
        self.script: deque[Any] = deque()
        self.stopping = threading.Event()
        self.when_empty = when_empty if when_empty is not None else (lambda body, headers: ok("ok"))
        self.route = route
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:  # noqa: N802 - http.server API
                length = int(self.headers.get("Content-Length") or 0)
                data = self.rfile.read(length)
                try:
                    body = json.loads(data or b"null")
                except ValueError:
                    body = None
                headers = {k.lower(): v for k, v in self.headers.items()}
                with server._lock:
                    server.requests.append({"path": self.path, "headers": headers,
                                            "body": body, "time": time.monotonic()})
                    action = server.script.popleft() if server.script else server.when_empty
                if callable(action):
                    action = action(body, headers)
                if server.route is not None and self.path != server.route:
                    action = fail(404, f"no route {self.path}")
                if action["delay"] and server.stopping.wait(action["delay"]):
                    return
                try:
                    self.send_response(action["status"])
                    reply_headers = {"Content-Type": "application/json", **action["headers"]}
                    for k, v in reply_headers.items():
                        self.send_header(k, v)
                    self.send_header("Content-Length", str(len(action["body"])))
                    self.end_headers()
                    self.wfile.write(action["body"])
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def log_message(self, *args: Any) -> None:
                pass

        class Server(ThreadingHTTPServer):
            daemon_threads = True

            def handle_error(self, request: Any, client_address: Any) -> None:
                pass

        self.httpd = Server(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_port}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05},
                                       daemon=True)

    def push(self, *actions: Any) -> None:
        """Queue answers (dicts from ok/fail/raw/reply/error, or callables (body, headers) -> dict)."""
        with self._lock:
            self.script.extend(actions)

    @property
    def bodies(self) -> list[Any]:
        return [r["body"] for r in self.requests]

    def start(self) -> "ChatServer":
        self.thread.start()
        return self

    def close(self) -> None:
        self.stopping.set()
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=5)

    def __enter__(self) -> "ChatServer":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.close()


# --- fixtures of the models tests -------------------------------------------------------------

@pytest.fixture
def chat_server():
    """A started `ChatServer` (empty script: ``ok("ok")``; only /v1/chat/completions is routed)."""
    with ChatServer() as server:
        yield server


@pytest.fixture
def api_key(monkeypatch):
    """Set a distinctive OPENAI_API_KEY for the test and return it."""
    monkeypatch.setenv("OPENAI_API_KEY", TEST_KEY)
    return TEST_KEY


@pytest.fixture
def make_backend(chat_server, api_key):
    """Factory for an OpenAIChatModel talking to `chat_server`, with short test timings."""
    from meia.models.openai_backend import OpenAIChatModel

    built = []

    def factory(**kwargs: Any) -> OpenAIChatModel:
        options = {"base_url": chat_server.url, "timeout": 2.0, "max_retries": 2, "backoff_s": 0.05}
        options.update(kwargs)
        model = OpenAIChatModel(options.pop("model", "test-model"), **options)
        built.append(model)
        return model

    yield factory
    for model in built:
        model.close()


# --- fixtures of the agent tests --------------------------------------------------------------

@pytest.fixture
def llm_server():
    """A started `ChatServer` for the agent (empty script: ``error(500, "script exhausted")``, any path)."""
    exhausted = lambda body, headers: error(500, "script exhausted")  # noqa: E731
    with ChatServer(when_empty=exhausted, route=None) as server:
        yield server


@pytest.fixture
def secret(monkeypatch):
    """(variable name, value) of a distinctive API key, set in the environment for the test."""
    monkeypatch.setenv(AGENT_KEY_ENV, AGENT_KEY)
    return AGENT_KEY_ENV, AGENT_KEY


@pytest.fixture
def llm(llm_server, secret):
    """A factory of ``openai:test-model`` models on `llm_server`, with the test key in the environment."""
    from meia.models import make_model

    built = []

    def factory(**kwargs: Any):
        options = {"base_url": llm_server.url, "api_key_env": AGENT_KEY_ENV, "timeout": 2.0, "max_retries": 2,
                   "backoff_s": 0.05}
        options.update(kwargs)
        model = make_model("openai:test-model", **options)
        built.append(model)
        return model

    yield factory
    for model in built:
        model.close()
