"""Transcript records and ScriptedModel behaviour; base helpers (images, JSON parsing)."""

from __future__ import annotations

import hashlib
import io
import json

import numpy as np
import pytest
from PIL import Image

from meia.errors import BadInput
from meia.models.base import (
    REDACTED,
    ModelBadResponse,
    ModelError,
    ModelTimeout,
    Reply,
    image_info,
    parse_json_text,
    to_png,
)
from meia.models.scripted import ScriptedModel
from meia.models.transcript import Transcript

USER = [{"role": "user", "content": "Bring a latte to table 3."}]


# ------------------------------------------------------------------ transcript


def test_transcript_records_calls_as_jsonl_without_image_bytes(tmp_path):
    path = tmp_path / "t.jsonl"
    transcript = Transcript(path)
    image = np.zeros((4, 5, 3), dtype=np.uint8)
    png = to_png(image)
    planner = transcript.wrap(ScriptedModel([{"steps": ["walk"]}], name="plan"), role="planner")
    reply = planner.chat(USER, images=[image], schema={"type": "object"}, temperature=0.2)
    assert reply.json() == {"steps": ["walk"]}

    (entry,) = Transcript.load(path)
    assert entry["seq"] == 1 and entry["role"] == "planner" and entry["model"] == "scripted:plan"
    assert entry["messages"][0]["content"] == USER[0]["content"]
    assert entry["messages"][0]["images"] == [
        {"width": 5, "height": 4, "bytes": len(png), "sha256": hashlib.sha256(png).hexdigest()}]
    assert entry["schema"] == {"type": "object"} and entry["options"] == {"temperature": 0.2}
    assert entry["reply"] == '{"steps": ["walk"]}' and entry["usage"] == reply.usage
    assert entry["error"] is None and entry["finish_reason"] == "stop"
    assert "base64" not in path.read_text()
    assert transcript.entries == [entry]


def test_transcript_records_errors_and_reraises(tmp_path):
    transcript = Transcript(tmp_path / "t.jsonl")
    vlm = transcript.wrap(ScriptedModel([ModelTimeout("no reply within 1 s"), "ok"]), role="vlm")
    with pytest.raises(ModelTimeout):
        vlm.chat(USER)
    vlm.chat(USER)
    first, second = Transcript.load(tmp_path / "t.jsonl")
    assert first["error"] == {"type": "ModelTimeout", "message": "no reply within 1 s"}
    assert first["reply"] is None and second["reply"] == "ok" and second["seq"] == 2
    summary = transcript.summary()
    assert summary["calls"] == 2 and summary["errors"] == 1
    assert summary["roles"]["vlm"]["calls"] == 2


def test_transcript_redacts_secrets_in_prompts(tmp_path, monkeypatch):
    monkeypatch.setenv("MEIA_TEST_SECRET", "hush-hush-42")

    class KeyedScripted(ScriptedModel):
        def secrets(self):
            return ["backend-own-key-77"]

    transcript = Transcript(secrets=["explicit-secret-9"])
    model = transcript.wrap(KeyedScripted(["reply with backend-own-key-77"]), role="summary")
    model.chat([{"role": "user", "content": "hush-hush-42 and explicit-secret-9"}])
    out = tmp_path / "copy.jsonl"
    transcript.save(out)
    text = out.read_text()
    for secret in ("hush-hush-42", "explicit-secret-9", "backend-own-key-77"):
        assert secret not in text
    assert text.count(REDACTED) == 3
    assert json.loads(text)["role"] == "summary"


# ------------------------------------------------------------------ scripted model


def test_scripted_replies_in_order_and_records_calls():
    model = ScriptedModel(["first", {"a": 1}, lambda messages, images, schema: messages[-1]["content"].upper()])
    assert model.chat(USER).text == "first"
    assert model.chat(USER, schema={"type": "object"}).json() == {"a": 1}
    assert model.chat(USER).text == USER[0]["content"].upper()
    assert [c["schema"] for c in model.calls] == [None, {"type": "object"}, None]
    assert model.remaining == 0
    with pytest.raises(ModelError, match="ran out of scripted replies at call 4"):
        model.chat(USER)


def test_scripted_cycle_default_usage_and_errors():
    cyc = ScriptedModel(["a", "b"], cycle=True)
    assert [cyc.chat(USER).text for _ in range(5)] == ["a", "b", "a", "b", "a"]
    dflt = ScriptedModel([], default="fallback")
    reply = dflt.chat(USER)
    assert reply.text == "fallback" and reply.model == "scripted:test"
    assert reply.usage["total_tokens"] == reply.usage["prompt_tokens"] + reply.usage["completion_tokens"] > 0
    with pytest.raises(BadInput, match="role"):
        dflt.chat([{"role": "robot", "content": "x"}])
    with pytest.raises(BadInput, match="non-empty"):
        dflt.chat([])


# ------------------------------------------------------------------ base helpers


def test_to_png_and_image_info():
    array = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    png = to_png(array)
    assert to_png(png) == png
    np.testing.assert_array_equal(np.array(Image.open(io.BytesIO(png))), array)
    info = image_info(png)
    assert (info["width"], info["height"], info["bytes"]) == (3, 2, len(png))
    with pytest.raises(BadInput, match="PNG"):
        to_png(b"GIF89a....")
    with pytest.raises(BadInput, match="uint8"):
        to_png(np.zeros((2, 2, 3), dtype=np.float32))


@pytest.mark.parametrize("text, value", [
    ('{"a": 1}', {"a": 1}),
    ('```json\n{"a": [1, 2]}\n```', {"a": [1, 2]}),
    ('Sure! Here is the plan: {"steps": ["x"]} Hope it helps.', {"steps": ["x"]}),
    ("[1, 2]", [1, 2]),
])
def test_parse_json_text(text, value):
    assert parse_json_text(text) == value


def test_reply_json_error_is_bad_response():
    with pytest.raises(ModelBadResponse, match="openai:m reply is not valid JSON"):
        Reply(text="no json here", model="openai:m").json()
