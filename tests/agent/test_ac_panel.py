"""The AC-panel role: replies parsed and validated, the built-in reader and scripted VLMs guide the presses.

The panel picture is a real head-camera render from where ``move_to ac_panel`` leaves the robot;
models are faked at the boundary (`ScriptedModel`), never inside the role.
"""

from __future__ import annotations

import json

import pytest

from meia.agent.ac_panel import ACPanelGuide, ACPanelRole, ac_panel_guide, decide
from meia.agent.roles import RoleError
from meia.errors import BadInput
from meia.models import make_model
from meia.models.base import ModelTimeout
from meia.models.scripted import ScriptedModel
from meia.sim.goals import ac_goal

SKILL_POSE = (19.625, 6.075, 0.518)  # where move_to ac_panel put the robot after exploring the default cafe
ALL = ["ac_button_power", "ac_button_temp_up", "ac_button_temp_down", "ac_button_mode"]


@pytest.fixture(scope="module")
def panel_world():
    from meia.sim.world import CafeWorld

    w = CafeWorld(0)
    w.robot.set_base_pose(*SKILL_POSE)  # the head keeps its default pitch, as head_look does
    yield w
    w.close()


def view(w, **ac):
    """The head image and what `SkillRunner` hands an ``ac_guide``: (obs, buttons in view, display id, panel id)."""
    w.set_up({"ac": ac} if ac else {})
    obs = w.robot.observe("head")
    ids = {w.describe_id(int(i))[0]: int(i) for i in set(obs.segmentation.ravel().tolist()) if w.describe_id(int(i))}
    buttons = {n: i for n, i in ids.items() if n.startswith("ac_button_")}
    assert sorted(buttons) == sorted(ALL)
    return obs, buttons, ids["ac_display"], ids["ac_panel"]


def reply(press, display=None, thoughts="read the panel"):
    return {"thoughts": thoughts, "display": display, "press": press}


# ----------------------------------------------------------------------------- parsing
def test_the_parser_takes_a_fenced_reply_and_rejects_malformed_ones():
    role = ACPanelRole()
    d = role.parse('Here:\n```json\n{"thoughts": "24 COOL", "display": {"power": "on", "temperature": 24, '
                   '"mode": "COOL"}, "press": ["ac_button_temp_down"]}\n```')
    assert d.press == ["ac_button_temp_down"] and d.display == {"power": "on", "temperature": 24, "mode": "cool"}
    assert role.parse('["ac_button_power"]').press == ["ac_button_power"]
    bad = ["", "no json here", '{"press": "ac_button_power"}', '{"press": [1]}', '{"press": ["ac_button_turbo"]}',
           '{"press": ["ac_button_power", "ac_button_power", "ac_button_power", "ac_button_power", "ac_button_power"]}',
           '{"press": [], "display": {"power": "maybe"}}', '{"press": [], "display": {"temperature": 99}}',
           '{"press": [], "display": {"mode": "turbo"}}', '{"press": [], "display": "24"}', '"just text"', "[[[]]]"]
    for text in bad:
        with pytest.raises(RoleError):
            role.parse(text)
    with pytest.raises(RoleError, match="unknown button"):
        role.parse('{"press": ["ac_button_mode"]}', buttons=["ac_button_power"])  # not in view


def test_the_prompt_carries_the_wish_the_buttons_and_the_picture(panel_world):
    obs, buttons, _, _ = view(panel_world, power="on", temperature=24, mode="cool")
    role = ACPanelRole()
    messages, images = role.messages({"action": "warmer", "image": obs.rgb, "buttons": ALL})
    assert '"warmer"' in messages[-1]["content"] and "ac_button_temp_up" in messages[0]["content"]
    assert images[0].startswith(b"\x89PNG")
    assert role.schema()["properties"]["press"]["items"]["enum"] == ALL
    with pytest.raises(BadInput):
        role.messages({"action": "freeze", "image": obs.rgb})
    with pytest.raises(BadInput):
        role.messages({"action": "cooler"})  # no picture
    with pytest.raises(BadInput):
        role.messages({"action": "cooler", "image": obs.rgb, "buttons": ["ac_unit"]})


# ----------------------------------------------------------------------------- built-in decisions
@pytest.mark.parametrize("action,reading,press", [
    ("cooler", {"power": "on", "temperature": 24}, ["ac_button_temp_down"]),
    ("warmer", {"power": "on", "temperature": 24}, ["ac_button_temp_up"]),
    ("cooler", {"power": "off"}, ["ac_button_power", "ac_button_temp_down"]),
    ("cooler", {"power": "on", "temperature": 16}, []),
    ("warmer", {"power": "on", "temperature": 30}, []),
    ("on", {"power": "on", "temperature": 20}, []),
    ("on", {"power": "off"}, ["ac_button_power"]),
    ("off", {"power": "on", "temperature": 20}, ["ac_button_power"]),
    ("off", None, []),
])
def test_decide(action, reading, press):
    assert decide(action, reading)[0] == press


@pytest.mark.parametrize("setup,action", [
    ({"power": "on", "temperature": 25, "mode": "cool"}, "cooler"),
    ({"power": "off", "temperature": 22}, "warmer"),
    ({"power": "on", "temperature": 19, "mode": "heat"}, "off"),
    ({"power": "off"}, "on"),
])
def test_builtin_guidance_from_pixels_meets_the_goal(panel_world, setup, action):
    w = panel_world
    for guide in (ac_panel_guide, ACPanelGuide(make_model("builtin"))):
        obs, buttons, display_id, panel_id = view(w, **setup)
        presses = guide(action, obs, buttons, display_id, panel_id)
        for b in presses:
            w.devices.press(b)
        assert ac_goal(w, action), (guide, setup, action, presses, w.devices.ac)


def test_builtin_presses_nothing_at_the_limit(panel_world):
    obs, buttons, did, pid = view(panel_world, power="on", temperature=16, mode="cool")
    assert ac_panel_guide("cooler", obs, buttons, did, pid) == []
    assert ac_panel_guide("warmer", obs, buttons, did, pid) == ["ac_button_temp_up"]


# ----------------------------------------------------------------------------- a VLM through ChatModel
def test_a_scripted_vlm_is_asked_with_the_picture_and_its_buttons_are_validated(panel_world):
    obs, buttons, did, pid = view(panel_world, power="on", temperature=26, mode="heat")
    model = ScriptedModel([reply(["ac_button_temp_down"], {"power": "on", "temperature": 26, "mode": "heat"})])
    guide = ACPanelGuide(model)
    assert guide("cooler", obs, buttons, did, pid) == ["ac_button_temp_down"]
    call = model.calls[0]
    assert call["images"][0]["width"] == 320 and call["images"][0]["height"] == 240
    assert call["schema"]["title"] == "ac_panel" and '"cooler"' in call["messages"][-1]["content"]
    rec = guide.decisions[-1]
    assert rec["error"] is None and rec["reading"]["temperature"] == 26 and rec["display"]["temperature"] == 26


def test_a_bad_reply_gets_one_repair_and_then_nothing_is_pressed(panel_world):
    obs, buttons, did, pid = view(panel_world, power="on", temperature=22, mode="cool")
    model = ScriptedModel(["I would press the blue one", reply(["ac_button_temp_down"])])
    guide = ACPanelGuide(model)
    assert guide("cooler", obs, buttons, did, pid) == ["ac_button_temp_down"]
    assert len(model.calls) == 2 and "could not be used" in model.calls[1]["messages"][-1]["content"]
    assert model.calls[1]["images"], "the picture goes with the repair request too"

    model = ScriptedModel([reply(["ac_button_turbo"]), json.dumps({"press": ["ac_button_freeze"]})])
    guide = ACPanelGuide(model)
    assert guide("cooler", obs, buttons, did, pid) == []
    assert "rejected after one repair" in guide.decisions[-1]["error"] and "ac_button_freeze" in guide.decisions[-1]["error"]

    only_power = {"ac_button_power": buttons["ac_button_power"]}
    guide = ACPanelGuide(ScriptedModel([reply(["ac_button_mode"]), reply(["ac_button_mode"])]))
    assert guide("on", obs, only_power, did, pid) == []  # a button not in view is never pressed


def test_a_model_that_cannot_be_reached_is_reported(panel_world):
    obs, buttons, did, pid = view(panel_world)
    guide = ACPanelGuide(ScriptedModel([ModelTimeout("vlm timed out")]))
    with pytest.raises(ModelTimeout):
        guide("warmer", obs, buttons, did, pid)
    assert "timed out" in guide.decisions[-1]["error"]
