"""The AC-panel role: from the wish and the head camera's picture of the panel, which buttons to press.

The paper has a VLM guide this sub-task. Here the role works like the other roles
(`meia.agent.roles`): a prompt template (``prompts/ac_panel.txt``) and the picture (PNG) go to any
`ChatModel`; the reply (``{"thoughts", "display", "press": [button names]}``) is parsed and
validated (only the panel's buttons in view, at most `MAX_PRESSES`), with one repair round; a reply
still unusable is reported and nothing is pressed.

The built-in reasoner reads the display from the pixels with `meia.perception.device_state`
(template matching on the rectified display) and decides with `decide`; it is registered as the
``builtin`` model's ``ac_panel`` role, and `ac_panel_guide` is the same thing without a model call.

`ACPanelGuide(model)` (and `ac_panel_guide`) has the signature of
`meia.control.skills.default_ac_guide`: ``guide(action, obs, buttons, display_id, panel_id) ->
[button names]``, so it can be passed as ``SkillRunner(ac_guide=...)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from meia.agent.builtin import BuiltinModel
from meia.agent.roles import Role, RoleError, _listing, _text, ask
from meia.domain import AC_CHANGES
from meia.errors import BadInput
from meia.models.base import ChatModel, ModelError, one_line, to_png
from meia.perception.device_state import ACReading, read_ac_panel, read_ac_power
from meia.common.ac_display import AC_BUTTON_NAMES, AC_MODES
from meia.domain.vocabulary import TEMP_MAX as AC_MAX, TEMP_MIN as AC_MIN

MAX_PRESSES = 4
"""No wish needs more than power + one temperature step; a longer reply is rejected."""
POWER, UP, DOWN = "ac_button_power", "ac_button_temp_up", "ac_button_temp_down"


@dataclass
class PanelDecision:
    """The role's answer: buttons to press in order, what the model read on the display, its reasoning."""

    press: list[str]
    display: dict | None = None
    thoughts: str = ""

    def to_dict(self) -> dict:
        return {"press": list(self.press), "display": self.display, "thoughts": self.thoughts}


def decide(action: str, reading: Mapping[str, Any] | None) -> tuple[list[str], str]:
    """The presses that carry out `action` from the display `reading` (``{"power", "temperature", ...}``)."""
    if action not in AC_CHANGES:
        raise BadInput(f"bad AC wish {action!r}; use one of {', '.join(AC_CHANGES)}")
    power = (reading or {}).get("power")
    if power not in ("on", "off"):
        return [], "the display cannot be read, so nothing is pressed"
    if action in ("on", "off"):
        if power == action:
            return [], f"the unit is already {action}"
        return [POWER], f"the unit is {power}: the power button switches it {action}"
    step = DOWN if action == "cooler" else UP
    if power == "off":
        return [POWER, step], f"the display is dark: switch the unit on, then one step {action}"
    temp = reading.get("temperature")
    limit = AC_MIN if action == "cooler" else AC_MAX
    if temp == limit:
        return [], f"the display already shows {temp}, the {'lowest' if action == 'cooler' else 'highest'} setting"
    shown = f"{temp}" if temp is not None else "an unread temperature"
    return [step], f"the display shows {shown}: one press makes it one degree {action}"


def ac_panel_from_payload(payload: Mapping[str, Any]) -> dict:
    """The built-in reasoner's reply to the ``ac_panel`` role (the reading was taken from the pixels)."""
    if not isinstance(payload, Mapping):
        raise BadInput("ac_panel payload must be an object")
    reading = payload.get("reading")
    if reading is not None and not isinstance(reading, Mapping):
        raise BadInput("ac_panel payload 'reading' must be an object or null")
    press, why = decide(payload.get("action"), reading)
    allowed = set(payload.get("buttons") or AC_BUTTON_NAMES)
    missing = [b for b in press if b not in allowed]
    if missing:
        return {"thoughts": f"{why}; but {', '.join(missing)} is not in view", "display": reading, "press": []}
    display = {k: (reading or {}).get(k) for k in ("power", "temperature", "mode")} if reading else None
    return {"thoughts": why, "display": display, "press": press}


BuiltinModel.register_role("ac_panel", ac_panel_from_payload)


class ACPanelRole(Role):
    """Wish + panel picture -> `PanelDecision`.

    Inputs: ``action`` (a wish of `AC_CHANGES`), ``image`` (PNG bytes or HxWx3 uint8), ``buttons``
    (names of the panel's buttons in view; default all four), ``reading`` (the built-in reader's
    `ACReading.to_dict()` or None: only the built-in model uses it).
    """

    name = "ac_panel"
    template = "ac_panel"
    what = "choice of AC panel buttons"

    def __init__(self, domain=None):
        super().__init__(domain)

    def buttons(self, inputs: Mapping[str, Any]) -> list[str]:
        names = list(inputs.get("buttons") or AC_BUTTON_NAMES)
        bad = [b for b in names if b not in AC_BUTTON_NAMES]
        if bad:
            raise BadInput(f"{', '.join(map(repr, bad))} are not AC panel buttons; buttons are {', '.join(AC_BUTTON_NAMES)}")
        return names

    def fields(self, inputs):
        action = inputs.get("action")
        if action not in AC_CHANGES:
            raise BadInput(f"bad AC wish {action!r}; use one of {', '.join(AC_CHANGES)}")
        return {"action": action, "buttons": ", ".join(self.buttons(inputs)), "t_min": AC_MIN, "t_max": AC_MAX}

    def images(self, inputs):
        if inputs.get("image") is None:
            raise BadInput("the ac_panel role needs the head camera's picture of the panel as 'image'")
        return [to_png(inputs["image"])]

    def payload(self, inputs):
        return {"action": inputs.get("action"), "buttons": self.buttons(inputs), "reading": inputs.get("reading")}

    def schema(self) -> dict:
        return {"title": "ac_panel", "type": "object",
                "properties": {"thoughts": {"type": "string"},
                               "display": {"type": ["object", "null"],
                                           "properties": {"power": {"type": "string", "enum": ["on", "off"]},
                                                          "temperature": {"type": ["integer", "null"]},
                                                          "mode": {"type": ["string", "null"]}}},
                               "press": {"type": "array", "items": {"type": "string", "enum": list(AC_BUTTON_NAMES)},
                                         "maxItems": MAX_PRESSES}},
                "required": ["thoughts", "display", "press"]}

    def parse(self, text: str, buttons=AC_BUTTON_NAMES) -> PanelDecision:
        doc, press = _listing(text, self.name, "press", MAX_PRESSES, "button names")
        if not all(isinstance(b, str) for b in press):
            raise RoleError(self.name, "'press' must be a list of button names")
        unknown = [b for b in press if b not in buttons]
        if unknown:
            raise RoleError(self.name, f"unknown button(s) {', '.join(repr(one_line(b, 60)) for b in unknown)}; "
                                       f"the buttons are {', '.join(buttons)}")
        return PanelDecision([str(b) for b in press], _display(doc.get("display"), self.name),
                             _text(doc.get("thoughts"), self.name, "'thoughts'"))


def _display(value: Any, role: str) -> dict | None:
    if value is None:
        return None
    if not isinstance(value, dict):
        raise RoleError(role, "'display' must be an object or null")
    power, temp, mode = value.get("power"), value.get("temperature"), value.get("mode")
    if power not in (None, "on", "off"):
        raise RoleError(role, f"display power must be 'on' or 'off', got {one_line(repr(power), 60)}")
    if temp is not None and (isinstance(temp, bool) or not isinstance(temp, (int, float)) or not AC_MIN <= temp <= AC_MAX):
        raise RoleError(role, f"display temperature must be a number in {AC_MIN}..{AC_MAX} or null, got {one_line(repr(temp), 60)}")
    if isinstance(mode, str):
        mode = mode.lower()
    if mode not in (None, *AC_MODES):
        raise RoleError(role, f"display mode must be one of {', '.join(AC_MODES)} or null, got {one_line(repr(mode), 60)}")
    return {"power": power, "temperature": None if temp is None else int(round(temp)), "mode": mode}


def _labeler(display_id: int, panel_id: int | None):
    names = {int(display_id): ("ac_display", "equipment")}
    if panel_id is not None:
        names[int(panel_id)] = ("ac_panel", "equipment")
    return names.get


def read_panel(obs, display_id: int, panel_id: int | None = None) -> dict | None:
    """The built-in reading of the display in `obs` as a dict: full (`read_ac_panel`), or just the power
    when only that can be seen (display cut by the image's border), or None."""
    labeler = _labeler(display_id, panel_id)
    reading: ACReading | None = read_ac_panel(obs, labeler)
    if reading is not None:
        return reading.to_dict()
    power = read_ac_power(obs, labeler)
    return None if power is None else {"power": power, "temperature": None, "mode": None, "confidence": 0.0}


def ac_panel_guide(action: str, obs, buttons: Mapping[str, int], display_id: int, panel_id: int | None = None) -> list[str]:
    """The built-in AC guidance (no model call): read the display's pixels, then `decide`."""
    press, _ = decide(action, read_panel(obs, display_id, panel_id))
    return [b for b in press if b in buttons]


@dataclass
class ACPanelGuide:
    """An ``ac_guide`` for `SkillRunner` that asks `model` (any `ChatModel`; None = `ac_panel_guide`).

    Every decision is kept in ``decisions`` (wish, reading, reply texts, parsed press, error). A
    reply that stays unusable after one repair round presses nothing; ``decisions[-1]["error"]`` says
    why. A failed model call (`ModelError`) is recorded and raised.
    """

    model: ChatModel | None = None
    decisions: list[dict] = field(default_factory=list)

    def __call__(self, action: str, obs, buttons: Mapping[str, int], display_id: int,
                 panel_id: int | None = None) -> list[str]:
        reading = read_panel(obs, display_id, panel_id)
        record: dict[str, Any] = {"action": action, "reading": reading, "replies": [], "press": [], "error": None}
        self.decisions.append(record)
        if self.model is None:
            record["press"] = ac_panel_guide(action, obs, buttons, display_id, panel_id)
            return list(record["press"])
        role = ACPanelRole()
        names = [b for b in AC_BUTTON_NAMES if b in buttons]
        inputs = {"action": action, "image": obs.rgb, "buttons": names, "reading": reading}
        messages, images = role.messages(inputs)
        for attempt in range(2):
            try:
                reply, _, _ = ask(role, self.model, inputs, messages, images)
            except ModelError as exc:  # a model that cannot be reached is the caller's error to report
                record["error"] = f"the model call failed: {exc}"
                raise
            record["replies"].append(reply.text)
            try:
                decision = role.parse(reply.text, buttons=names)
            except RoleError as exc:
                record["error"] = str(exc)
                messages = role.repair_messages(messages, reply.text, [str(exc)])
                continue
            record.update(press=decision.press, display=decision.display, thoughts=decision.thoughts, error=None)
            return list(decision.press)
        record["error"] = f"rejected after one repair round, nothing pressed: {record['error']}"
        return []


__all__ = ["ACPanelGuide", "ACPanelRole", "MAX_PRESSES", "PanelDecision", "ac_panel_from_payload", "ac_panel_guide",
           "decide", "read_panel"]
