"""Spatial dialogue: question kinds and targets read from the words, answers from MEM geometry (where, how far,
which way, a free window table from the guests seen), the direction convention, and the LLM path on the local
chat-completions server (a target not in MEM or a taken table is rejected and repaired once)."""

from __future__ import annotations

import json
import math

import pytest

from meia.agent.roles import RoleError
from meia.agent.seating import look_around, mem_tables
from meia.agent.spatial import (
    SPATIAL_USES, SYNONYMS, answer_question, direction_words, find_target, question_kind, target_by_use,
)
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


CAFE = sorted(set(SYNONYMS) | {"door", "bar", "trash_bin"})


def read(text):
    kind = question_kind(text)[0]
    if kind == "free_window_table":
        return kind, None
    return kind, find_target(text, CAFE) or target_by_use(text, CAFE)[0]


# New wording, ours, one group a phenomenon (none is a guest phrasing or a dev-set question).
NEW_WORDING = {
    "word classes of names (synonyms, plurals, several words in the plural)": [
        ("Sorry, where are the gents?", "where", "toilet"), ("Which way to the power points?", "direction", "phone_charger"),
        ("How far off is the wastebasket?", "how_far", "trash_bin"), ("Where's the till?", "where", "bar"),
        ("Got any kleenex?", "where", "tissue_box"), ("Where are the aircon controls?", "where", "ac_panel"),
        ("Is there a couch around?", "where", "sofa"), ("Where are the croissants kept?", "where", "bread_cabinet")],
    "what the guest wants to do (the role's own word classes of uses)": [
        ("My mobile is nearly dead, help?", "where", "phone_charger"), ("Where do I chuck this wrapper?", "where", "trash_bin"),
        ("Where do I recycle this bottle?", "where", "trash_bin"),
        ("I want to step outside for a smoke, which way?", "direction", "door"),
        ("Where do I go to wash my hands?", "where", "toilet"), ("Where do I pay?", "where", "bar"),
        ("It's freezing, where can I warm the room up?", "where", "ac_panel"),
        ("Where do I turn the lamps on?", "where", "light_switch"), ("Fancy a round of poker, anything?", "where", "playing_cards"),
        ("Got anything to read?", "where", "newspaper"), ("The kids are bored, anything to keep them busy?", "where", "board_game"),
        ("I keep sneezing, anything I could use?", "where", "tissue_box"), ("Where might I unwind for a bit?", "where", "sofa"),
        ("I'm on one percent, help!", "where", "phone_charger"), ("Is there a comfier seat than this?", "where", "sofa")],
    "what the guest wants to do, by meaning (MiniLM, no cue word)": [
        ("Is there somewhere I can wipe my eyes?", "where", "tissue_box"),
        ("Where could I get my laptop powered up?", "where", "phone_charger")],
    "misspellings and text-speak": [
        ("Where's the tiolet?", "where", "toilet"), ("is there a chager anywhere", "where", "phone_charger"),
        ("hw far is the bathrom", "how_far", "toilet"), ("where r the toilets", "where", "toilet"),
        ("Am I heading the right way for the door?", "direction", "door")],  # 'heading' is a word, not 'heating'
    "the thing asked about, not a reference point or a modifier": [
        ("Which way's the bin from the door?", "direction", "trash_bin"),
        ("Is there a charger near the sofa?", "where", "phone_charger"),
        ("No bar stool for me, is there somewhere comfy?", "where", "sofa"),
        ("We would like a game of whist; any cards about?", "where", "playing_cards")],
    "the clause that asks decides (the others say what the guest did)": [
        ("We just came in through the door, where's the loo?", "where", "toilet"),
        ("It's so dark I can't read, where's somewhere I can relax?", "where", "sofa"),
        ("My phone is flat, where can I go?", "where", "phone_charger")],
    "how far: nearness of a named thing, walks and treks": [
        ("Are the loos nearby?", "how_far", "toilet"), ("Is the lav a long trek from here?", "how_far", "toilet"),
        ("Is the bar just round the corner?", "how_far", "bar"), ("How many paces to the toilets?", "how_far", "toilet"),
        ("Is the loo much further?", "how_far", "toilet"), ("Is there a way to charge my phone?", "where", "phone_charger"),
        ("Is there a toilet nearby?", "where", "toilet")],  # asking whether one exists is a 'where'
    "which way: routes, sides, being led": [
        ("Can you take me to the toilet?", "direction", "toilet"), ("What side of the cafe is the bar on?", "direction", "bar"),
        ("Should I turn left or right for the loo?", "direction", "toilet"),
        ("How do we get out of here?", "direction", "door"), ("What's the quickest way out?", "direction", "door"),
        ("Is the sofa on this side?", "direction", "sofa")],
    "a free window table: a seat word near a window word, or a seat, a window and 'free' anywhere": [
        ("Can we grab a table by the window?", "free_window_table", None), ("Any window seats going?", "free_window_table", None),
        ("Could we have a table with a view?", "free_window_table", None),
        ("Two of us. Could we get one by the glass if it's empty?", "free_window_table", None),
        ("We fancy watching the world go by, any seat free?", "free_window_table", None),
        ("Where's the window?", "where", "window")],
}


@pytest.mark.parametrize("text, kind, target", [c for cases in NEW_WORDING.values() for c in cases],
                         ids=[f"group{k}-{i}" for k, cases in enumerate(NEW_WORDING.values()) for i, _ in enumerate(cases)])
def test_new_wording(text, kind, target):
    assert read(text) == (kind, target)


def test_a_window_without_a_seat_is_no_table_question():
    assert question_kind("Is the window open?")[0] != "free_window_table"
    assert question_kind("Which side of the room are the windows on?")[0] == "direction"


def test_use_phrases_are_ours():
    """The role's use phrases (matched by meaning) share no 4-word run with a held-out guest phrasing (booleans only:
    a failure prints no held-out words)."""
    from meia.data.guests import load_profiles, norm_text

    def grams(text, n=4):
        w = norm_text(text).split()
        return {tuple(w[i:i + n]) for i in range(len(w) - n + 1)}

    held = set().union(*(grams(t) for t in load_profiles().all_phrasings("heldout")))
    shared = [p for ps in SPATIAL_USES.values() for p in ps if grams(p) & held]
    assert not shared, f"ours sharing a 4-word run with a held-out phrasing: {shared}"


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
