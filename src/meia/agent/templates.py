"""Prompt templates: text files in ``meia/agent/prompts/``, filled with `string.Template`.

A template file holds one or more messages, each introduced by a line ``[system]``, ``[user]`` or
``[assistant]``; everything up to the next such line is that message's text. Fields are written
``$name`` or ``${name}`` and filled with `string.Template.substitute`, which never evaluates
anything, leaves the JSON braces of the in-context examples alone and does not re-read the filled
values (a guest saying "$tables" stays "$tables"). A field the caller forgot is a `TemplateError`
naming it; a literal dollar sign is written ``$$``.

    >>> from meia.agent.templates import render
    >>> msgs = render("repair", problems="step 0: unknown_skill", what="plan")
    >>> msgs[0]["role"]
    'user'
"""

from __future__ import annotations

import re
import string
from functools import lru_cache
from importlib import resources
from typing import Any, Mapping

from meia.errors import MeiaError

PROMPT_PACKAGE = "meia.agent"
PROMPT_DIR = "prompts"
_HEADER = re.compile(r"^\[(system|user|assistant)\]\s*$")
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


class TemplateError(MeiaError):
    """A prompt template is missing, malformed, or was filled without one of its fields."""


@lru_cache(maxsize=None)
def load_template(name: str) -> tuple[tuple[str, str], ...]:
    """The messages of ``prompts/<name>.txt`` as ``((role, text), ...)``, unfilled."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise TemplateError(f"bad prompt template name {name!r}")
    path = resources.files(PROMPT_PACKAGE).joinpath(PROMPT_DIR, f"{name}.txt")
    try:
        text = path.read_text(encoding="utf-8")
    except (FileNotFoundError, OSError) as exc:
        raise TemplateError(f"prompt template {name!r} not found in {PROMPT_PACKAGE}/{PROMPT_DIR}: {exc}") from None
    messages: list[tuple[str, list[str]]] = []
    for line in text.splitlines():
        match = _HEADER.match(line)
        if match:
            messages.append((match.group(1), []))
        elif messages:
            messages[-1][1].append(line)
        elif line.strip() and not line.startswith("#"):
            raise TemplateError(f"prompt template {name!r}: text before the first [system]/[user] line")
    if not messages:
        raise TemplateError(f"prompt template {name!r} has no [system]/[user] message")
    return tuple((role, "\n".join(lines).strip("\n")) for role, lines in messages)


def fields_of(name: str) -> set[str]:
    """The field names a template uses."""
    out: set[str] = set()
    for _, text in load_template(name):
        for match in string.Template.pattern.finditer(text):
            field = match.group("named") or match.group("braced")
            if field:
                out.add(field)
    return out


def fill(text: str, fields: Mapping[str, Any], template: str = "template") -> str:
    """Substitute ``$name`` fields in `text`; values are converted with `str`."""
    try:
        return string.Template(text).substitute({k: str(v) for k, v in fields.items()})
    except KeyError as exc:
        raise TemplateError(f"prompt {template!r} needs field {exc.args[0]!r}") from None
    except ValueError as exc:  # a lone "$" in the template
        raise TemplateError(f"prompt {template!r} is malformed: {exc}") from None


def render(name: str, **fields: Any) -> list[dict[str, str]]:
    """The filled messages of template `name`, ready for `ChatModel.chat`."""
    return [{"role": role, "content": fill(text, fields, name)} for role, text in load_template(name)]


def estimate_tokens(text: str) -> tuple[int, str]:
    """Prompt tokens of `text` and the method: tiktoken's ``cl100k_base`` if installed, else chars/4."""
    try:
        import tiktoken  # noqa: PLC0415 - optional
    except ImportError:
        return (len(text) + 3) // 4, "chars/4 (tiktoken not installed)"
    encoding = tiktoken.get_encoding("cl100k_base")
    return len(encoding.encode(text)), "tiktoken cl100k_base"


def image_tokens(width: int, height: int) -> int:
    """OpenAI's published estimate for one high-detail image: 85 + 170 per 512-px tile after scaling
    to fit 2048x2048 and then a 768-px shortest side."""
    if not width or not height:
        return 0
    scale = min(1.0, 2048 / max(width, height))
    w, h = width * scale, height * scale
    scale = min(1.0, 768 / min(w, h))
    w, h = w * scale, h * scale
    tiles = -(-int(w) // 512) * -(-int(h) // 512)
    return 85 + 170 * tiles


__all__ = ["TemplateError", "estimate_tokens", "fields_of", "fill", "image_tokens", "load_template", "render"]
