"""Spatial dialogue: question kinds and targets read from the words, answers from MEM geometry (where, how far,
which way, a free window table from the guests seen), the direction convention, and the LLM path on the local
chat-completions server (a target not in MEM or a taken table is rejected and repaired once)."""

from __future__ import annotations

import json
import math

import pytest

from meia.agent.roles import RoleError
from meia.agent.seating import look_around, mem_tables
from meia.agent.spatial import answer_question, direction_words, find_target, question_kind, target_by_use
from meia.errors import BadInput
from meia.perception.guests import GuestSightings
from meia.sim import guests as G
from meia.sim.world import CafeWorld


@pytest.mark.parametrize("text, kind", [
    ("Where would I find the bin?", "where"), ("Do you have a phone charger?", "where"),
    ("Is the toilet far from our table?", "how_far"), ("How far away is the counter?", "how_far"),
    ("Which way do I go for the exit?", "direction"), ("How do I get to the bar from here?", "direction"),
    ("Are there any free tables by the window?", "free_window_table"),
    ("Is a window table still available?", "free_window_table"),
])
def test_question_kinds(text, kind):
    assert question_kind(text)[0] == kind


def test_targets_by_name_synonym_and_use():
    things = ["trash_bin", "bar", "door", "coffee_machine", "napkin", "tissue_box"]
    assert find_target("where's the rubbish bin?", things) == "trash_bin"
    assert find_target("how far is the way out?", things) == "door"
    assert find_target("which way to the espresso machine", things) == "coffee_machine"
    assert find_target("what time is it?", things) is None
    assert target_by_use("where can I throw this away?", things)[0] == "trash_bin"
    assert target_by_use("I need to blow my nose", things)[0] == "tissue_box"  # the thing for it beats napkins
    assert target_by_use("Where can I charge my phone?", things)[0] == "phone_charger"


def test_direction_convention():
    g = (5.0, 5.0)
    assert direction_words(g, (9.0, 5.5), guest_yaw=0.0) == "ahead"
    assert direction_words(g, (5.0, 9.0), guest_yaw=0.0) == "to your left"
    assert direction_words(g, (5.0, 1.0), guest_yaw=0.0) == "to your right"
    assert direction_words(g, (1.0, 5.0), guest_yaw=0.0) == "behind"
    assert direction_words(g, (1.0, 5.0), guest_yaw=math.pi) == "ahead"
    assert direction_words(g, (5.3, 5.2)) == "right here"
    assert direction_words(g, (1.0, 5.0)) == "over there"  # no landmarks known


def test_builtin_answers_from_mem_geometry(memory):
    guest = (4.5, 3.8)  # seated at table_1, facing it (south)
    bin_ = memory.find("trash_bin")
    a = answer_question(None, memory, "Where is the bin?", guest, guest_yaw=-math.pi / 2)
    assert a.kind == "where" and a.target == "trash_bin" and a.model == "builtin"
    assert a.distance_m == pytest.approx(math.hypot(bin_.position[0] - guest[0], bin_.position[1] - guest[1]))
    assert a.direction == "behind" and "trash bin" in a.text and f"{a.distance_m:.0f} m" in a.text
    a = answer_question(None, memory, "Which way is the bar?", guest)
    assert a.kind == "direction" and a.target == "bar" and a.direction == "away from the door"
    assert a.text.startswith("The bar is away from the door")
    a = answer_question(None, memory, "Which way to the coffee machine?", guest)
    assert a.direction == "towards the bar"
    a = answer_question(None, memory, "Is the door far from here?", (16.5, 9.0))
    assert a.kind == "how_far" and a.target == "door" and a.distance_m > 14 and "walk" in a.text
    a = answer_question(None, memory, "Where can I charge my phone?", guest)
    assert a.target is None and "not seen" in a.text
    with pytest.raises(BadInput):
        answer_question(None, memory, "  ", guest)
    with pytest.raises(BadInput):
        answer_question(None, memory, "where is the bar?", (math.nan, 1.0))


@pytest.fixture(scope="module")
def cafe_with_guests():
    """Guests at table_1 and table_2 (window tables); a phone charger on table_5; the robot has looked at both."""
    w = CafeWorld(0)
    for table in ("table_1", "table_2"):
        G.seat(w, G.arrive(w, 2, "student"), table)
    w.add_object("phone_charger", (4.3, 6.3, 0.75))
    yield w
    w.close()


def seen(world, memory):
    robot = world.robot_io()
    s = GuestSightings({n: (t["x"], t["y"]) for n, t in mem_tables(memory).items()})
    robot.turn_to(math.pi / 2 - 0.3)
    look_around(robot, s)
    world.robot.set_base_pose(4.5, 5.1, math.pi / 2)  # the test's set-up: the robot by table_5 ...
    robot.set_joints({"neck_pitch": 0.6, "neck_yaw": 0.0})
    memory.update(robot.observe("head"), robot.label)  # ... sees what stands on it
    robot.set_joints({"neck_pitch": 0.0})
    world.robot.set_base_pose(2.0, 1.0, math.pi / 2)
    return s


def test_free_window_table_and_a_thing_on_a_table(cafe_with_guests, memory):
    s = seen(cafe_with_guests, memory)
    a = answer_question(None, memory, "Which free table is by the window?", (8.5, 7.0), sightings=s)
    assert a.kind == "free_window_table" and a.target == "table_3" and "free" in a.text
    a = answer_question(None, memory, "Where can I charge my phone?", (8.5, 7.0), sightings=s, guest_yaw=math.pi)
    assert a.target == "phone_charger_1" and a.table == "table_5" and a.direction == "ahead" and "table_5" in a.text


def test_llm_answer_with_a_made_up_target_is_repaired(llm_server, llm, memory):
    bad = {"thoughts": "a charger", "kind": "where", "target": "phone_charger_9", "answer": "On table 9."}
    good = {"thoughts": "the bin", "kind": "where", "target": "trash_bin", "answer": "The bin is by the west wall."}
    llm_server.push(llm_server.reply(bad), llm_server.reply(good))
    a = answer_question(llm(), memory, "Where can I throw this away?", (4.5, 3.8))
    assert a.target == "trash_bin" and a.text == "The bin is by the west wall." and a.model == "openai:test-model"
    assert a.distance_m > 0 and len(a.replies) == 2 and "not an object in the memory" in a.problems[0]
    first = llm_server.requests[0]["body"]["messages"]
    assert "trash_bin" in first[-1]["content"][0]["text"] and first[-1]["content"][1]["type"] == "image_url"
    assert "phone_charger_9" in json.dumps(llm_server.requests[1]["body"]["messages"][-1])


def test_llm_naming_a_taken_window_table_twice_is_refused(llm_server, llm, cafe_with_guests, memory):
    s = seen(cafe_with_guests, memory)
    taken = {"thoughts": "t", "kind": "free_window_table", "target": "table_1", "answer": "table_1 is free."}
    llm_server.push(llm_server.reply(taken), llm_server.reply(taken))
    with pytest.raises(RoleError) as err:
        answer_question(llm(), memory, "Is there a free table near the window?", (8.5, 7.0), sightings=s)
    assert "table_1 is occupied" in str(err.value)
