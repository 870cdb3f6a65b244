"""Fixtures of the agent tests: the explored cafe memory (once a session) and a real chat server.

`agent_memory` reuses the repository-wide ``explored`` fixture when there is one and otherwise
explores the default cafe once itself (~25-45 s); tests take private deep copies (`memory`).
`llm_server` is a chat-completions server on 127.0.0.1 (http.server in a thread, port 0) that
answers POSTs from a script of ``llm_server.reply(...)`` / ``llm_server.error(...)`` items (static
methods, so test modules never import this conftest), keeping every request.
"""

from __future__ import annotations

import copy
import json
import threading
import time
from collections import deque
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

KEY_ENV = "MEIA_AGENT_TEST_KEY"
KEY = "sk-agent-SECRET-4b1d9e77c2a0f3"


@pytest.fixture(scope="session")
def agent_memory(request):
    """The default cafe (seed 0) explored from the door: a `MultimodalMemory` (do not modify)."""
    try:
        return request.getfixturevalue("explored")[0]
    except pytest.FixtureLookupError:
        pass
    from meia.control.explore import Explorer
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    with CafeWorld(0) as world:
        memory = MultimodalMemory()
        Explorer(world.robot_io(), memory).run()
    return memory


@pytest.fixture()
def memory(agent_memory):
    """A private copy of the explored memory (skills add what they see)."""
    return copy.deepcopy(agent_memory)


@pytest.fixture(scope="session")
def saved_memory(agent_memory, tmp_path_factory):
    """The explored memory saved as a folder, for ``meia run --memory``."""
    d = tmp_path_factory.mktemp("agent-memory")
    agent_memory.save(d)
    return d


@pytest.fixture()
def world():
    from meia.sim.world import CafeWorld

    w = CafeWorld(0)
    yield w
    w.close()


def reply(content, *, delay: float = 0.0, model: str = "served-model") -> dict:
    """A 200 chat completion whose message text is `content` (dicts and lists are JSON-encoded)."""
    text = content if isinstance(content, str) else json.dumps(content)
    body = {"id": "chatcmpl-agent", "object": "chat.completion", "created": int(time.time()), "model": model,
            "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
            "usage": {"prompt_tokens": 1000, "completion_tokens": 50, "total_tokens": 1050}}
    return {"status": 200, "body": json.dumps(body).encode(), "delay": delay, "headers": {}}


def error(status: int, message: str = "slow down", headers: dict | None = None) -> dict:
    body = {"error": {"message": message, "type": "test", "code": str(status)}}
    return {"status": status, "body": json.dumps(body).encode(), "delay": 0.0, "headers": headers or {}}


class LLMServer:
    """Scripted chat-completions server; `url` ends in /v1."""

    def __init__(self):
        self.requests: list[dict] = []
        self.script: deque = deque()
        self.stop = threading.Event()
        lock = threading.Lock()
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):  # noqa: N802 - http.server API
                data = self.rfile.read(int(self.headers.get("Content-Length") or 0))
                with lock:
                    outer.requests.append({"path": self.path, "headers": {k.lower(): v for k, v in self.headers.items()},
                                           "body": json.loads(data or b"null")})
                    action = outer.script.popleft() if outer.script else error(500, "script exhausted")
                if action["delay"] and outer.stop.wait(action["delay"]):
                    return
                try:
                    self.send_response(action["status"])
                    for k, v in {"Content-Type": "application/json", **action["headers"]}.items():
                        self.send_header(k, v)
                    self.send_header("Content-Length", str(len(action["body"])))
                    self.end_headers()
                    self.wfile.write(action["body"])
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def log_message(self, *args):
                pass

        class Server(ThreadingHTTPServer):
            daemon_threads = True

            def handle_error(self, request, client_address):
                pass

        self.httpd = Server(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_port}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()

    reply = staticmethod(reply)
    error = staticmethod(error)

    def push(self, *actions):
        self.script.extend(actions)

    def close(self):
        self.stop.set()
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=5)


@pytest.fixture()
def llm_server():
    server = LLMServer()
    yield server
    server.close()


@pytest.fixture()
def secret(monkeypatch):
    """(variable name, value) of a distinctive API key, set in the environment for the test."""
    monkeypatch.setenv(KEY_ENV, KEY)
    return KEY_ENV, KEY


@pytest.fixture()
def llm(llm_server, secret):
    """A factory of ``openai:test-model`` models on `llm_server`, with the test key in the environment."""
    from meia.models import make_model

    built = []

    def factory(**kwargs):
        options = {"base_url": llm_server.url, "api_key_env": KEY_ENV, "timeout": 2.0, "max_retries": 2,
                   "backoff_s": 0.05}
        options.update(kwargs)
        model = make_model("openai:test-model", **options)
        built.append(model)
        return model

    yield factory
    for model in built:
        model.close()
