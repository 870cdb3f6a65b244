"""The API key reaches the server and nothing else: replies, transcripts, errors, reprs, logs."""

from __future__ import annotations

import json
import logging
import traceback

import pytest

from meia.models.base import REDACTED, ModelError, redact, redact_obj, register_secret
from meia.models.transcript import Transcript

USER = [{"role": "user", "content": "Hello"}]


def echo_key(server, text_prefix: str):
    """An answer that puts the Authorization header the server got into the reply text."""
    def answer(body, headers):
        return server.ok(f"{text_prefix} {headers.get('authorization')}")
    return answer


def echo_key_error(server, status: int):
    """An error answer whose message quotes the Authorization header (some servers do this)."""
    def answer(body, headers):
        return server.fail(status, f"key {headers.get('authorization')} refused")
    return answer


def test_key_reaches_server_but_no_output(chat_server, make_backend, api_key, tmp_path, caplog):
    caplog.set_level(logging.DEBUG)
    path = tmp_path / "run" / "transcript.jsonl"
    transcript = Transcript(path)
    backend = make_backend(timeout=0.5, max_retries=1, backoff_s=0.01)
    model = transcript.wrap(backend, role="planner")

    srv = chat_server
    srv.push(srv.ok("plain"), echo_key(srv, "you sent"), echo_key_error(srv, 401), echo_key_error(srv, 500),
             echo_key_error(srv, 500), srv.ok("late", delay=5.0))
    replies = [model.chat(USER), model.chat(USER)]
    errors = []
    for _ in range(3):  # 401, 500 twice (retried, exhausted), timeout
        with pytest.raises(ModelError) as info:
            model.chat(USER)
        errors.append(info.value)

    # The server did get the key, every time.
    assert all(r["headers"]["authorization"] == f"Bearer {api_key}" for r in chat_server.requests)
    assert len(chat_server.requests) == 6

    texts = []
    for reply in replies:
        texts += [repr(reply), json.dumps(reply.to_dict())]
    assert replies[1].text == f"you sent Bearer {REDACTED}"
    for error in errors:
        texts += [str(error), repr(error), "".join(traceback.format_exception(error))]
    assert [type(e).__name__ for e in errors] == ["ModelAuthError", "ModelUnavailable", "ModelTimeout"]
    texts += [repr(backend), str(backend), repr(model), repr(transcript), caplog.text]
    file_text = path.read_text()
    texts.append(file_text)
    for text in texts:
        assert api_key not in text
    assert REDACTED in file_text and "refused" in file_text
    assert len(Transcript.load(path)) == 5


def test_redact_env_secrets_and_registered_values(monkeypatch):
    monkeypatch.setenv("MEIA_TEST_SERVICE_TOKEN", "tok-abcdef-123")
    monkeypatch.setenv("MEIA_TEST_PLAIN", "visible-value")
    register_secret("registered-secret-xyz")
    register_secret("abc")  # too short to be a secret: ignored
    text = "a tok-abcdef-123 b registered-secret-xyz c visible-value abc"
    assert redact(text) == f"a {REDACTED} b {REDACTED} c visible-value abc"
    assert redact("extra-secret-1", extra=["extra-secret-1"]) == REDACTED
    nested = {"k": ["tok-abcdef-123", ("x", 3)], "tok-abcdef-123": None}
    assert redact_obj(nested) == {"k": [REDACTED, ["x", 3]], REDACTED: None}


def test_model_error_messages_are_one_line_and_redacted(monkeypatch):
    monkeypatch.setenv("MEIA_TEST_API_KEY", "sk-live-000111222")
    error = ModelError("server said:\n  bad key sk-live-000111222\n\tbye")
    assert str(error) == f"server said: bad key {REDACTED} bye"
