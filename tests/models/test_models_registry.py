"""make_model: model strings, lazy imports, clear errors."""

from __future__ import annotations

import subprocess
import sys
import types

import pytest

from meia.errors import BadInput
from meia.models import registry
from meia.models.base import ChatModel, MissingApiKey, ModelError, Reply
from meia.models.openai_backend import OpenAIChatModel
from meia.models.registry import make_model, parse_spec, register_backend


def test_unknown_backend_names_the_allowed_ones():
    with pytest.raises(BadInput) as info:
        make_model("foo:bar")
    message = str(info.value)
    assert "unknown model backend 'foo'" in message
    assert "builtin" in message and "openai:<model>" in message


@pytest.mark.parametrize("spec", ["", "   ", "openai", "openai:", "openai:  "])
def test_malformed_specs(spec):
    with pytest.raises(BadInput):
        make_model(spec)


def test_parse_spec():
    assert parse_spec("builtin") == ("builtin", None)
    assert parse_spec(" OpenAI:gpt-4o ") == ("openai", "gpt-4o")
    assert parse_spec("openai:llama3.1:8b") == ("openai", "llama3.1:8b")  # Ollama tags keep their colon


def test_openai_spec_builds_a_working_backend(chat_server, api_key):
    model = make_model("openai:gpt-4o-mini", base_url=chat_server.url, timeout=2)
    assert isinstance(model, OpenAIChatModel) and model.name == "openai:gpt-4o-mini"
    assert model.chat([{"role": "user", "content": "hi"}]).text == "ok"
    assert chat_server.bodies[0]["model"] == "gpt-4o-mini"
    model.close()


def test_openai_spec_without_key_is_bad_input(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(MissingApiKey):
        make_model("openai:gpt-4o")


def test_importing_the_model_layer_is_lazy():
    code = (
        "import sys, meia.models, meia.models.registry, meia.models.transcript, meia.models.scripted\n"
        "assert 'openai' not in sys.modules, 'openai SDK imported'\n"
        "assert 'meia.agent.builtin' not in sys.modules, 'builtin imported'\n"
        "assert 'meia.models.openai_backend' not in sys.modules\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr


class FakeBuiltin(ChatModel):
    name = "builtin"

    def __init__(self, **kwargs):
        self.kwargs = kwargs

    def chat(self, messages, images=None, schema=None, **opts):
        return Reply(text="builtin answer", model=self.name)


def test_builtin_resolves_the_dotted_path_when_asked(monkeypatch):
    module = types.ModuleType("meia.agent.builtin")
    module.BuiltinModel = FakeBuiltin
    monkeypatch.setitem(sys.modules, "meia.agent.builtin", module)
    model = make_model("builtin", seed=3)
    assert isinstance(model, FakeBuiltin) and model.kwargs == {"seed": 3}
    assert make_model().chat([{"role": "user", "content": "x"}]).text == "builtin answer"


def test_unloadable_backend_is_a_clear_model_error(monkeypatch):
    monkeypatch.setitem(registry.BACKENDS, "ghost", "meia.agent.no_such_module:Ghost")
    with pytest.raises(ModelError, match="'ghost' cannot be loaded from meia.agent.no_such_module:Ghost"):
        make_model("ghost")
    monkeypatch.setitem(registry.BACKENDS, "ghost", "meia.models.base:NoSuchClass")
    with pytest.raises(ModelError, match="has no NoSuchClass"):
        make_model("ghost")


def test_register_backend(monkeypatch):
    monkeypatch.setattr(registry, "BACKENDS", dict(registry.BACKENDS))
    monkeypatch.setattr(registry, "NEEDS_ARGUMENT", set(registry.NEEDS_ARGUMENT))
    register_backend("scripted", "meia.models.scripted:ScriptedModel")
    model = make_model("scripted:planner", replies=["one"])
    assert model.name == "scripted:planner"
    assert model.chat([{"role": "user", "content": "x"}]).text == "one"
    assert "scripted" in registry.allowed()
    with pytest.raises(BadInput):
        register_backend("Bad Name", "x:y")
