"""The built-in reasoner reads EQA questions in natural wording, not only in the template's words.

Cases of our own (not the dev set's, not any held-out set's): the five kinds in other words, everyday names of
things, the roles of the three things of a comparison in every order people put them, uses said in other words,
and questions that are none of the five kinds (BadInput, one line). No physics; MiniLM only for the uses.
"""

from __future__ import annotations

import json

import pytest

from meia.agent.eqa import find_objects, lexicon, parse_question, use_row, vocabulary
from meia.errors import BadInput

KIND_CASES = [
    # same_table_item
    ("What's beside the teapot?", "same_table_item", ["teapot"]),
    ("Which thing is on the table with the remote?", "same_table_item", ["remote_control"]),
    ("What is the globe next to?", "same_table_item", ["globe"]),
    ("Tell me which object shares the laptop's table.", "same_table_item", ["laptop"]),
    ("Besides the radio, what is on that table?", "same_table_item", ["radio"]),
    ("Is there anything on the same table as the thermos?", "same_table_item", ["thermos"]),
    ("Could you tell me what\u2019s sitting by the whisks?", "same_table_item", ["whisk"]),
    # same_table
    ("Is the teapot next to the tablet?", "same_table", ["teapot", "tablet"]),
    ("Do the torch and the ladle share a table?", "same_table", ["flashlight", "ladle"]),
    ("Are scissors and pen together on one table?", "same_table", ["scissors", "pen"]),
    ("Is the sponge on the tin opener's table?", "same_table", ["sponge", "can_opener"]),
    # exists
    ("Do you have any toothpicks?", "exists", ["toothpick_holder"]),
    ("Any chance there's a Rubik\u2019s cube in this caf\u00e9?", "exists", ["rubiks_cube"]),
    ("I'm looking for a stapler. Is there one?", "exists", ["stapler"]),
    ("Might there be batteries somewhere?", "exists", ["batteries"]),
    ("Is there anything like a torch here?", "exists", ["flashlight"]),
    ("Is the cafe equipped with a comb?", "exists", ["comb"]),
]

# (question, [reference, compared, other]): "is reference closer to compared than to other"
CLOSER_CASES = [
    ("Is the teapot nearer the globe than the fan?", ["teapot", "globe", "fan"]),
    ("Is the globe or the fan closer to the teapot?", ["teapot", "globe", "fan"]),
    ("Which is closer to the teapot, the globe or the fan?", ["teapot", "globe", "fan"]),
    ("Is the teapot closer to the globe or to the fan?", ["teapot", "globe", "fan"]),
    ("Is the globe closer to the teapot than the fan is?", ["teapot", "globe", "fan"]),
    ("Between the globe and the fan, which one is nearest to the teapot?", ["teapot", "globe", "fan"]),
    ("Is the distance between the teapot and the globe smaller than between the teapot and the fan?",
     ["teapot", "globe", "fan"]),
    ("Is the globe closer than the fan to the teapot?", ["teapot", "globe", "fan"]),
    ("Is the globe closer to the teapot, or is the fan?", ["teapot", "globe", "fan"]),
    # farther: the two compared things swap
    ("Is the teapot farther from the fan than from the globe?", ["teapot", "globe", "fan"]),
    ("Is the fan further away from the teapot than the globe is?", ["teapot", "globe", "fan"]),
    ("Are the binoculars a longer distance from the remote than from the mitt?",
     ["binoculars", "oven_mitt", "remote_control"]),
]

# (question, the use row it must map onto)
USE_CASES = [
    ("Is there something to light a candle with?", "light a candle"),
    ("Do you have anything for opening a bottle of beer?", "open a beer bottle"),
    ("What can I use to charge my phone?", "charge my phone"),
    ("Can I tighten a loose screw with anything here?", "tighten a loose screw"),
    ("Is there anything that would help me see in the dark?", "see in the dark"),
    ("Does the cafe have something that can be used to wash the dishes?", "wash the dishes"),
    ("Would I be able to wash the dishes with something in the cafe?", "wash the dishes"),
    ("I need to sew on a button. Is there anything that could help?", "sew on a button"),
    ("My hair is a mess; is there anything I could tidy it with?", "tidy my hair"),
    ("Is there anything around that lets me tune in to a radio station?", "tune in to a station"),
    ("If I wanted to check the date, is there anything in the cafe I could use?", "check today's date"),
    ("Is anything here usable to pop the cap off a soda?", "pop the cap off a soda bottle"),
    ("What in the cafe could I use for flipping pancakes?", "flip pancakes"),
]

NOT_A_KIND = ["What colour is the teapot?", "Where is the radio?", "Tell me a joke.", "How many chairs are there?",
              "Is the radio switched on?", "Pick up the teapot.", "Is there a toilet in the cafe?",
              "How far is the radio from the pen?", "Who left the wallet here?"]


@pytest.mark.parametrize("text,kind,objects", KIND_CASES)
def test_kinds_in_other_words(text, kind, objects):
    q = parse_question(text)
    assert (q.kind, q.objects) == (kind, objects)


@pytest.mark.parametrize("text,roles", CLOSER_CASES)
def test_closer_roles_in_every_order(text, roles):
    q = parse_question(text)
    assert (q.kind, q.objects) == ("closer", roles)


@pytest.mark.parametrize("text,row", USE_CASES)
def test_uses_in_other_words(text, row):
    q = parse_question(text)
    assert q.kind == "affordance" and q.objects == []
    got = use_row(q.use)
    assert got is not None and got["use"] == row, (q.use, got)


@pytest.mark.parametrize("text", NOT_A_KIND)
def test_none_of_the_five_kinds_is_bad_input_in_one_line(text):
    with pytest.raises(BadInput) as err:
        parse_question(text)
    msg = str(err.value)
    assert "\n" not in msg and "cannot understand" in msg and "five eqa templates" in msg


def test_unsettled_comparisons_and_turned_round_questions_are_refused():
    with pytest.raises(BadInput, match="ambiguous"):
        parse_question("The teapot, the globe, the fan: which is closer?")
    with pytest.raises(BadInput, match="different tables"):
        parse_question("Are the teapot and the globe on different tables?")
    with pytest.raises(BadInput, match="empty"):
        parse_question("   ")


def test_the_template_wording_still_reads_exactly():
    assert parse_question("Is the ice bucket closer to the tape than to the tape measure?").objects == \
        ["ice_bucket", "tape", "tape_measure"]
    q = parse_question("Is there anything in the cafe that I can use to check if I have a fever?")
    assert (q.kind, q.use) == ("affordance", "check if i have a fever")
    assert use_row(q.use)["category"] == "thermometer"


def test_lexicon_is_versioned_unambiguous_and_names_known_categories():
    from importlib.resources import files

    data = json.loads((files("meia.data") / "eqa_lexicon.json").read_text(encoding="utf-8"))
    assert data["version"] == 1 and set(data["aliases"]) <= set(vocabulary())
    owner: dict = {}
    for cat, aliases in lexicon().items():
        for a in aliases:
            assert a not in owner, f"{a!r} names both {owner.get(a)} and {cat}"
            assert a not in {c.replace("_", " ") for c in vocabulary()} or a == cat.replace("_", " ")
            owner[a] = cat
    # longest name wins: the measuring tape is not the tape
    assert [c for _, _, c in find_objects("is the measuring tape next to the tape")] == ["tape_measure", "tape"]
