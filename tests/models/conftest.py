"""A real chat-completions HTTP server on 127.0.0.1 with scripted answers, as pytest fixtures.

`chat_server` is a `ChatServer`: push answers built with its `ok(...)`, `fail(...)`, `raw(...)`
(static methods, so test modules never import this conftest); each POST
to /v1/chat/completions takes the next one (an empty script answers ``ok("ok")``). Every request
is kept in ``requests`` with its headers (lower-case names), parsed JSON body and arrival time.
"""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

TEST_KEY = "sk-meia-TEST-9f8e7d6c5b4a3f2e1d0c"


def ok(text: str = "ok", *, delay: float = 0.0, model: str = "served-model", finish_reason: str = "stop",
       usage: dict | None = None, content: Any = "__text__", choices: list | None = None) -> dict:
    """A 200 completion with `text` (or `content`, which may be None) and usage."""
    message = {"role": "assistant", "content": text if content == "__text__" else content}
    body = {
        "id": "chatcmpl-test", "object": "chat.completion", "created": int(time.time()), "model": model,
        "choices": choices if choices is not None else [
            {"index": 0, "message": message, "finish_reason": finish_reason}],
        "usage": usage if usage is not None else {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18},
    }
    return {"status": 200, "body": json.dumps(body).encode(), "delay": delay, "headers": {}}


def fail(status: int, message: str = "failure", *, headers: dict | None = None, delay: float = 0.0) -> dict:
    """An error status with an OpenAI-style JSON error body."""
    body = {"error": {"message": message, "type": "test_error", "code": str(status)}}
    return {"status": status, "body": json.dumps(body).encode(), "delay": delay, "headers": headers or {}}


def raw(status: int, body: bytes, content_type: str = "application/json") -> dict:
    """Any status with a literal body."""
    return {"status": status, "body": body, "delay": 0.0, "headers": {"Content-Type": content_type}}


class ChatServer:
    """The scripted server; `url` is the base_url to give the client (ends in /v1)."""

    def __init__(self) -> None:
        self.requests: list[dict[str, Any]] = []
        self.script: deque[Any] = deque()
        self.stopping = threading.Event()
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:  # noqa: N802 - http.server API
                length = int(self.headers.get("Content-Length") or 0)
                data = self.rfile.read(length)
                try:
                    body = json.loads(data)
                except ValueError:
                    body = None
                headers = {k.lower(): v for k, v in self.headers.items()}
                with server._lock:
                    server.requests.append({"path": self.path, "headers": headers,
                                            "body": body, "time": time.monotonic()})
                    action = server.script.popleft() if server.script else ok("ok")
                if callable(action):
                    action = action(body, headers)
                if self.path != "/v1/chat/completions":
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

    ok = staticmethod(ok)
    fail = staticmethod(fail)
    raw = staticmethod(raw)

    def push(self, *actions: Any) -> None:
        """Queue answers (dicts from ok/fail/raw, or callables (body, headers) -> dict)."""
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


@pytest.fixture
def chat_server():
    server = ChatServer().start()
    try:
        yield server
    finally:
        server.close()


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
