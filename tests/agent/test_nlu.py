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


@pytest.mark.parametrize("name, minimum", [("instructions.jsonl", 44), ("heldout.jsonl", 30)])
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
    assert nlu.THRESHOLD == data["threshold"] and nlu.MARGIN == data["margin"]
    assert nlu.PROTOTYPES == {k: tuple(v) for k, v in data["prototypes"].items()} and "noise" in nlu.PROTOTYPES
    assert set(data["items"]) == {"coffee", "water", "milk", "bread"}


def test_prototypes_are_not_copied_from_the_cases():
    """Held out means held out: no prototype shares a word 5-gram with, or equals a clause of, any case instruction."""
    grams, clauses = {}, {}
    for name in ("instructions.jsonl", "heldout.jsonl"):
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
