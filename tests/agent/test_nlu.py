"""The built-in reasoner's language understanding (meia.agent.nlu) and the instruction cases it is measured on."""

import json
import os
import re
import time
from collections import Counter
from importlib.resources import files

import pytest

from meia.domain import CafeDomain, goals_met, oracle_plan, parse_goals
from meia.errors import BadInput

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")

from meia.agent import nlu  # noqa: E402
from meia.agent.nlu import Understanding, understand  # noqa: E402

DOMAIN = CafeDomain.default(12)
HELDOUT_FLOOR = 0.75  # measured 27/34 when first scored, 28/34 after the prototype cleanup; see cases/README.md
CASE_KEYS = {"id", "kind", "instruction", "context", "setup", "goals"}


def _cases(name: str) -> list[dict]:
    with (files("meia.data") / "cases" / name).open(encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def _multiset(goals) -> Counter:
    return Counter(json.dumps(g, sort_keys=True) for g in goals)


def _exact_rate(cases: list[dict]) -> tuple[float, list[str]]:
    misses = [c["id"] for c in cases if _multiset(understand(c["instruction"], c["context"]).goals) != _multiset(c["goals"])]
    return 1 - len(misses) / len(cases), misses


@pytest.fixture(scope="module", autouse=True)
def model():
    return nlu.load_model()


def _served(u: Understanding, item: str, table: str) -> int:
    return sum(g == {"predicate": "served", "item": item, "target": table} for g in u.goals)


# ---------------------------------------------------------------- the case files


@pytest.mark.parametrize("name, minimum", [("instructions.jsonl", 44), ("heldout.jsonl", 30), ("heldout-v3.jsonl", 40),
                                           ("heldout-v4.jsonl", 40), ("heldout-v5.jsonl", 40), ("heldout-v6.jsonl", 40),
                                           ("heldout-v7.jsonl", 40), ("heldout-v8.jsonl", 40), ("heldout-v9.jsonl", 40),
                                           ("heldout-v10.jsonl", 40), ("heldout-v11.jsonl", 40), ("heldout-v12.jsonl", 40),
                                           ("heldout-v13.jsonl", 40), ("heldout-v14.jsonl", 40),
                                           ("heldout-v15.jsonl", 40),
                                           ("planning-v1.jsonl", 40)])
def test_case_files_follow_design_format_and_are_plannable(name, minimum):
    cases = _cases(name)
    assert len(cases) >= minimum
    assert len({c["id"] for c in cases}) == len(cases)
    for c in cases:
        assert set(c) == CASE_KEYS, c["id"]
        assert c["kind"] in ("short", "long") and isinstance(c["instruction"], str) and c["instruction"].strip()
        lo, hi = (2, 3) if c["kind"] == "short" else (3, 5)
        assert lo <= len(c["goals"]) <= hi, c["id"]
        assert DOMAIN.is_table(c["context"]["guest_table"]), c["id"]
        goals = parse_goals(DOMAIN, c["goals"])
        assert [g.to_dict() for g in goals] == c["goals"], c["id"]
        state = DOMAIN.initial_state(c["setup"])
        assert not any(goals_met(goals, state)), f"{c['id']}: a goal already holds initially"
        assert oracle_plan(DOMAIN, state, c["goals"]), c["id"]


def test_heldout_is_disjoint_from_instructions():
    tuned = {c["instruction"].lower() for c in _cases("instructions.jsonl")}
    held = _cases("heldout.jsonl")
    assert not tuned & {c["instruction"].lower() for c in held}
    assert not {c["id"] for c in _cases("instructions.jsonl")} & {c["id"] for c in held}


def test_instructions_cover_every_predicate_and_skill_several_times():
    cases = _cases("instructions.jsonl")
    kinds = Counter()
    for c in cases:
        for g in c["goals"]:
            kinds[(g["predicate"], g.get("item") or g.get("state") or g.get("change"))] += 1
    wanted = [("served", i) for i in ("coffee", "water", "milk", "bread")]
    wanted += [("ac", a) for a in ("cooler", "warmer", "on", "off")] + [("lights", "on"), ("lights", "off")]
    wanted += [("curtains", "open"), ("curtains", "closed")]
    wanted += [(p, None) for p in ("table_clean", "floor_clean", "chairs_straight")]
    for key in wanted:
        assert kinds[key] >= 3, key
    multiple = [c for c in cases if any(n > 1 for n in _multiset(g for g in c["goals"] if g["predicate"] == "served").values())]
    assert len(multiple) >= 5
    assert {c["kind"] for c in cases} == {"short", "long"}


def _words(text: str) -> list[str]:
    return re.sub(r"[^a-z0-9\s]", "", text.lower().replace("\u2019", "'")).split()


def _grams(text: str, n: int = 5) -> set[tuple[str, ...]]:
    w = _words(text)
    return {tuple(w[i:i + n]) for i in range(len(w) - n + 1)}


def _case_clauses(text: str) -> set[str]:
    """The clauses of an instruction: split at punctuation and conjunctions, and as the NLU itself splits it."""
    pieces = re.split(r"[.!?;,:\n\u2014\u2013]+|\s-+\s|\b(?:and|but|also|plus|then)\b", text.lower())
    pieces += [a["text"] for a in nlu._split(*nlu._ground(nlu._normalise(text), DOMAIN.tables, {}))]
    return {" ".join(_words(p)) for p in pieces if _words(p)}


def test_lexicon_file_is_versioned_and_loaded():
    data = json.loads((files("meia.data") / nlu.LEXICON_FILE).read_text(encoding="utf-8"))
    assert data["version"] == nlu.LEXICON_VERSION == 1
    assert nlu.THRESHOLD == data["threshold"] and nlu.MARGIN == data["margin"] and nlu.VAGUE_MARGIN == data["vague_margin"]
    assert nlu.PROTOTYPES == {k: tuple(v) for k, v in data["prototypes"].items()} and "noise" in nlu.PROTOTYPES
    assert set(data["items"]) == {"coffee", "water", "milk", "bread"}


def test_prototypes_are_not_copied_from_the_cases():
    """Held out means held out: no prototype shares a word 5-gram with, or equals a clause of, any case instruction."""
    grams, clauses = {}, {}
    names = sorted(p.name for p in files("meia.data").joinpath("cases").iterdir() if p.name.endswith(".jsonl"))
    assert {"instructions.jsonl", "heldout.jsonl", "heldout-v7.jsonl", "planning-v1.jsonl"} <= set(names)
    for name in names:
        for c in _cases(name):
            for g in _grams(c["instruction"]):
                grams.setdefault(g, c["id"])
            for cl in _case_clauses(c["instruction"]):
                clauses.setdefault(cl, c["id"])
    bad = [(intent, p, sorted({grams[g] for g in _grams(p) if g in grams} | {clauses.get(" ".join(_words(p)))} - {None}))
           for intent, protos in nlu.PROTOTYPES.items() for p in protos]
    bad = [b for b in bad if b[2]]
    assert not bad, bad


# ---------------------------------------------------------------- exact match


def test_exact_match_on_instructions():
    rate, misses = _exact_rate(_cases("instructions.jsonl"))
    print(f"\ninstructions.jsonl exact match: {rate:.3f} (misses: {misses})")
    assert rate >= 0.95, misses


def test_exact_match_on_heldout():
    rate, misses = _exact_rate(_cases("heldout.jsonl"))
    print(f"\nheldout.jsonl exact match: {rate:.3f} (misses: {misses})")
    assert rate >= HELDOUT_FLOOR, misses


# ---------------------------------------------------------------- behaviours

HERE = {"guest_table": "table_3"}


def test_indirect_heat_and_sun():
    assert understand("it's roasting in here", HERE).goals == [{"predicate": "ac", "change": "cooler"}]
    assert understand("the sun is in my eyes", HERE).goals == [{"predicate": "curtains", "state": "closed"}]
    assert understand("I'm freezing", HERE).goals == [{"predicate": "ac", "change": "warmer"}]
    assert understand("it's too dark to read my menu", HERE).goals == [{"predicate": "lights", "state": "on"}]
    assert understand("let some daylight in", HERE).goals == [{"predicate": "curtains", "state": "open"}]


def test_embeddings_map_speech_the_lexicon_does_not_know():
    u = understand("My throat is so dry.", HERE)
    assert u.goals == [{"predicate": "served", "item": "water", "target": "table_3"}]
    assert u.trace[0]["source"] == "embedding" and u.trace[0]["score"] >= nlu.THRESHOLD


def test_here_and_my_table_mean_the_guest_table():
    assert _served(understand("A latte here, please", {"guest_table": "table_7"}), "coffee", "table_7") == 1
    assert understand("my table is sticky", {"guest_table": "table_9"}).goals == [{"predicate": "table_clean", "target": "table_9"}]
    assert understand("someone knocked our chairs over", {"guest_table": "table_2"}).goals == [
        {"predicate": "chairs_straight", "target": "table_2"}]


def test_explicit_tables_win_over_the_guest_table():
    u = understand("Wipe table five and there's a puddle by table 2", HERE)
    assert _multiset(u.goals) == _multiset([{"predicate": "table_clean", "target": "table_5"},
                                            {"predicate": "floor_clean", "target": "table_2"}])


def test_multiplicity():
    assert _served(understand("two waters please", HERE), "water", "table_3") == 2
    assert _served(understand("a couple of coffees", HERE), "coffee", "table_3") == 2
    assert _served(understand("coffee for the three of us", HERE), "coffee", "table_3") == 3
    u = understand("We're four, a flat white each", HERE)
    assert _served(u, "coffee", "table_3") == 4 and len(u.requests) == 4


def test_negation_and_politeness_create_no_goal():
    for text in ("don't turn off the lights", "Please don't close the curtains", "never mind the air con",
                 "no need to wipe the table", "Thanks so much, you're lovely!", "Hello there, how are you today?"):
        assert understand(text, HERE).goals == [], text
    assert understand("a coffee, no milk", HERE).goals == [{"predicate": "served", "item": "coffee", "target": "table_3"}]


def test_unknown_parts_are_reported():
    u = understand("Could I get a unicorn? And a water.", HERE)
    assert "a unicorn" in u.unknown and u.goals == [{"predicate": "served", "item": "water", "target": "table_3"}]
    u = understand("Please wipe the table by the window", HERE)
    assert u.goals == [] and "the table by the window" in u.unknown
    grounded = understand("Please wipe the table by the window", dict(HERE, table_aliases={"the table by the window": "table_8"}))
    assert grounded.goals == [{"predicate": "table_clean", "target": "table_8"}]


def test_requests_one_phrase_per_goal_and_to_dict():
    u = understand("Could I get a latte here? And it's way too bright.", HERE)
    assert u.requests == ["serve a coffee at table_3", "turn the lights off"]
    d = u.to_dict()
    assert d["goals"] == u.goals and d["requests"] == u.requests and d["unknown"] == []
    json.dumps(d)


def test_bad_input_names_the_value():
    for empty in ("", "   "):
        with pytest.raises(BadInput, match="empty"):
            understand(empty, HERE)
    with pytest.raises(BadInput, match="table 42"):
        understand("Bring a latte to table 42", HERE)
    with pytest.raises(BadInput, match="table_13"):
        understand("a water here", {"guest_table": "table_13"})
    with pytest.raises(BadInput, match="table_5"):
        understand("a water here", {"guest_table": "table_5"}, tables=["table_1", "table_2"])


def test_custom_tables():
    u = understand("two coffees for table 2", tables=["table_1", "table_2"])
    assert _served(u, "coffee", "table_2") == 2


def test_deterministic_even_after_re_encoding():
    text = "I'm parched and it's a bit nippy. The floor by table 6 is a disaster, cheers!"
    first = understand(text, HERE).to_dict()
    nlu._MODEL["cache"].clear()
    assert understand(text, HERE).to_dict() == first
    assert understand(text, HERE).to_dict() == first


def test_fast_after_load():
    cases = _cases("heldout.jsonl")
    nlu._MODEL["cache"].clear()
    start = time.perf_counter()
    for c in cases:
        understand(c["instruction"], c["context"])
    per = (time.perf_counter() - start) / len(cases)
    print(f"\nlatency after load: {per * 1000:.1f} ms per instruction (no clause cache)")
    assert per < 0.25


def test_model_loads_offline_without_network(monkeypatch):
    """A fresh load of the packaged model and the prototype bank with every socket refused and HF offline."""
    import socket

    def refuse(*args, **kwargs):
        raise OSError("network disabled in this test")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("TRANSFORMERS_OFFLINE", "1")
    saved = dict(nlu._MODEL)
    nlu._MODEL.clear()
    try:
        assert nlu.load_model() is not saved["model"]
        u = understand("I'm parched", {"guest_table": "table_4"})
        assert u.goals == [{"predicate": "served", "item": "water", "target": "table_4"}]
        assert u.trace[0]["source"] == "embedding"
    finally:
        nlu._MODEL.clear()
        nlu._MODEL.update(saved)


# ---------------------------------------------------------------- wording the lexicon was not written for
# Sentences of our own, one group per phenomenon; none is taken from a case file or the guest profiles.


def _goals(text: str, context=None) -> Counter:
    return _multiset(understand(text, context or HERE).goals)


def _want(*specs: str) -> Counter:
    out = []
    for s in specs:
        kind, _, rest = s.partition(":")
        if kind == "served":
            item, _, n = rest.partition("@")
            out.append({"predicate": "served", "item": item, "target": f"table_{n}"})
        elif kind in ("table_clean", "floor_clean", "chairs_straight"):
            out.append({"predicate": kind, "target": f"table_{rest}"})
        else:
            out.append({"predicate": kind, ("change" if kind == "ac" else "state"): rest})
    return _multiset(out)


@pytest.mark.parametrize("text, want", [
    ("There's a puddle under table 4.", ["floor_clean:4"]),
    ("Someone spilled soda on the ground near table 8.", ["floor_clean:8"]),
    ("Juice has spilled next to us.", ["floor_clean:3"]),
    ("Some rubbish has fallen under our table.", ["floor_clean:3"]),
    ("Could you clean up around table 8? Someone dropped a plate.", ["floor_clean:8"]),
    ("The floor beside table 11 is slippery.", ["floor_clean:11"]),
    ("Table 9 is all sticky.", ["table_clean:9"]),
    ("There are crumbs on table 5.", ["table_clean:5"]),
    ("The top of table 6 is filthy.", ["table_clean:6"]),
    ("A drink has been knocked over on table 5.", ["table_clean:5"]),
    ("Table 6 has crumbs all over it and the floor under it is wet.", ["table_clean:6", "floor_clean:6"]),
    ("Please clean table 2, it's sticky.", ["table_clean:2"]),  # the second clause says why: no floor_clean
    ("I spilled my water, sorry, it's on the floor.", ["floor_clean:3"]),
    ("My son just knocked his milk off the table, it's all over the floor by table 3!", ["floor_clean:3"]),
    ("Could I grab a croissant? Oh and our table's a bit grubby.", ["served:bread@3", "table_clean:3"]),
    ("Table 4's floor is soaked.", ["floor_clean:4"]),
    ("Could you mop the floor? It's right by table 8.", ["floor_clean:8"]),  # a place alone says where the mess is
    ("We're at table 2. Someone spilled their drink on the floor next to table 6.", ["floor_clean:6"]),
])
def test_floor_or_table_top_by_where_the_mess_is(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("Please wipe table 3 and table 5.", ["table_clean:3", "table_clean:5"]),
    ("Clean tables 2 and 6, please.", ["table_clean:2", "table_clean:6"]),
    ("The floor by table 4 and table 6 is wet.", ["floor_clean:4", "floor_clean:6"]),
    ("Could you straighten the chairs at table 1 and table 12?", ["chairs_straight:1", "chairs_straight:12"]),
    ("The chairs at tables 2 and 4 are a mess.", ["chairs_straight:2", "chairs_straight:4"]),
    ("There is a puddle between table 4 and table 5.", ["floor_clean:4", "floor_clean:5"]),
    ("A water to table 2 and table 5.", ["served:water@2", "served:water@5"]),
    ("Can someone mop by table 10? And straighten the chairs at table 10 and 11.",
     ["floor_clean:10", "chairs_straight:10", "chairs_straight:11"]),
    ("A coffee for table 2 and one for table 5.", ["served:coffee@2", "served:coffee@5"]),
    ("A pastry for me and a cappuccino for table 6.", ["served:bread@3", "served:coffee@6"]),  # not "for the two of us"
    ("Two coffees, table 4.", ["served:coffee@4"] * 2),  # where they go (the old rule served two more there)
    ("A latte for me, and table 6.", ["served:coffee@3", "served:coffee@6"]),  # one more there
    ("Someone knocked a latte onto the floor next to table 7, and table 7 itself is sticky.",
     ["floor_clean:7", "table_clean:7"]),  # ", and" before a new clause is not a list of tables
])
def test_several_tables_in_one_clause(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, change", [
    ("Crank the aircon down a bit.", "cooler"),  # the temperature down
    ("Would you turn down the temperature a little?", "cooler"),
    ("Turn the heat down, please.", "cooler"),
    ("Could you turn up the AC?", "cooler"),  # the documented convention: more air conditioning
    ("It's roasting, can you turn the air conditioning up?", "cooler"),
    ("Turn the heating up, I'm frozen.", "warmer"),
    ("Push the thermostat up a couple of degrees.", "warmer"),
    ("Please crank up the heating.", "warmer"),
    ("The air is far too cool.", "warmer"),
    ("Make it less chilly, please.", "warmer"),
    ("Could it be less warm in here?", "cooler"),
    ("Can you make the room a bit colder?", "cooler"),
    ("Could you turn the air con down, it's freezing?", "warmer"),  # down = less cooling when it is too cold
    ("The air conditioning is way too strong, turn it down.", "warmer"),
    ("It's boiling, put the AC on.", "on"),  # a command beats the complaint it answers
    ("It's stuffy, turn the air con on.", "on"),
    ("Hey, the AC is off, it's really hot.", "on"),
    ("It's cold, switch the air conditioning off.", "off"),
    ("The lights are fine but it's a bit chilly.", "warmer"),  # "are fine" is no request about the lights
])
def test_ac_direction_grammar(text, change):
    assert understand(text, HERE).goals == [{"predicate": "ac", "change": change}], understand(text, HERE).trace


@pytest.mark.parametrize("text, pred, state", [
    ("It's so dim in here.", "lights", "on"),
    ("Some light would be nice.", "lights", "on"),
    ("A bit more light, please.", "lights", "on"),
    ("Could you brighten the room?", "lights", "on"),
    ("Please dim the lights.", "lights", "off"),
    ("The lights are really harsh, could you turn them down?", "lights", "off"),
    ("Pull the drapes back, please.", "curtains", "open"),
    ("Draw the curtains back.", "curtains", "open"),
    ("Put the blinds up.", "curtains", "open"),
    ("Let some light in, would you?", "curtains", "open"),
    ("Could you draw the blinds?", "curtains", "closed"),
    ("The sun is right in my eyes, could you lower the blinds?", "curtains", "closed"),
    ("Open the curtains, it's so dark.", "curtains", "open"),  # the darkness is the reason, not a second request
    ("The lights are on but it's still gloomy, open the curtains too.", "curtains", "open"),
    ("The blinds are up and the sun is in my eyes.", "curtains", "closed"),  # "are up" says how they are
])
def test_light_and_curtain_hints(text, pred, state):
    assert understand(text, HERE).goals == [{"predicate": pred, "state": state}], understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("A pastry and a latte, please.", ["served:bread@3", "served:coffee@3"]),
    ("Two scones for us.", ["served:bread@3", "served:bread@3"]),
    ("Could I get a danish and a glass of milk?", ["served:bread@3", "served:milk@3"]),
    ("Two pains au chocolat, please.", ["served:bread@3", "served:bread@3"]),
    ("Something baked would be great.", ["served:bread@3"]),
    ("Four lattes for the four of us.", ["served:coffee@3"] * 4),  # a count said is not multiplied by the party
])
def test_baked_goods_are_bread(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text", ["Do something about the air.", "Could you sort out the lights?",
                                  "Can you check the temperature?", "Please sort the air conditioning out.",
                                  "Could you do something about the heating?", "Can you look at the lights?"])
def test_vague_device_wishes_are_reported_not_guessed(text):
    u = understand(text, HERE)
    assert u.goals == [] and u.unknown and "which way" in u.unknown[0], u.trace


def test_bench_nlu_on_a_cases_file(tmp_path):
    import importlib.util

    from pathlib import Path

    spec = importlib.util.spec_from_file_location("bench_nlu", Path(__file__).parents[2] / "benchmarks" / "bench_nlu.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    setup = {"dirty_tables": ["table_4"], "spills_near": ["table_6"]}
    rows = [{"id": "a", "kind": "short", "instruction": "Wipe table 4 and mop by table 6.", "context": {"guest_table": "table_3"},
             "setup": setup, "goals": [{"predicate": "table_clean", "target": "table_4"},
                                       {"predicate": "floor_clean", "target": "table_6"}]},
            {"id": "b", "kind": "short", "instruction": "A water, please.", "context": {"guest_table": "table_3"},
             "setup": {}, "goals": [{"predicate": "served", "item": "milk", "target": "table_3"}]}]
    path = tmp_path / "c.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = bench.run(bench.cases_from_file(str(path)), str(path), 10)
    assert out["model"] == "builtin" and (out["n"], out["exact"], out["rate"]) == (2, 1, 0.5)
    assert out["failures"][0]["id"] == "b" and out["failures"][0]["got"][0]["item"] == "water"
    train = bench.cases_from_guest_train("table_3", "table_7")
    assert train and all("{table}" not in c["instruction"] for c in train)
    bad = tmp_path / "bad.jsonl"
    bad.write_text("{not json\n")
    assert bench.main(["--cases", str(bad)]) == 2


@pytest.mark.parametrize("text", ["The air feels weird.", "The temperature is odd.", "It's noisy in here.",
                                  "Something feels wrong with the room."])
def test_wishes_closest_to_the_vague_prototypes_are_asked_about(text):
    u = understand(text, HERE)
    assert u.goals == [] and u.unknown and u.trace[-1]["source"] == "vague", u.trace


def test_a_reason_after_a_negation_is_no_request():
    u = understand("Please don't turn the heating up, it's already warm; a water would be great though.", HERE)
    assert u.goals == [{"predicate": "served", "item": "water", "target": "table_3"}], u.trace
    assert understand("A water is fine for me.", HERE).goals == [{"predicate": "served", "item": "water", "target": "table_3"}]


def test_indirect_requests_still_reach_their_intent():
    for text, goal in [("It's like an igloo in here.", {"predicate": "ac", "change": "warmer"}),("I'm dying of thirst.", {"predicate": "served", "item": "water", "target": "table_3"}),
                       ("My fingers are numb.", {"predicate": "ac", "change": "warmer"}),
                       ("I can't make out the words on the page.", {"predicate": "lights", "state": "on"}),
                       ("Something wet is on the floor.", {"predicate": "floor_clean", "target": "table_3"})]:
        assert understand(text, HERE).goals == [goal], text


# ---------------------------------------------------------------- corrections, other people, places said once
# Sentences of our own (none from a case file); HERE is table_3.

@pytest.mark.parametrize("text, want", [
    ("A mocha and a scone - no wait, make it a muffin instead of the scone.", ["served:coffee@3", "served:bread@3"]),
    ("Three espressos for us, actually make that two.", ["served:coffee@3"] * 2),
    ("Could we get five lattes? Actually, one of them should be a milk instead.",
     ["served:coffee@3"] * 4 + ["served:milk@3"]),
    ("An americano - actually no, a flat white - and some toast, please.", ["served:coffee@3", "served:bread@3"]),
    ("A water for table 8, actually make it a milk.", ["served:milk@8"]),
    ("Two waters, and actually could you also bring a roll?", ["served:water@3"] * 2 + ["served:bread@3"]),
    ("Could you turn up - no, just switch on - the lights?", ["lights:on"]),
    ("A latte please, and make it a bit warmer in here.", ["served:coffee@3", "ac:warmer"]),  # no correction
])
def test_corrections_replace_what_they_correct(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("My brother is sitting at table 9. Please take him an espresso. A bun for me.",
     ["served:coffee@9", "served:bread@3"]),
    ("Our colleagues at table 6 would like a water and a croissant, and I'd like a cappuccino.",
     ["served:water@6", "served:bread@6", "served:coffee@3"]),
    ("Can we have a milk and a latte delivered to table 10?", ["served:milk@10", "served:coffee@10"]),
])
def test_other_people_and_their_tables(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("Please mop by table 4, a customer dropped their juice on the ground there.", ["floor_clean:4"]),
    ("There's litter under table 2 and another under table 11.", ["floor_clean:2", "floor_clean:11"]),
    ("Chair broken? No. Floor also wet, beside the table.", ["floor_clean:3"]),
    ("I tipped my cup over, it's all over the table top. Could you wipe it?", ["table_clean:3"]),
    ("Mop beside table 7, and wipe ours as well, there's syrup on the top.", ["floor_clean:7", "table_clean:3"]),
])
def test_where_a_mess_is_said_once(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("How come the lamps are off? It's hard to read.", ["lights:on"]),
    ("Keep the blinds open please, but the heating could go up a bit.", ["ac:warmer"]),
    ("Switch the lights off; the curtains can stay open.", ["lights:off"]),
])
def test_states_to_keep_and_complaints_as_questions(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("Could I get a macchiato and a scone. Erm, ah sorry, just the one scone.", ["served:coffee@3", "served:bread@3"]),
    ("A large mocha and a bagel... well, just a small roll then.", ["served:coffee@3", "served:bread@3"]),
    ("An espresso, a water... oh wait, forget the espresso, just the water.", ["served:water@3"]),
    ("i'll have a cappucino and an expresso pls", ["served:coffee@3"] * 2),  # common misspellings
    ("A splash of milk in a glass for my daughter please.", ["served:milk@3"]),
    ("My grandson spilled his milk on the floor, can you mop it and bring him a new one?", ["floor_clean:3", "served:milk@3"]),
    ("A water for me, ice cold if you can.", ["served:water@3"]),
    ("We are a family of three. A latte each.", ["served:coffee@3"] * 3),
    ("one flat white, two americanos. all to table 9 thx", ["served:coffee@9"] * 3),
    ("Two lattes to table 4, my parents are seated over there, and a bun for me.", ["served:coffee@4"] * 2 + ["served:bread@3"]),
    ("My husband wants a croissant, and table 6 needs a water.", ["served:bread@3", "served:water@6"]),
    ("there's cola all over our table", ["table_clean:3"]),
    ("table 7s chairs are all over the place", ["chairs_straight:7"]),
    ("The floor under table 2 is wet and the same under table 9, somebody could slip.", ["floor_clean:2", "floor_clean:9"]),
    ("Please don't touch the blinds, I love the light.", []),
    ("the lamps, off, too glaring", ["lights:off"]),
    ("its dark in this corner", ["lights:on"]),
])
def test_real_speech(text, want):
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    ("um so can i have uh one latte", ["served:coffee@3"]),  # hesitation sounds
    ("three lattes no sorry two lattes for us", ["served:coffee@3"] * 2),  # a count repaired without a comma
    ("one milk two milks actually", ["served:milk@3"] * 2),
    ("a capu chino and a crossaint please", ["served:coffee@3", "served:bread@3"]),  # misheard, split, misspelt
    ("an americano please", ["served:coffee@3"]),  # "an" + "americano" is not one misspelt word
    ("the floor by table 5 is sticky and the chairs at 5 are everywhere", ["floor_clean:5", "chairs_straight:5"]),
    ("meet me at 5 for a latte", ["served:coffee@3"]),  # no table was named: a bare 5 is not one
    ("the chairs at table 2 are all pulled out, the floor by 2 needs a mop too", ["chairs_straight:2", "floor_clean:2"]),
    ("my little one pushed her juice off the table and it went all over the floor", ["floor_clean:3"]),
    ("my son knocked a water off table 8, could you clean that up?", ["floor_clean:8"]),
    ("a mocha and a croissant, all to our table", ["served:coffee@3", "served:bread@3"]),
    ("the scone? ok one scone and a latte for me", ["served:bread@3", "served:coffee@3"]),
    ("she wants the flat white yeah a flat white", ["served:coffee@3"]),
    ("two waters for table 4, table 6 wants two as well", ["served:water@4"] * 2 + ["served:water@6"] * 2),
    ("a latte to table 2 a roll to table 5 and a milk to table 7", ["served:coffee@2", "served:bread@5", "served:milk@7"]),
    ("the floor is wet by table 1 and by table 10", ["floor_clean:1", "floor_clean:10"]),
    ("tables 4 and 9 are covered in crumbs, can you wipe both tables", ["table_clean:4", "table_clean:9"]),
    ("wipe table 6, that's where we're sitting, and table 8", ["table_clean:6", "table_clean:8"]),
    ("we'd each like an espresso and a scone, there are three of us", ["served:coffee@3"] * 3 + ["served:bread@3"] * 3),
    ("a bagel and no coffee for me thanks", ["served:bread@3"]),  # declined, not a correction
    ("my latte's getting cold, could you turn the heating up", ["ac:warmer"]),
    ("our table has milk on it, wipe it please", ["table_clean:3"]),
    ("we spilled the sugar, it's all over our table", ["table_clean:3"]),
    ("a croissant for the table", ["served:bread@3"]),  # shared: one
    ("the floor by table 7 is all wet. mop it please. same by table 9", ["floor_clean:7", "floor_clean:9"]),
    ("the chairs at table 2 are in a heap, same with the ones at table 10", ["chairs_straight:2", "chairs_straight:10"]),
    ("the glare off the sun means I can't see a thing on my tablet", ["curtains:closed"]),
    ("a milk for each of the twins please", ["served:milk@3"] * 2),
    ("four lattes for table 5 - sorry, three", ["served:coffee@5"] * 3),
    ("some scones please, two is plenty", ["served:bread@3"] * 2),
    ("a water for me, that's two glasses actually", ["served:water@3"] * 2),
    ("crumbs all over table 6 and its chairs are all over the shop", ["table_clean:6", "chairs_straight:6"]),
    ("my parents are coming to table 8 soon. please wipe that table and take two lattes over there",
     ["table_clean:8"] + ["served:coffee@8"] * 2),
    ("the boys at table 11 spilled cola on their table. their chairs are everywhere too",
     ["table_clean:11", "chairs_straight:11"]),
    ("can I order for table 2? they want a mocha and a scone", ["served:coffee@2", "served:bread@2"]),
    ("an espresso for me, here at table 9", ["served:coffee@9"]),
    ("wipe table 4 and 5 we're joining them", ["table_clean:4", "table_clean:5"]),
    ("its cold af in here", ["ac:warmer"]),
    ("it's pitch black in this corner", ["lights:on"]),
    ("the floor near table 1 is flooded, someone will slip", ["floor_clean:1"]),  # a reason, not a chair request
    ("I'd love a mocha, and could you take a scone to my sister at table 6", ["served:coffee@3", "served:bread@6"]),
    ("there's broken glass under table 9 and the stools over there are blocking the way", ["floor_clean:9", "chairs_straight:9"]),
    ("it's so dark now the sun's gone down, can barely read", ["lights:on"]),
    ("the glare is awful and it's getting warm in here", ["curtains:closed", "ac:cooler"]),
    ("a water for each of my four friends", ["served:water@3"] * 4),
    ("2 lattes n a scone pls, the chiars at our table r a mess", ["served:coffee@3"] * 2 + ["served:bread@3", "chairs_straight:3"]),
    ("there's jam smeared on table 2. sorry, I mean table 12", ["table_clean:12"]),
    ("the sun is blazing through the glass", ["curtains:closed"]),
    ("a latte for my wife, she's at table 5 because it was the only free one", ["served:coffee@5"]),
    ("my toe caught a stool sticking out at table 10", ["chairs_straight:10"]),
    ("we're joining tables 3 and 4, the chairs at both are all over the place", ["chairs_straight:3", "chairs_straight:4"]),
    ("could you sort that out for me?", []),  # no mess was told: a vague wish, asked about (below)
])
def test_spoken_orders_and_places(text, want):
    """Session 8: speech as people say it (fillers, self-repairs, misheard words, run-ons, tables said once)."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    # how a device is, said rather than asked: a hint at the other state, never that state
    ("I can't read the menu with the blinds drawn like this", ["curtains:open"]),
    ("all the lamps on the far side are off and it's gloomy", ["lights:on"]),
    ("none of the lights are on", ["lights:on"]),
    ("put the aircon on would you, it's switched off", ["ac:on"]),
    ("the ac's been off for hours and it's sweltering", ["ac:on"]),
    ("the lights are on, that's fine", []),
    ("switch the aircon on and the lights off", ["ac:on", "lights:off"]),  # a command, not a state
    # corrections and totals
    ("a muffin... nah, just a plain scone", ["served:bread@3"]),
    ("a mocha and a bagel please. oh, make that two mochas", ["served:coffee@3"] * 2 + ["served:bread@3"]),
    ("two waters and a latte. actually, make the latte a milk", ["served:water@3"] * 2 + ["served:milk@3"]),
    ("a cappuccino for me. my dad wants one too, so two cappuccinos", ["served:coffee@3"] * 2),
    ("1 flat white 1 americano please", ["served:coffee@3"] * 2),  # two drinks, not a repaired count
    ("a latte please. and turn the heating down to 22", ["served:coffee@3", "ac:cooler"]),  # no count corrected (a set point alone names no direction)
    # people at tables, and tables named with no wish
    ("my cousins at table 8 asked me to get something for them: a water and two rolls",
     ["served:water@8"] + ["served:bread@8"] * 2),
    ("we'd like to surprise the old man at table 2: could you take him a mocha?", ["served:coffee@2"]),
    ("birthday party on table 6! three lattes please", ["served:coffee@6"] * 3),
    ("my team is meeting at table 10 at noon. please wipe the table and set out two waters",
     ["table_clean:10"] + ["served:water@10"] * 2),
    ("table 9 is a disgrace", ["table_clean:9"]),  # the table itself, not people at it
    ("the children ran round tables 2 and 4 and now the chairs are everywhere", ["chairs_straight:2", "chairs_straight:4"]),
    ("table 5's top is covered in crumbs, and so is table 7's", ["table_clean:5", "table_clean:7"]),
    ("chairs all over at table 1, table 11 the same", ["chairs_straight:1", "chairs_straight:11"]),
    ("we're at tables 3 and 4, could you bring a water to each table", ["served:water@3", "served:water@4"]),
    # what a mess is, and words mended
    ("my son flung his toast off the table", ["floor_clean:3"]),
    ("I nearly tipped salt into my water, it's so dim. the lamps please", ["lights:on"]),
    ("the sun is glaring in. do something about the blinds would you", ["curtains:closed"]),
    ("a flat whtie and a mlik please", ["served:coffee@3", "served:milk@3"]),
    ("open the curtians please, it's grey in here", ["curtains:open"]),
    ("our table is in a right state", ["table_clean:3"]),
])
def test_states_people_and_totals(text, want):
    """Session 9: device states said, corrections and totals, people at tables, tables named with no wish."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    # devices: wishes, draughts, settings said, and which remedy answers which complaint
    ("it's murky in here, could you let the daylight in?", ["curtains:open"]),
    ("the air condition is broken? make it on please, I'm melting", ["ac:on"]),
    ("the aircon is blowing straight on me. I'd prefer it was turned off", ["ac:off"]),
    ("it's boiling, the heating must be set way high", ["ac:cooler"]),
    ("I'm shivering, the thermostat is on low", ["ac:warmer"]),
    ("blinds still shut since breakfast and I've been squinting at the paper", ["curtains:open"]),
    ("the sun is pouring in, and dim those lamps as well", ["curtains:closed", "lights:off"]),
    ("the lamps are harsh, turn them off please, the sun gives us enough", ["lights:off"]),
    ("could you draw the curtains, and switch the lights off. actually, leave the lights on", ["curtains:closed"]),
    ("it's glacial, kill the aircon", ["ac:off"]),
    # what is and is not an order
    ("there's a milk ring on my table", ["table_clean:3"]),
    ("a coffee. well, a cortado", ["served:coffee@3"]),
    ("one danish pastry please", ["served:bread@3"]),
    ("my brother doesn't drink coffee so just a water for him and a latte for me", ["served:water@3", "served:coffee@3"]),
    ("a mocha, no, not the mocha, an espresso", ["served:coffee@3"]),
    ("three milks for table 6, sorry, two for table 6", ["served:milk@6"] * 2),
    ("a latte to table 8 no wait make that two lattes", ["served:coffee@8"] * 2),
    # other people and their tables
    ("a scone for me please, and would you take a water over to my aunt at table 11", ["served:bread@3", "served:water@11"]),
    ("two mochas for table 4 and one for my boss at table 9", ["served:coffee@4"] * 2 + ["served:coffee@9"]),
    ("the chairs at table 6 are a shambles and my friends are about to sit there. bring them a roll each, there are three of them",
     ["chairs_straight:6"] + ["served:bread@6"] * 3),
    ("a water at table 1 and one at table 2, and a croissant at each of those tables",
     ["served:water@1", "served:water@2", "served:bread@1", "served:bread@2"]),
    ("a bun to each of the two tables, table 7 and table 8", ["served:bread@7", "served:bread@8"]),
    ("we've pushed tables 5 and 6 together, a latte at each please, and a milk at each too",
     ["served:coffee@5", "served:coffee@6", "served:milk@5", "served:milk@6"]),
    ("for my table three lattes please", ["served:coffee@3"] * 3),
    # messes and where they are
    ("the floor near table 4 has orange juice all over it", ["floor_clean:4"]),
    ("the party left table 7 and 8 in a state, could you wipe em both", ["table_clean:7", "table_clean:8"]),
    ("tables 2 and 9 are sticky, wipe them? oh, not 9, I mean table 10", ["table_clean:2", "table_clean:10"]),
    ("somebody at table 5 knocked a jug over, there's water on the floor round it", ["floor_clean:5"]),
    ("the table beside ours, table 12, is covered in sugar", ["table_clean:12"]),
    # round 2
    ("light off the window is reflecting on my tablet and I can't see a thing", ["curtains:closed"]),
    ("there's jam on the table beside the door, table 6, and the floor under it too", ["table_clean:6", "floor_clean:6"]),
    ("aircons off and it's boiling, switch it on please", ["ac:on"]),
    ("she never drinks coffee at night, so a milk for her and a mocha for me", ["served:milk@3", "served:coffee@3"]),
    ("a team lunch run: five flat whites, no wait, Ann is off sick, so four flat whites. bring it all to table 9",
     ["served:coffee@9"] * 4),
    ("could I send a little something to table 10? it's my nan's birthday. a scone and a latte", ["served:bread@10", "served:coffee@10"]),
    ("with these three kids it's mayhem, a water for each of them and an espresso for me",
     ["served:water@3"] * 3 + ["served:coffee@3"]),
    ("two milks and some cocoa... you don't have cocoa? ok just the milks then", ["served:milk@3"] * 2),
    ("she'll only eat it toasted, so a toasted bun for my girl", ["served:bread@3"]),
    ("hes over at table 2 with his brother. a roll and a mocha for me and same again for table 2",
     ["served:bread@3", "served:coffee@3", "served:bread@2", "served:coffee@2"]),
    ("it's a lovely bright day and the daylight is plenty, turn the lamps off", ["lights:off"]),
    ("the blinds are wide open and the sun is frying us", ["curtains:closed"]),
    ("we've parked the buggy at table 4, its chairs are all over the place", ["chairs_straight:4"]),
])
def test_session10_wording(text, want):
    """Session 10: daylight wishes, draughts and settings said, a sun complaint kept beside a lamp command, a device
    left as it is after a correction, item words that are no order, corrections mid-clause, other people's tables,
    tables said together, a mess told in two clauses."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    # a complaint near a command, and small talk the classifier drops
    ("the light over this table is really poor, could you open the blinds", ["curtains:open"]),
    ("what a week it has been. an americano please", ["served:coffee@3"]),
    # switches and wishes
    ("could the lamps go off for a bit, we're showing photos on the wall", ["lights:off"]),
    ("draw the curtains back please, we won't need the lights with all this sun", ["curtains:open", "lights:off"]),
    ("nothing to drink for me thanks, just a croissant", ["served:bread@3"]),
    # how tables are said
    ("could you take a latte to tabel 6", ["served:coffee@6"]),
    ("table number nine has chairs all over the place", ["chairs_straight:9"]),
    ("complaints: 1) table 4 is sticky 2) the floor by table 5 is wet", ["table_clean:4", "floor_clean:5"]),
    ("a scone for my son at table 2, we're at 3", ["served:bread@2"]),
    ("the floor by table 8 is soaked. the chairs there are in a heap too", ["floor_clean:8", "chairs_straight:8"]),
    ("table 10's top is filthy and so is table 11's", ["table_clean:10", "table_clean:11"]),
    # the same order said again
    ("four coffees for table 5 please: three cappuccinos and a mocha", ["served:coffee@5"] * 4),
    ("two mochas and a milk. oh actually make that one mocha and two milks", ["served:coffee@3"] + ["served:milk@3"] * 2),
    ("the kids just want milk, three milks", ["served:milk@3"] * 3),
    ("a big frothy coffee, a cappuccino I think it's called", ["served:coffee@3"]),
    ("a water and a bun for me. my dad at table 7 will have the same", ["served:water@3", "served:bread@3", "served:water@7",
                                                                      "served:bread@7"]),
    # a menu thing lying about is a mess, not an order
    ("there's spilt milk all over the top of table 2", ["table_clean:2"]),
    ("there's coffee under table 6, someone knocked a cup", ["floor_clean:6"]),
])
def test_session11_wording(text, want):
    """Session 11: the classifier's veto, lamps that go off or are not needed, a list of complaints, tables
    mistyped or numbered, the speaker's own table said after another's, "there" for a table, an order said again (a
    total broken down, a correction's list, a count after an uncounted item, a name for it, "the same" for another
    table), and a menu thing lying on a table or the floor."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    # tables said by number alone, typed, listed, described first
    ("the two ladies at 9 would love a scone each", ["served:bread@9"] * 2),
    ("chairs at 4 and 5 have been shoved about", ["chairs_straight:4", "chairs_straight:5"]),
    ("tbl 2 needs a wipe and t7 wants 1 americano", ["table_clean:2", "served:coffee@7"]),
    ("the table behind me, number 8, has jam smeared all over it", ["table_clean:8"]),
    ("For table 6: two milks. For table 10: one bun.", ["served:milk@6"] * 2 + ["served:bread@10"]),
    ("we're off to table 5, could you give it a wipe and put a latte there for when we sit", ["table_clean:5", "served:coffee@5"]),
    ("the bloke at table 11 says his floor is soaked, and get him a water", ["floor_clean:11", "served:water@11"]),
    # counts: corrections, totals and each
    ("a mocha and a roll. Take your time. Actually make that two rolls", ["served:coffee@3"] + ["served:bread@3"] * 2),
    ("also three waters, oh wait, four", ["served:water@3"] * 4),
    ("a latte each for the five of us. hmm, make one of them a water", ["served:coffee@3"] * 4 + ["served:water@3"]),
    ("three milks please, one for me and two for the twins", ["served:milk@3"] * 3),
    ("espressos for table 9, there's four of them", ["served:coffee@9"] * 4),
    ("one each for the two of us, americanos", ["served:coffee@3"] * 2),
    ("a milky coffee for me and my sister", ["served:coffee@3"] * 2),
    ("he'll have a water. no, he says milk. fine, a milk", ["served:milk@3"]),
    ("I'll have a flat white as well. Actually no, no flat white for me", []),
    # items that are no order
    ("a cappuccino, soy milk if there is any", ["served:coffee@3"]),
    ("could I get some milk for my tea", ["served:milk@3"]),
    ("my toddler just sent her milk flying all over the floor here", ["floor_clean:3"]),
    ("do you have croissants? two croissants then", ["served:bread@3"] * 2),
    # devices
    ("it's a bit nippy, could you turn the air con up a couple of degrees", ["ac:warmer"]),
    ("could you kill the overhead lights", ["lights:off"]),
    ("keeping the blinds down all afternoon is so gloomy", ["curtains:open"]),
    ("the sunlight through that window is blinding me", ["curtains:closed"]),
    ("way too dim to see the menu. lights please", ["lights:on"]),
    ("the heater is roaring at my feet, off please", ["ac:off"]),
    # messes
    ("table 5 is a bombsite and there's broken glass by table 6", ["table_clean:5", "floor_clean:6"]),
    ("I've tipped my juice over, it's all over the table and the floor", ["table_clean:3", "floor_clean:3"]),
])
def test_session12_wording(text, want):
    """Session 12: bare table numbers said of people or places, typed tables, a table described then numbered, a table
    said first for what follows, "there" and "him" for a table just named; corrections past an idle sentence or after
    "also", a swap out of a party's round, breakdowns of a total, plural orders for a party; milk that is for the coffee,
    a spill said with "flying", asking whether there is any; degrees on the aircon, "kill", complaints about how the
    curtains are kept, window light, a device said before "off please"; new mess words and a mess in two places."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    # who "them", "her", "their" are: the people just placed at another table
    ("the lads at six have left a massive puddle by their table and their chairs are all over", ["floor_clean:6", "chairs_straight:6"]),
    ("the family behind me at table 10 just spilt a milk on the floor, could you mop it and get them a new one",
     ["floor_clean:10", "served:milk@10"]),
    ("a mocha for Priya, she's at table 7 on her laptop", ["served:coffee@7"]),
    ("please take a water to my granddaughter, she's sat at table 2 with her dad", ["served:water@2"]),
    ("the students at 4 left mugs all over their table", ["table_clean:4"]),
    # where a mess is
    ("table 9 right behind us has a horribly sticky top", ["table_clean:9"]),
    ("and table 11 beside us has coffee spilt underneath it", ["floor_clean:11"]),
    ("the toddler smeared ice cream on the table", ["table_clean:3"]),
    ("sorry, my boots have trailed dirt all round our table", ["floor_clean:3"]),
    # one more thing, not the reason for the last
    ("pull the blinds down would you, the glare's awful, and it's rather hot too", ["curtains:closed", "ac:cooler"]),
    # how a device is, said: the reason, not a request
    ("switch the lamps back on please, someone has turned them off", ["lights:on"]),
    ("open the curtains, it feels so gloomy and shut in", ["curtains:open"]),
    ("shut the blinds please, it's pitch black outside and people are looking in", ["curtains:closed"]),
    ("close the curtains, the sun is cooking us", ["curtains:closed"]),
    # what is ordered
    ("a decaf and a teacake please", ["served:coffee@3", "served:bread@3"]),
    ("four lattes, two of them decaf", ["served:coffee@3"] * 4),
    ("two americanos, one of them a milk instead", ["served:coffee@3", "served:milk@3"]),
    ("thanks for the milk earlier, could we get another", ["served:milk@3"]),
    ("a water, a brownie, no? a croissant then", ["served:water@3", "served:bread@3"]),
    # round 2
    ("a cappuccino and a bagel. actually scrap the bagel", ["served:coffee@3"]),
    ("could you mop up the water I spilt by my chair and bring me another one?", ["floor_clean:3", "served:water@3"]),
    ("its cold, shut the curtains its dark out now anyway", ["ac:warmer", "curtains:closed"]),
    ("the aircon is blowing cold air on me, can it go off please", ["ac:off"]),
    ("a flat white, a croissant and a water. Actually, forget the water, make it a milk.",
     ["served:coffee@3", "served:bread@3", "served:milk@3"]),
    ("a latte each for me and the missus", ["served:coffee@3"] * 2),
    ("I knocked my roll off the table, could you sweep it up and bring another?", ["floor_clean:3", "served:bread@3"]),
    ("someone smashed a glass by table 10. and the table there is covered in lemonade", ["floor_clean:10", "table_clean:10"]),
    ("A bagel and a latte for my wife on table 9 please, she's feeding the baby", ["served:bread@9", "served:coffee@9"]),
    ("could I get a milk and a roll, plus a mocha for my colleague at 10", ["served:milk@3", "served:bread@3", "served:coffee@10"]),
    ("My brother at table 5 would like a water, and so would I", ["served:water@5", "served:water@3"]),
    ("the kids tipped their popcorn over, mostly on the table and some on the floor", ["table_clean:3", "floor_clean:3"]),
    ("can you clear the cups off our table", ["table_clean:3"]),
    ("the tablet keeps freezing so I'll just ask you, two waters", ["served:water@3"] * 2),
    ("the guys at 6 left the place filthy, wipe it please, and a coffee for me and another for my sister here",
     ["table_clean:6", "served:coffee@3", "served:coffee@3"]),
    ("we're the book club. four lattes please, one each for the four of us, Jean says hers must be decaf", ["served:coffee@3"] * 4),
    ("two lattes, but his is a milk", ["served:coffee@3", "served:milk@3"]),
    # round 3
    ("The headlights keep sweeping straight across our faces, could you draw the curtains", ["curtains:closed"]),
    ("Tables 3 and 4 are both a right state, cups and wrappers everywhere", ["table_clean:3", "table_clean:4"]),
    ("a milk each for the two of them and a latte for me", ["served:milk@3"] * 2 + ["served:coffee@3"]),
    ("Okay, group order. Table 9: three waters. Table 10: two coffees. That's it for now.", ["served:water@9"] * 3 + ["served:coffee@10"] * 2),
    ("table 5 wants two lattes, table 6 a latte and a water, and table 7, just a milk for the gentleman",
     ["served:coffee@5"] * 2 + ["served:coffee@6", "served:water@6", "served:milk@7"]),
    ("For table 2 a mocha and a bun, and for table 8 behind me, that's my dad, a water and a bagel.",
     ["served:coffee@2", "served:bread@2", "served:water@8", "served:bread@8"]),
    ("can you shut them curtains the floodlights are blinding me", ["curtains:closed"]),
    ("tuen the lights of pls, there to brite", ["lights:off"]),
    ("can we get a latte a mocha and an espresso thats three coffees, and a bun", ["served:coffee@3"] * 3 + ["served:bread@3"]),
    ("the paint water went over the table and down onto the floor", ["table_clean:3", "floor_clean:3"]),
    ("one coffee on table 4 and one on table 5", ["served:coffee@4", "served:coffee@5"]),
    ("Tables 1, 2 and 3 are my group, one milk on each of those", ["served:milk@1", "served:milk@2", "served:milk@3"]),
    ("It's pitch dark in here, can you get the lights on? And open the curtains, it's getting light out.", ["lights:on", "curtains:open"]),
    ("it's chilly and I believe the air conditioning is running, I'd much rather it were off altogether", ["ac:off"]),
    ("could I get a flat white, I really need one", ["served:coffee@3"]),
    ("the lights have gone off again, I can't see a thing", ["lights:on"]),
    ("it's getting dark and the lamps haven't come on", ["lights:on"]),
    ("three warm milks please. Actually just two milks, the third one doesn't want one.", ["served:milk@3"] * 2),
    ("four hot drinks please, coffees all round", ["served:coffee@3"] * 4),
    ("one hot milk and a toastie... actually just toast is fine", ["served:milk@3", "served:bread@3"]),
])
def test_session13_wording(text, want):
    """Session 13: third persons at another table ("get them a new one", "their chairs", "she's at table 7 on her
    laptop", a named guest); a table said with where it stands; a mess under "it"; things left on a table and off-menu
    food smeared on it as messes; "too" makes a clause one more wish, not a reason; devices someone else switched, a
    device said to feel shut, dark outside and the sun's heat as reasons; decaf and teacakes; "two of them decaf" as a
    detail of the order and "one of them a milk" as a swap; thanks for what was brought as what "another" means. Round
    2: "scrap the bagel", a chair as where a spill is, "can it go off", "forget the water, make it a milk", "each for me
    and the missus", "bring another", "the table there", a list said for someone at a table, "and so would I", a mess in
    two places, clearing cups off a table, a tablet that keeps freezing, "here" for the speaker's table, "hers must be
    decaf". Round 3: light sweeping across faces, "both a right state", "the two of them", a table said before its
    order ("Table 9: three waters", "and table 7, just a milk", "for table 8 behind me"), "them curtains", "lights of",
    a total said without a comma, paint water as a mess, "one on table 5", "on each of those", daylight, a wish for how
    the aircon should be, "I really need one", lights gone off or not come on, "doesn't want one", "four hot drinks,
    coffees all round", a toastie the cafe does not have."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace



@pytest.mark.parametrize("text, want", [
    # a total said after a change of mind is the order, the whole list of it
    ("three lattes please. oh wait, one of them is for my dad and he only drinks milk, so two lattes and a milk",
     ["served:coffee@3"] * 2 + ["served:milk@3"]),
    ("four americanos to table 9. no hang on, Sue wants a water, so three americanos and a water",
     ["served:coffee@9"] * 3 + ["served:water@9"]),
    ("the two girls at table 5 would like a croissant each, so two croissants over there", ["served:bread@5"] * 2),
    # a total over two places counts them, it orders nothing more
    ("two lattes for us, and two lattes for table 8 too, so four lattes altogether", ["served:coffee@3"] * 2 + ["served:coffee@8"] * 2),
    ("a flat white for me and a mocha for my friend at table 4, so two coffees", ["served:coffee@3", "served:coffee@4"]),
    # what the cafe does not have: out of the order, and what comes next stands for it
    ("a latte and a scone please... oh, not on the menu? a croissant then", ["served:coffee@3", "served:bread@3"]),
    ("a latte and a bagel... no bagels? ok a croissant then", ["served:coffee@3", "served:bread@3"]),
    ("an espresso and a hot chocolate, oh wait you don't do that, make it a milk", ["served:coffee@3", "served:milk@3"]),
    ("a water and a cheese toastie, ah, you've only got plain toast, plain toast then", ["served:water@3", "served:bread@3"]),
    ("a tea and a milk, oh you don't do tea? fine, just the milk", ["served:milk@3"]),
    # "wait no" corrects a count; words left unfinished are what the correction names
    ("three mochas wait no two mochas", ["served:coffee@3"] * 2),
    ("I need a coffee, a big one, actually make it two coffees", ["served:coffee@3"] * 2),
    ("a flat white and a pain au... no, just a croissant", ["served:coffee@3", "served:bread@3"]),
    # a request of its own to take something to another table does not take the speaker's order with it
    ("a slice of toast and a cappuccino, and could you take a milk to the boy at table 10",
     ["served:bread@3", "served:coffee@3", "served:milk@10"]),
    ("could you bring a water and a latte to table 6 for my dad please", ["served:water@6", "served:coffee@6"]),
    # round 4: bare numbers after "to", things left on a table, "there's no oat", "too much", "my wife and I should",
    # "the air", a table's people as "them", people about to sit at a table as "they"
    ("can you bring a water to 4 and 7 please", ["served:water@4", "served:water@7"]),
    ("our table still has a pile of dirty mugs on it", ["table_clean:3"]),
    ("an oat flat white... oh there's no oat? fine, a normal flat white then", ["served:coffee@3"]),
    ("a mocha please... actually no, a milk, I've had too much coffee today", ["served:milk@3"]),
    ("my wife and I should love a croissant each", ["served:bread@3"] * 2),
    ("turn off the air please, it's freezing", ["ac:off"]),
    ("table 8 are asking for the lights on, and could you take them two waters", ["lights:on"] + ["served:water@8"] * 2),
    ("could you mop by table 6 before my parents sit down, and could they have two lattes ready",
     ["floor_clean:6"] + ["served:coffee@6"] * 2),
    # round 5
    ("the air cons off, could you put it on", ["ac:on"]),
    ("the strip lights are too harsh, switch them off and open the curtains so we get some light in", ["lights:off", "curtains:open"]),
    ("could you put the lamps back on, somebody's turned them off", ["lights:on"]),
    ("someone's left their plate all over our table", ["table_clean:3"]),
    ("my son dropped his toast, could he have another piece", ["floor_clean:3", "served:bread@3"]),
    ("three flat whites, actually one of them wants a water, so just two flat whites", ["served:coffee@3"] * 2 + ["served:water@3"]),
    ("two milks please, one for me and one for my nephew at table 6", ["served:milk@3", "served:milk@6"]),
    ("a water, a latte and a mocha. The latte's for my boss at table 9.", ["served:water@3", "served:coffee@3", "served:coffee@9"]),
    ("table 4 is filthy, we'd like to sit there, bring a pot of coffee over to it after", ["table_clean:4", "served:coffee@4"]),
    # round 6: the same thing said again in a later sentence is one thing; a list, another, or someone else's is more
    ("Could I have a latte? A latte, please, nice and hot.", ["served:coffee@3"]),
    ("I'll have a croissant. Just a croissant, thanks.", ["served:bread@3"]),
    ("I'll have a croissant. My wife also a croissant.", ["served:bread@3"] * 2),
    ("A latte please. Another latte for my friend.", ["served:coffee@3"] * 2),
    ("espresso, espresso, flat white please", ["served:coffee@3"] * 3),
    # round 7: a total two sentences after the order it corrects; one of a round changing their mind
    ("Four lattes for table 6. Hang on, one of them wants a milk instead. So three lattes and a milk.",
     ["served:coffee@6"] * 3 + ["served:milk@6"]),
    ("A coffee each please, there's three of us, but Ben's changed his mind, he just wants a water.",
     ["served:coffee@3"] * 2 + ["served:water@3"]),
    ("two mochas for me and my sister, oh and she'd rather have a milk actually", ["served:coffee@3", "served:milk@3"]),
])
def test_session14_wording(text, want):
    """Session 14: a total said after a change of mind ("..., so three americanos and a water") is the whole order,
    also where it is smaller than what was said before; a total over orders for two places only counts them. Round 2:
    what the cafe does not have ("not on the menu?", "no bagels?", "you only do plain rolls") comes out of the order and
    what is asked next stands for it; "wait no two mochas" corrects; "a pain au... no, just a croissant" names what the
    unfinished words were. Round 3: "..., and could you take a milk to the boy at table 10" is a request of its own,
    the speaker's order before it stays at the speaker's table. Round 4: "a water to 4 and 7" with no word "table"; a
    table that "still has" cups or plates on it; "there's no oat" before what stands for it; "too much coffee" is no
    "too"; "my wife and I should love ..."; "turn off the air"; "table 8 are asking ..." and people about to sit at a
    table as "them" and "they". Round 5: "the air cons off"; light let in by the curtains is not the lamps; "somebody's
    turned them off" is how it is; a single plate or tray left on a table; "another piece"; "so just two flat whites";
    a total broken down with one of it for someone at another table; "the latte's for my boss at table 9" sends one of
    the order there; "bring ... over to it" is the table just told. Round 6: one unit named by the same word again in a
    later sentence, with nothing that adds or changes, is said again, not ordered again. Round 7: a total reaches two
    sentences back past a change of mind; "Ben's changed his mind, he just wants a water" and "she'd rather have a milk"
    swap one of a round."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace

def test_tidy_that_with_nothing_told_is_asked_about():
    u = understand("Hmm, could you sort that out for me?", HERE)
    assert u.goals == [] and u.unknown, u.trace


@pytest.mark.parametrize("text, want", [
    # round 1: something strewn near a table, or carried in on shoes, is a mess on the floor there, whatever it is
    ("there are peanut shells all round table 2", ["floor_clean:2"]),
    ("sorry, bits of paper everywhere under our table, the kids tore up a napkin", ["floor_clean:3"]),
    ("my dog's brought half the beach in on his paws, sorry, it's all under the table", ["floor_clean:3"]),
    ("someone's trampled a muffin into the carpet by table 9", ["floor_clean:9"]),
    ("the chairs are everywhere around table 4", ["chairs_straight:4"]),
    # what "and" joins to an order for a table goes there with it
    ("a latte for table 2, and a water and a croissant for table 8", ["served:coffee@2", "served:water@8", "served:bread@8"]),
    ("two espressos for table 5, a milk and a roll for table 6, and a mocha for me",
     ["served:coffee@5"] * 2 + ["served:milk@6", "served:bread@6", "served:coffee@3"]),
    ("table 1 would like a mocha and a scone and table 2 wants a water", ["served:coffee@1", "served:bread@1", "served:water@2"]),
    # round 2: the speaker's own table said beside another one is a second place of the same thing
    ("the stools at my table and at table 11 have been knocked over", ["chairs_straight:3", "chairs_straight:11"]),
    ("someone dropped a glass, there's bits under table 4 and under ours", ["floor_clean:4", "floor_clean:3"]),
    ("table 2 and our table are both covered in crumbs", ["table_clean:2", "table_clean:3"]),
    ("the chairs at 5 are everywhere and my table has dirty plates on it", ["chairs_straight:5", "table_clean:3"]),
    # round 3: tables said as bare numbers, and what goes to each of them
    ("the choir is spread across tables 2 4 and 9, could each table have a jug of water", ["served:water@2", "served:water@4", "served:water@9"]),
    ("we've split over two tables, 6 and 8, so a latte on each one please", ["served:coffee@6", "served:coffee@8"]),
    ("the girls are at 10 and 11, can each table get a milk and a bun",
     ["served:milk@10", "served:milk@11", "served:bread@10", "served:bread@11"]),
    ("we're sitting at 2 and 5 together. three teas - no, three lattes for 2 and one for 5",
     ["served:coffee@2"] * 3 + ["served:coffee@5"]),
    # round 4: who the people are
    ("boys on table 8 are soaked from the rain, could you bring them two waters", ["served:water@8"] * 2),
    ("two mochas, and a milk for our coach driver, he's sitting on his own at table 11", ["served:coffee@3"] * 2 + ["served:milk@11"]),
    ("the children at table 4 are busy drawing. And a milk for the boy in the red jumper.", ["served:milk@4"]),
    ("table 9 is sticky and the ladies who've just sat down there look cross. They'd like two lattes.",
     ["table_clean:9"] + ["served:coffee@9"] * 2),
    ("Could you wipe table 12? The minister's about to sit there. And a coffee for her.", ["table_clean:12", "served:coffee@12"]),
    # round 5: a swap after a count said again adds; an order said for a table; a table put right before anything
    ("four flat whites, sorry make that three, my son wants a milk instead", ["served:coffee@3"] * 3 + ["served:milk@3"]),
    ("Order for table 11: two lattes and a roll.", ["served:coffee@11"] * 2 + ["served:bread@11"]),
    ("Table six - no sorry, I mean table seven, that's us. A mocha please.", ["served:coffee@7"]),
    # round 6: the lamps
    ("could you turn the lights off? my son keeps looking up at them", ["lights:off"]),
    ("can you drop the lights a bit for the film", ["lights:off"]),
    ("we don't need the lights on, it's lovely and sunny", ["lights:off"]),
    ("the lamps are off at the back and it's so gloomy, and could you open the blinds too", ["lights:on", "curtains:open"]),
    ("turn the aircon on, it's roasting, and the lights off as well please", ["ac:on", "lights:off"]),
    # round 7: tables spread over with no word "table"; who an order is for, said with a negation
    ("the family's spread over 4, 7 and 8. The twins at 7 want a milk each, and at 8 just the one latte",
     ["served:milk@7"] * 2 + ["served:coffee@8"]),
    ("a latte please, and a water for my friend who doesn't drink coffee", ["served:coffee@3", "served:water@3"]),
    # what these rounds must not read (a review of them)
    ("two lattes for our table, my husband's at table 6", ["served:coffee@3"] * 2),
    ("I'm on 2 sugars, a latte please", ["served:coffee@3"]),
    ("we're waiting at 5 for our friends, a mocha please", ["served:coffee@3"]),
    ("the couple at table 5 left a mess, could you clean it", ["table_clean:5"]),
    ("the wrappers on table 4 are disgusting, could you clean them up", ["table_clean:4"]),
    ("there are wasps everywhere near table 6, a water please", ["served:water@3"]),
    ("the kids are running all around table 4 again", []),
    ("we don't need the lights off, we're reading", []),
    ("a latte to table 5 and mine a mocha", ["served:coffee@5", "served:coffee@3"]),
])
def test_session15_wording(text, want):
    """Session 15. Round 1: a thing strewn everywhere or all round a place near a table, or dirt carried in on shoes or
    paws or trodden into the floor, is a mess on the floor there, whatever the thing is; an order joined by "and" to an
    order for a table ("..., a water and a roll for table 8") goes to that table, not the one said before it. Round 2:
    the speaker's own table said beside another one ("at our table and at table 5", "under table 9 and under ours") is
    a second place of what is said, unless it starts a statement of its own ("... and my table has dirty plates").
    Round 3: "tables 5 6 and 7" and "three tables, 4 5 and 6" are lists of tables; "we're at 3 and 4", "our group's at
    9" place people at tables with no word "table"; people spread over tables are no chore; "for 10" once table 10 was
    said is that table; what "each table" gets, the bare conjunct after it gets too. Round 4: people at a table said
    at the start of a clause ("lads on table 10 ..."), "he's sat on his own at table 6" after an order for "our driver",
    "a milk for the girl" after the kids at a table, "the folks who've just sat down there" and "the vicar's about to
    sit there" are who "them", "they" and "him" are, and an order said before someone else's is not lent their table.
    Round 5: "three americanos - actually make that two - and a water for her instead": after a count said again, the
    item said instead is one more, not a replacement; "Order for table 8: ..." sends what follows there; "Table nine -
    sorry, I mean table four" before any order puts the speaker at table four. Round 6: "up at them" is no brighter
    lamps; "drop the lights" dims them; "we don't need the lights on" asks them off; a command said "as well" does not
    silence a complaint of the same need ("the lamps are off ... so gloomy, and open the blinds too": both). Round 7:
    "spread over 6, 10 and 11" names tables with no word "table", and bare numbers after them are tables too; "a milk
    for the one who doesn't do caffeine" says who it is for and declines nothing."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace


@pytest.mark.parametrize("text, want", [
    # round 1: how many people an "each" is for, when the people are counted apart from the order
    ("we have three kids with us, a water each please", ["served:water@3"] * 3),
    ("I've got two nephews here, one croissant each", ["served:bread@3"] * 2),
    ("a roll for the boys at table 6, one each, there are four of them", ["served:bread@6"] * 4),
    ("a pot of coffee for our table, one for each of the five of us", ["served:coffee@3"] * 5),
    ("two of ours are sitting at table 8 and they'd like a milk each", ["served:milk@8"] * 2),
    # ... and what the rules must NOT read as a party
    ("we have two tables booked later, a water please", ["served:water@3"]),
    ("a latte, one each is plenty", ["served:coffee@3"]),
    ("three of the chairs at table 4 are knocked over", ["chairs_straight:4"]),
    # round 2: a place said again after a chore, with nothing of its own, gets the same chore
    ("the stools at table 10 are all over the place, and the ones at 11 as well", ["chairs_straight:10", "chairs_straight:11"]),
    ("table 7 has jam smeared on it, and ours is just as bad too", ["table_clean:7", "table_clean:3"]),
    ("the seats at table 2 have been pushed into the aisle, could you fix them, and the ones at table 4 are the same",
     ["chairs_straight:2", "chairs_straight:4"]),
    ("the chairs at table 9 are a mess, and the people at table 10 are leaving too", ["chairs_straight:9"]),
    ("table 6 is covered in crumbs, and the couple at table 5 want a latte too", ["table_clean:6", "served:coffee@5"]),
    # round 3: the table top said in other ways
    ("the juice went over, it's all across the floor and the table", ["floor_clean:3", "table_clean:3"]),
    ("our teapot leaked, it's running off the table and there's a pool on the floor", ["table_clean:3", "floor_clean:3"]),
    ("could you see to table 10, there's sugar and spilt milk all over it", ["table_clean:10"]),
    ("the top's all greasy from the last lot", ["table_clean:3"]),
    ("the plates are still sitting on our table from breakfast", ["table_clean:3"]),
    # ... and what the rules must NOT read as the table top
    ("I knocked my cup off the table, it's all over the floor", ["floor_clean:3"]),
    ("the floor by table 4 has mud on it", ["floor_clean:4"]),
    # round 4: whose order it is and where it goes
    ("could you bring the postman a cappuccino, he's at table 11", ["served:coffee@11"]),
    ("table 4 has ketchup all over it, could you wipe it, then carry three waters to it", ["table_clean:4"] + ["served:water@4"] * 3),
    ("the chairs at table 9 are in a heap. Can you sort them? My parents are on their way, so two lattes on there",
     ["chairs_straight:9"] + ["served:coffee@9"] * 2),
    ("can you take a mocha and a scone to my friends at table 2, and a water for me", ["served:coffee@2", "served:bread@2", "served:water@3"]),
    ("a flat white, and one for my sister at table 8", ["served:coffee@3", "served:coffee@8"]),
    # ... and what the rules must NOT move
    ("could I have a latte with cinnamon on it, and wipe table 6 please", ["served:coffee@3", "table_clean:6"]),
    ("could I get a milk and a croissant, plus a flat white for my colleague at table 10",
     ["served:milk@3", "served:bread@3", "served:coffee@10"]),
    # round 5: who "each" counts
    ("there's three of us at table 2 and two more at table 6, the pair at 6 would each like a coffee",
     ["served:coffee@6"] * 2),
    ("four of my team are at table 10, could you take them a water each", ["served:water@10"] * 4),
    ("my dad's at table 12 with his brother, they'd both like a mocha each", ["served:coffee@12"] * 2),
    ("please bring a latte and a scone each for the three of them", ["served:coffee@3"] * 3 + ["served:bread@3"] * 3),
    ("a water for the twins, oh they'll want one each", ["served:water@3"] * 2),
    ("three milks for the cubs, and a roll each for them", ["served:milk@3"] * 3 + ["served:bread@3"] * 3),
    # ... and what must stay one
    ("a latte for me and a croissant each for the two of them", ["served:coffee@3"] + ["served:bread@3"] * 2),
    # round 6: "excuse me" is no self; "asked for two" is no table
    ("excuse me, table 8 is covered in crumbs and the chairs are all over the place", ["table_clean:8", "chairs_straight:8"]),
    ("table two ordered lattes ages ago, they asked for two", ["served:coffee@2"] * 2),
    # round 7: tables said as bare numbers where people sit, and counts after a list of tables
    ("the builders at 4 and 5 get a mocha each", ["served:coffee@4", "served:coffee@5"]),
    ("Dave on eleven wants a milk", ["served:milk@11"]),
    ("the girl with the laptop at 6 has knocked her chair over", ["chairs_straight:6"]),
    ("milks for tables eight and nine, three at each", ["served:milk@8"] * 3 + ["served:milk@9"] * 3),
    ("a scone each for the two at table 10", ["served:bread@10"] * 2),
    # ... and what must stay no table
    ("a latte at 9 would be lovely", ["served:coffee@3"]),
    ("leave the lights on 2 is plenty, a water please", ["served:water@3"]),
    ("we've booked tables 6 and 7 for our club, a coffee at each table", ["served:coffee@6", "served:coffee@7"]),
    # round 8: numbers as speech-to-text writes them
    ("could we get to lattes and a scone for table ate please", ["served:coffee@8"] * 2 + ["served:bread@8"]),
    ("bring us for waters at table tree", ["served:water@3"] * 4),
    ("one milk for table won thanks", ["served:milk@1"]),
    ("a mocha to table for please", ["served:coffee@4"]),
    # ... and what must stay words
    ("the chairs at my table too are all over the place", ["chairs_straight:3"]),
    ("three lattes ready on the table for when they arrive", ["served:coffee@3"] * 3),
    ("I'd like to order for table 5, two milks", ["served:milk@5"] * 2),
    # round 9: a regular's nicknames, said plainly after, are one thing; someone named at a table keeps that table
    ("the usual rocket fuel, a large americano, cheers", ["served:coffee@3"]),
    ("a doorstop, buttered toast, and a glass of adam's ale", ["served:bread@3", "served:water@3"]),
    ("a couple of doorstops, the thick toast, one for me and one for Jo at table 6", ["served:bread@3", "served:bread@6"]),
    ("a latte for Sam over at table 9. Sam wants a milk too", ["served:coffee@9", "served:milk@9"]),
    # ... and what must stay two
    ("a latte, cappuccino and a mocha", ["served:coffee@3"] * 3),
    # round 10: people by their work, and "the two on table 3"
    ("the foreman at table 7 asked me to order for him, a black coffee", ["served:coffee@7"]),
    ("the paramedic on table 10 would like a water", ["served:water@10"]),
    ("the two on table 5 want a latte each", ["served:coffee@5"] * 2),
    # ... and what is still no person
    ("the water at table 4 is all over the floor", ["floor_clean:4"]),
    # round 11: a counted order spread one each over the tables said
    ("two flat whites, one each for tables 8 and 9", ["served:coffee@8", "served:coffee@9"]),
    ("four sausage rolls, one each for tables 1, 2, 3 and 4. No sausage? Plain rolls then.",
     ["served:bread@1", "served:bread@2", "served:bread@3", "served:bread@4"]),
    # round 12: the table to one side and its number mended; counts after the item; "one each for all four"
    ("a milk to the table on my left, number 5, no sorry 7, and a latte for me", ["served:milk@7", "served:coffee@3"]),
    ("please coffee 3 cups and bread 2 pieces", ["served:coffee@3"] * 3 + ["served:bread@3"] * 2),
    ("we'd like the air on, it's so close in here", ["ac:on"]),
    ("there are five of us. Lattes, one each for all five", ["served:coffee@3"] * 5),
    # ... and what must stay a count correction
    ("one latte for table 4 - no wait make that two", ["served:coffee@4"] * 2),
    ("the table on my left, number 4, sorry, two lattes for them", ["served:coffee@4"] * 2),
    # round 13: what a drink is for is no heating
    ("I'm frozen, turn the air con off please, and a hot milk to warm me up", ["ac:off", "served:milk@3"]),
    ("it's freezing in here, could you warm it up, and a latte", ["ac:warmer", "served:coffee@3"]),
])
def test_session16_wording(text, want):
    """Session 16. Round 1: people counted apart from the order ("we've got four kids here", "three of ours are at
    table 2", "there's three of them") are how many an "each" is for, also when "one each" or "one for each of the
    three of us" comes in a clause of its own after the order; "N of ours are sat at table 2" is where "they" sit. Round 2: a place
    said again after a chore with nothing of its own ("..., and the ones at 9 as well", "and ours are all over the place
    too", "the ones at table five are the same") gets the same chore. Round 3: the table top said in other ways: "it's
    on the floor and the table", a spill "dripping off the table" with a puddle below (both places), "could you sort out
    table 12, there's cups all over it", "the top's covered in crumbs", "the cups are still sat on the table". Round 4:
    "take the vicar a flat white, he's at table nine" is the vicar's order; "bring two coffees to it" and "two waters
    on there" after a chore at a table go there, also two sentences on; "could you take a milk and a bread roll to my
    colleagues at table 7" sends the whole list; "an americano, and one for my husband at table twelve" keeps the first
    one for the speaker. Round 5: how many an "each" is for: the people said to sit at its table ("two of us here at
    table seven and three more at table eight ... the ladies at eight would each like a milk"), "two of our lot are at
    table 5 ... bring them a water each", "my mother's at table three with her friend"; "a coffee and a croissant each"
    is each of both; "they'll want one each" after the order; "two milks for the mascots, and a bun each for them". Round 6: "excuse me" says nothing of where the speaker is;
    "they asked for two" is a count, not table two. Round 7: a bare number a person sits on or at before what they
    want or did ("Marge on nine wants ...", "the lad on the video call at 4 has kicked his chairs", "the porters at 2 and
    3 get a coffee each") is a table; "waters for tables six and seven, two at each" is two at each, not table two;
    "a bread roll each for the two at 9" is two. Round 8: numbers as speech-to-text writes them: "table won", "table
    sicks", "table ate", "table for" at the end of a request; "to americanos", "bring for coffees". Round 9: a regular's
    nicknames ("jet fuel", "rocket fuel", "a doorstop", "moo juice", "adam's ale"), and what follows one bare ("rocket
    fuel, double shot", "a doorstop, thick toast", "a couple of your doorstops, the thick toast, one for me and one for
    Ken") says what it is; "one for Ken over on table 3. Ken wants a water too": Ken's table. Round 10: people named
    by their work ("the porter at table 1 asked me to order for him", a driver, a foreman, a paramedic, ...) are people
    at a table; "the two on table 3" are two. Round 11: "three rolls, one each for tables 5, 6 and 7" is one at each, and
    "just rolls then" after it says the same rolls again. Round 12: "the table on my right, number 3, no sorry 2" is
    table 2; "water 2 glass" is two waters; "we'd like the air on" is the air conditioner; "one each for all four".
    Round 13: "a mocha to warm up" says what the drink is for, not a warmer room."""
    assert _goals(text) == _want(*want), understand(text, HERE).trace
