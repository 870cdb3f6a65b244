"""Seating guidance: the wish read from the guest's words, the built-in rule over MEM geometry and the guests seen,
and the LLM path against the local chat-completions server (a table that does not exist or is taken is rejected
and repaired once, then `RoleError`)."""

from __future__ import annotations

import json
import math

import pytest

from meia.agent.roles import RoleError
from meia.agent.seating import (
    SeatingRole, choose_table, interpret_wish, look_around, mem_tables, satisfies, seating_from_payload, table_listing,
)
from meia.errors import BadInput
from meia.perception.guests import GuestSightings
from meia.sim import guests as G
from meia.sim.world import CafeWorld


@pytest.mark.parametrize("words, wish", [
    ("Could you find us a spot next to the glass?", "window"),
    ("we'd love to look out at the street", "window"),
    ("somewhere away from the bar, please", "quiet"),
    ("a hushed corner for reading", "quiet"),
    ("we'd like to watch the baristas", "bar"),
    ("near the entrance, we can't stay long", "door"),
    ("anywhere is fine", None),
    (None, None),
    ("", None),
])
def test_the_wish_is_read_from_the_guests_words(words, wish):
    assert interpret_wish(words)[0] == wish


def test_paraphrases_without_the_key_words_go_through_the_sentence_model():
    wish, how = interpret_wish("we want to be left alone to chat")
    assert wish == "quiet" and "prototypes" in how
    assert interpret_wish("good morning, we would like some coffee")[0] is None


def rows(**occupied):
    """A listing of three tables: a window 2-seater, a quiet 4-seater, a bar 6-seater."""
    base = [{"table": "table_1", "x": 4.5, "y": 3.0, "seats": 2, "window_m": 3.0, "bar_m": 9.5, "door_m": 3.6, "service_m": 9.5, "robot_m": 3},
            {"table": "table_3", "x": 12.5, "y": 3.0, "seats": 4, "window_m": 3.0, "bar_m": 9.9, "door_m": 10.4, "service_m": 9.9, "robot_m": 10},
            {"table": "table_9", "x": 4.5, "y": 9.8, "seats": 6, "window_m": 9.8, "bar_m": 2.7, "door_m": 10.0, "service_m": 2.7, "robot_m": 9}]
    for r in base:
        r["occupied"] = occupied.get(r["table"], 0)
    return base


def test_builtin_rule_fits_the_group_honours_the_wish_and_skips_taken_tables():
    assert seating_from_payload({"size": 2, "wish": "by the window", "tables": rows()})["table"] == "table_1"
    assert seating_from_payload({"size": 2, "wish": None, "tables": rows()})["table"] == "table_1"  # snug fit
    assert seating_from_payload({"size": 3, "wish": "by the window", "tables": rows()})["table"] == "table_3"
    assert seating_from_payload({"size": 2, "wish": "near the bar", "tables": rows()})["table"] == "table_9"
    taken = seating_from_payload({"size": 2, "wish": "by the window", "tables": rows(table_1=1)})
    assert taken["table"] == "table_3" and not taken["look"]
    # no table meets the wish: the best fitting one, said so
    r = seating_from_payload({"size": 5, "wish": "somewhere quiet", "tables": rows()})
    assert r["table"] == "table_9" and "without it" in r["thoughts"]
    # nothing fits
    r = seating_from_payload({"size": 6, "wish": None, "tables": rows(table_9=2)})
    assert r["table"] is None and "no free table" in r["reason"]


def test_unseen_occupancy_means_go_and_look_and_a_table_seen_free_comes_first():
    unseen = rows(table_1=None, table_3=None)
    r = seating_from_payload({"size": 2, "wish": "by the window", "tables": unseen})
    assert r["table"] == "table_1" and r["look"]
    mixed = rows(table_1=None)  # table_3 seen free and by a window: no need to look
    r = seating_from_payload({"size": 2, "wish": "by the window", "tables": mixed})
    assert r["table"] == "table_3" and not r["look"]
    with pytest.raises(BadInput):
        seating_from_payload({"size": 0, "tables": rows()})


def test_mem_geometry_seats_and_wish_tags_of_the_explored_cafe(memory):
    tables = mem_tables(memory)
    with CafeWorld(0) as w:  # the truth, to check what MEM gives
        assert {t: v["seats"] for t, v in tables.items()} == {t: s.seats for t, s in w.tables.items()}
        feats = G.table_features(w)
    listing = table_listing(memory)
    for wish in ("window", "bar", "quiet", "door"):
        assert {r["table"] for r in listing if satisfies(r, wish)} == {t for t, f in feats.items() if wish in f}, wish


@pytest.fixture(scope="module")
def seen_cafe():
    """A cafe with guests at table_2 and table_6, seen by the robot looking around from the door."""
    w = CafeWorld(0)
    for table, n in (("table_2", 2), ("table_6", 2)):
        G.seat(w, G.arrive(w, n, "student"), table)
    robot = w.robot_io()
    robot.turn_to(math.pi / 2 - 0.3)
    yield w, robot
    w.close()


def sightings_in(seen_cafe, memory):
    w, robot = seen_cafe
    s = GuestSightings({n: (t["x"], t["y"]) for n, t in mem_tables(memory).items()})
    look_around(robot, s)
    return s


def test_builtin_choice_in_the_cafe_avoids_the_tables_it_saw_taken(seen_cafe, memory):
    s = sightings_in(seen_cafe, memory)
    occ = table_listing(memory, s)
    assert {r["table"]: r["occupied"] for r in occ}["table_2"] >= 1
    c = choose_table(None, memory, s, 4, "Could we sit by the window?", seen_cafe[1].pose)
    assert c.table in {"table_3"} and c.wish == "window" and c.model == "builtin" and not c.look
    c = choose_table(None, memory, s, 2, None, seen_cafe[1].pose)
    assert c.table == "table_1"


# ------------------------------------------------------------------ the LLM path
def answer(table, thoughts="fits"):
    return {"thoughts": thoughts, "table": table, "reason": f"Please follow me to {table}."}


def test_llm_choice_is_sent_the_floor_plan_and_listing_and_a_bad_table_is_repaired(llm_server, llm, seen_cafe, memory):
    s = sightings_in(seen_cafe, memory)
    llm_server.push(llm_server.reply(answer("table_99")), llm_server.reply("```json\n" + json.dumps(answer("table_3")) + "\n```"))
    c = choose_table(llm(), memory, s, 4, "by the window", seen_cafe[1].pose)
    assert c.table == "table_3" and c.model == "openai:test-model" and len(c.replies) == 2
    assert "not a table in the memory" in c.problems[0]
    first, second = llm_server.requests
    parts = first["body"]["messages"][-1]["content"]
    assert [p["type"] for p in parts] == ["text", "image_url"] and parts[1]["image_url"]["url"].startswith("data:image/png")
    assert "table_2:" in parts[0]["text"] and "TAKEN" in parts[0]["text"] and "by the window" in parts[0]["text"]
    assert "table_99" in json.dumps(second["body"]["messages"][-1])  # the repair names the problem


def test_llm_naming_an_occupied_or_too_small_table_twice_is_refused(llm_server, llm, seen_cafe, memory):
    s = sightings_in(seen_cafe, memory)
    llm_server.push(llm_server.reply(answer("table_2")), llm_server.reply(answer("table_1")))
    with pytest.raises(RoleError) as err:
        choose_table(llm(), memory, s, 4, None, seen_cafe[1].pose)
    assert "table_1 has 2 seats; the group is 4" in str(err.value)
    assert "occupied" in json.dumps(llm_server.requests[1]["body"]["messages"][-1])


def test_the_parser_rejects_what_is_not_a_table_choice():
    role = SeatingRole()
    for bad in ("", "no json", "[1, 2]", '{"table": 3}', '{"table": ["table_1"]}'):
        with pytest.raises(RoleError):
            role.parse(bad)
    assert role.parse('{"thoughts": "x", "table": " table_4 ", "reason": "r"}').table == "table_4"


def test_a_table_not_looked_at_is_walked_to_and_looked_at_before_the_group_is_led(memory):
    from meia.agent.seating import look_at_table

    with CafeWorld(0) as w:
        G.seat(w, G.arrive(w, 3, "student"), "table_3")
        robot = w.robot_io()
        robot.turn_to(-math.pi / 2)  # facing the south wall: no table seen yet
        s = GuestSightings({n: (t["x"], t["y"]) for n, t in mem_tables(memory).items()})
        look_around(robot, s, headings=[-math.pi / 2], yaws=(0.0,), pitches=(0.0,))
        first = choose_table(None, memory, s, 4, "by the window", robot.pose)
        assert first.table == "table_2" and first.look  # nearest window 4-seater, occupancy unknown
        assert look_at_table(robot, memory, s, "table_2")
        assert math.dist(robot.pose[:2], (8.5, 3.0)) < 2.0 and robot.path_length_m > 4
        second = choose_table(None, memory, s, 4, "by the window", robot.pose)
        assert second.table == "table_2" and not second.look


def test_no_prototype_or_prompt_example_echoes_a_guest_phrasing():
    """The prototypes (seating wishes, spatial question kinds), the synonyms and the prompt examples are ours: none
    equals a phrasing of guest_profiles.json or shares a 4-word run with a held-out one."""
    from importlib.resources import files

    from meia.agent.seating import WISH_PROTOTYPES
    from meia.agent.spatial import KIND_PROTOTYPES, SYNONYMS
    from meia.data.guests import load_profiles, norm_text

    profiles = load_profiles()

    def grams(text, n=4):
        w = norm_text(text).split()
        return {tuple(w[i:i + n]) for i in range(len(w) - n + 1)}

    ours = [s for bank in (WISH_PROTOTYPES, KIND_PROTOTYPES) for protos in bank.values() for s in protos]
    ours += [s for syn in SYNONYMS.values() for s in syn]
    prompts = [(files("meia.agent") / "prompts" / f"{n}.txt").read_text() for n in ("seating", "spatial")]
    every = {norm_text(t) for split in ("train", "heldout") for t in profiles.all_phrasings(split)}
    held = set().union(*(grams(t) for t in profiles.all_phrasings("heldout")))
    for s in ours:  # (booleans only: a failure must not print held-out words)
        equal, shared = norm_text(s) in every, bool(grams(s) & held)
        assert not equal, f"{s!r} is a guest phrasing"
        assert not shared, f"{s!r} shares a 4-word run with a held-out phrasing"
    for name, text in zip(("seating", "spatial"), prompts):
        shared = bool(grams(text) & held)
        assert not shared, f"prompts/{name}.txt shares a 4-word run with a held-out phrasing"
