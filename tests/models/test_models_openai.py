"""OpenAIChatModel against a real HTTP chat-completions server on 127.0.0.1 (see conftest.py)."""

from __future__ import annotations

import base64
import io
import socket
import time

import numpy as np
import pytest
from PIL import Image

from meia.errors import BadInput
from meia.models.base import (
    MissingApiKey,
    ModelAuthError,
    ModelBadResponse,
    ModelError,
    ModelRateLimited,
    ModelTimeout,
    ModelUnavailable,
)
from meia.models.openai_backend import OpenAIChatModel

USER = [{"role": "user", "content": "Where is the coffee machine?"}]
SCHEMA = {
    "title": "Plan",
    "type": "object",
    "properties": {"steps": {"type": "array", "items": {"type": "string"}}},
    "required": ["steps"],
}


def png_bytes(color=(200, 30, 10), size=(6, 4)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, color).save(buf, format="PNG")
    return buf.getvalue()


def decode_data_url(url: str) -> bytes:
    prefix = "data:image/png;base64,"
    assert url.startswith(prefix)
    return base64.b64decode(url[len(prefix):])


# ------------------------------------------------------------------ normal replies


def test_normal_reply_text_usage_and_model(chat_server, make_backend, api_key):
    chat_server.push(chat_server.ok("The machine is on the counter.", finish_reason="stop",
                                    usage={"prompt_tokens": 21, "completion_tokens": 9, "total_tokens": 30}))
    reply = make_backend().chat([{"role": "system", "content": "You are a waiter."}, *USER], temperature=0)
    assert reply.text == "The machine is on the counter."
    assert reply.usage == {"prompt_tokens": 21, "completion_tokens": 9, "total_tokens": 30}
    assert reply.model == "openai:served-model"
    assert reply.finish_reason == "stop"
    assert reply.attempts == 1 and reply.latency_s > 0
    (request,) = chat_server.requests
    assert request["path"] == "/v1/chat/completions"
    assert request["body"]["model"] == "test-model"
    assert request["body"]["temperature"] == 0
    assert request["body"]["messages"][1] == USER[0]
    assert "response_format" not in request["body"]


def test_png_image_arrives_as_data_url_with_same_bytes(chat_server, make_backend):
    png = png_bytes()
    make_backend(image_detail="high").chat(USER, images=[png])
    content = chat_server.bodies[0]["messages"][-1]["content"]
    assert content[0] == {"type": "text", "text": USER[0]["content"]}
    assert content[1]["type"] == "image_url" and content[1]["image_url"]["detail"] == "high"
    assert decode_data_url(content[1]["image_url"]["url"]) == png


def test_numpy_image_arrives_as_png_with_same_pixels(chat_server, make_backend):
    rng = np.random.default_rng(0)
    array = rng.integers(0, 256, size=(5, 7, 3), dtype=np.uint8)
    make_backend().chat(USER, images=[array, png_bytes()])
    parts = chat_server.bodies[0]["messages"][-1]["content"]
    assert len(parts) == 3
    decoded = np.array(Image.open(io.BytesIO(decode_data_url(parts[1]["image_url"]["url"]))).convert("RGB"))
    np.testing.assert_array_equal(decoded, array)


def test_bad_inputs_raise_bad_input(make_backend):
    model = make_backend()
    with pytest.raises(BadInput, match="unknown option"):
        model.chat(USER, temprature=0.1)
    with pytest.raises(BadInput, match="HxWx3"):
        model.chat(USER, images=[np.zeros((4, 4), dtype=np.uint8)])
    with pytest.raises(BadInput, match="last message"):
        model.chat([*USER, {"role": "assistant", "content": "hm"}], images=[png_bytes()])
    with pytest.raises(BadInput, match="schema_mode"):
        make_backend(schema_mode="xml")


# ------------------------------------------------------------------ schemas


def test_schema_is_sent_as_json_schema_response_format(chat_server, make_backend):
    chat_server.push(chat_server.ok('{"steps": ["go to counter"]}'))
    reply = make_backend().chat(USER, schema=SCHEMA)
    body = chat_server.bodies[0]
    assert body["response_format"] == {
        "type": "json_schema", "json_schema": {"name": "Plan", "schema": SCHEMA, "strict": False}}
    assert body["messages"] == USER  # the schema is not repeated in the prompt
    assert reply.json() == {"steps": ["go to counter"]}


def test_auto_mode_falls_back_to_json_object_and_remembers(chat_server, make_backend):
    srv = chat_server
    srv.push(srv.fail(400, "response_format json_schema is not supported"), srv.ok('{"steps": []}'), srv.ok("{}"))
    model = make_backend()
    assert model.chat(USER, schema=SCHEMA).json() == {"steps": []}
    model.chat(USER, schema=SCHEMA)
    first, second, third = chat_server.bodies
    assert first["response_format"]["type"] == "json_schema"
    assert second["response_format"] == {"type": "json_object"}
    assert second["messages"][0]["role"] == "system" and '"steps"' in second["messages"][0]["content"]
    assert third["response_format"] == {"type": "json_object"}  # no second try of json_schema


def test_auto_mode_falls_back_to_prompt_only(chat_server, make_backend):
    srv = chat_server
    srv.push(srv.fail(400, "bad response_format"), srv.fail(422, "json_object unsupported"), srv.ok("{}"))
    reply = make_backend().chat([{"role": "system", "content": "Plan."}, *USER], schema=SCHEMA)
    assert reply.attempts == 3
    last = chat_server.bodies[-1]
    assert "response_format" not in last
    assert last["messages"][0]["content"].startswith("Plan.") and "JSON schema" in last["messages"][0]["content"]


def test_fixed_json_schema_mode_does_not_fall_back(chat_server, make_backend):
    chat_server.push(chat_server.fail(400, "response_format rejected"))
    with pytest.raises(ModelError, match="HTTP 400: response_format rejected") as info:
        make_backend(schema_mode="json_schema").chat(USER, schema=SCHEMA)
    assert info.value.status_code == 400 and len(chat_server.requests) == 1


def test_prompt_mode_puts_schema_in_system_message(chat_server, make_backend):
    make_backend(schema_mode="prompt").chat(USER, schema=SCHEMA)
    body = chat_server.bodies[0]
    assert "response_format" not in body
    assert body["messages"][0]["role"] == "system" and '"required": ["steps"]' in body["messages"][0]["content"]


# ------------------------------------------------------------------ retries


def test_429_then_success_is_retried(chat_server, make_backend):
    chat_server.push(chat_server.fail(429, "slow down"), chat_server.ok("fine"))
    reply = make_backend().chat(USER)
    assert reply.text == "fine" and reply.attempts == 2
    assert len(chat_server.requests) == 2  # our retry only: the SDK's own retries are off


def test_500_then_success_is_retried(chat_server, make_backend):
    chat_server.push(chat_server.fail(500, "boom"), chat_server.ok("fine"))
    assert make_backend().chat(USER).text == "fine"
    assert len(chat_server.requests) == 2


def test_backoff_doubles_between_attempts(chat_server, make_backend):
    srv = chat_server
    srv.push(srv.fail(503, "busy"), srv.fail(502, "busy"), srv.fail(500, "busy"), srv.ok("fine"))
    assert make_backend(max_retries=3, backoff_s=0.1).chat(USER).attempts == 4
    times = [r["time"] for r in chat_server.requests]
    gaps = [b - a for a, b in zip(times, times[1:])]
    assert gaps[0] >= 0.09
    assert gaps[1] > 1.5 * gaps[0] and gaps[2] > 1.5 * gaps[1]


def test_retry_after_header_is_honoured(chat_server, make_backend):
    chat_server.push(chat_server.fail(429, "wait", headers={"retry-after-ms": "300"}),
                     chat_server.ok("fine"))
    make_backend(backoff_s=0.01).chat(USER)
    first, second = (r["time"] for r in chat_server.requests)
    assert second - first >= 0.28


def test_rate_limit_exhausted(chat_server, make_backend):
    chat_server.push(*[chat_server.fail(429, "quota")] * 3)
    with pytest.raises(ModelRateLimited) as info:
        make_backend(max_retries=2, backoff_s=0.01).chat(USER)
    message = str(info.value)
    assert "HTTP 429 on 3 attempt(s)" in message and "quota" in message and "\n" not in message
    assert info.value.status_code == 429 and len(chat_server.requests) == 3


def test_server_errors_exhausted(chat_server, make_backend):
    chat_server.push(*[chat_server.fail(500, "down")] * 2)
    with pytest.raises(ModelUnavailable, match="HTTP 500 on 2 attempt"):
        make_backend(max_retries=1, backoff_s=0.01).chat(USER)
    assert len(chat_server.requests) == 2


def test_client_errors_are_not_retried(chat_server, make_backend):
    chat_server.push(chat_server.fail(404, "model test-model not found"))
    with pytest.raises(ModelError, match="HTTP 404: model test-model not found"):
        make_backend().chat(USER)
    assert len(chat_server.requests) == 1


def test_connection_refused_is_unavailable(api_key):
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    model = OpenAIChatModel("m", base_url=f"http://127.0.0.1:{port}/v1", timeout=1, max_retries=1, backoff_s=0.01)
    with pytest.raises(ModelUnavailable, match="cannot connect to .* after 2 attempt"):
        model.chat(USER)


# ------------------------------------------------------------------ time-outs and bad answers


def test_timeout_raises_model_timeout_quickly(chat_server, make_backend):
    chat_server.push(chat_server.ok("late", delay=5.0))
    started = time.monotonic()
    with pytest.raises(ModelTimeout) as info:
        make_backend(timeout=0.5).chat(USER)
    assert time.monotonic() - started < 2.0
    message = str(info.value)
    assert "within 0.5 s" in message and chat_server.url in message and "test-model" in message
    assert len(chat_server.requests) == 1  # time-outs are not retried by default


def test_timeout_retried_when_enabled(chat_server, make_backend):
    chat_server.push(chat_server.ok("late", delay=5.0), chat_server.ok("on time"))
    reply = make_backend(timeout=0.5, retry_timeouts=True, backoff_s=0.01).chat(USER)
    assert reply.text == "on time" and reply.attempts == 2


def test_per_call_timeout_overrides_default(chat_server, make_backend):
    chat_server.push(chat_server.ok("late", delay=5.0))
    with pytest.raises(ModelTimeout, match="within 0.3 s"):
        make_backend(timeout=10).chat(USER, timeout=0.3)


@pytest.mark.parametrize("answer, expected", [
    (lambda s: s.raw(200, b"this is not json"), "not a JSON completion"),
    (lambda s: s.ok(choices=[]), "without choices"),
    (lambda s: s.ok(content=None, finish_reason="content_filter"), "no text .finish_reason=content_filter"),
])
def test_unusable_answers_raise_bad_response(chat_server, make_backend, answer, expected):
    chat_server.push(answer(chat_server))
    with pytest.raises(ModelBadResponse, match=expected):
        make_backend().chat(USER)


def test_missing_usage_gives_zeros(chat_server, make_backend):
    chat_server.push(chat_server.ok("hi", usage={"prompt_tokens": 4, "completion_tokens": 2}))
    assert make_backend().chat(USER).usage == {"prompt_tokens": 4, "completion_tokens": 2, "total_tokens": 6}


# ------------------------------------------------------------------ keys


def test_missing_key_is_a_clear_bad_input(monkeypatch, chat_server):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(MissingApiKey) as info:
        OpenAIChatModel("gpt-4o")
    assert isinstance(info.value, BadInput)
    assert "$OPENAI_API_KEY is not set" in str(info.value) and "allow_no_key" in str(info.value)


def test_named_key_variable_is_used(monkeypatch, chat_server):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.setenv("MEIA_TEST_LLM_KEY", "local-key-123456")
    OpenAIChatModel("m", base_url=chat_server.url, api_key_env="MEIA_TEST_LLM_KEY").chat(USER)
    assert chat_server.requests[0]["headers"]["authorization"] == "Bearer local-key-123456"


def test_local_server_without_key_needs_opt_in(monkeypatch, chat_server):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    model = OpenAIChatModel("m", base_url=chat_server.url, allow_no_key=True)
    model.chat(USER)
    assert chat_server.requests[0]["headers"]["authorization"] == "Bearer none"
    assert "none (placeholder)" in repr(model)
    with pytest.raises(BadInput, match="explicit base_url"):
        OpenAIChatModel("m", allow_no_key=True)


def test_auth_error_names_the_variable(chat_server, make_backend):
    chat_server.push(chat_server.fail(401, "invalid api key"))
    with pytest.raises(ModelAuthError, match=r"rejected the API key from \$OPENAI_API_KEY \(HTTP 401\)"):
        make_backend().chat(USER)
