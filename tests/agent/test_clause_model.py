"""The clause-intent classifier (`meia.agent.clause_model`): its bank, its shipped weights, and how the reader uses it."""

import json
import re
import subprocess
import sys
from importlib.resources import files
from pathlib import Path

import pytest

pytest.importorskip("sentence_transformers", reason="the reader's embeddings need meia[nlp]")

from meia.agent import clause_model, nlu  # noqa: E402
from meia.domain import CafeDomain  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
ACTIONS = {"served:coffee", "served:water", "served:milk", "served:bread", "lights:on", "lights:off", "curtains:open",
           "curtains:closed", "ac:cooler", "ac:warmer", "ac:on", "ac:off", "table_clean", "floor_clean", "chairs_straight"}


def _words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9']+", text.lower())


def _grams(text: str, n: int = 5) -> set[tuple[str, ...]]:
    w = _words(text)
    return {tuple(w[i:i + n]) for i in range(len(w) - n + 1)}


def test_bank_is_versioned_and_covers_every_intent():
    data = json.loads((files("meia.data") / clause_model.BANK_FILE).read_text(encoding="utf-8"))
    assert data["version"] == clause_model.VERSION == 1
    bank = clause_model.read_bank()
    assert set(bank) == ACTIONS | {"noise", "vague"} == set(nlu.PROTOTYPES)
    assert all(len(bank[i]) >= 50 for i in ACTIONS) and len(bank["noise"]) >= 500 and len(bank["vague"]) >= 100
    every = [c for clauses in bank.values() for c in clauses]
    assert len(every) == len(set(every)) and all(c == c.lower() and c.strip() for c in every)


def test_bank_is_not_copied_from_the_cases():
    """Held out means held out: no bank clause shares a word 5-gram with, or equals a clause of, any case instruction
    or any held-out phrasing of the guests."""
    domain = CafeDomain.default(12)
    texts = [json.loads(line)["instruction"] for f in sorted((ROOT / "src/meia/data/cases").glob("*.jsonl"))
             for line in f.read_text(encoding="utf-8").splitlines() if line.strip()]
    profiles = json.loads((files("meia.data") / "guest_profiles.json").read_text(encoding="utf-8"))
    texts += [p for need in profiles["needs"] for p in need["phrasings"]["heldout"]]
    assert len(texts) > 300
    grams, clauses = set(), set()
    for t in texts:
        grams |= _grams(t)
        pieces = re.split(r"[.!?;,:\n\u2014\u2013]+|\s-+\s|\b(?:and|but|also|plus|then)\b", t.lower())
        pieces += [a["text"] for a in nlu._split(*nlu._ground(nlu._normalise(t), domain.tables, {}))]
        clauses |= {" ".join(_words(p)) for p in pieces if _words(p)}
    bad = [(i, c) for i, cs in clause_model.read_bank().items() for c in cs
           if _grams(c) & grams or " ".join(_words(c)) in clauses]
    assert not bad, bad[:5]


def test_training_rows_are_the_bank_and_the_prototypes_as_the_reader_sees_them():
    rows = clause_model.training_rows({"noise": ["my sister is at table 4 with her mates"], "ac:cooler": ["it's boiling"]},
                                      {"ac:cooler": ["it's boiling"], "noise": ["i like the air con here"]}, nlu.clause_text)
    assert rows == [("ac:cooler", "it's boiling"), ("noise", "i like the aircon here"),
                    ("noise", "my sister is at table with her mates")]
    # a clause two intents claim teaches nothing and is dropped; one the reader would split is not a clause
    assert clause_model.training_rows({"noise": ["hi there"], "vague": ["hi there", "a latte and a water"]}, {},
                                      nlu.clause_text) == []


def test_shipped_weights_match_the_bank_and_are_refused_otherwise():
    bank = clause_model.read_bank()
    clf = clause_model.load(bank, nlu.PROTOTYPES)
    assert set(clf.classes) == set(bank) and clf.coef.shape == (len(bank), 384)
    p = clf.proba(nlu._vector("what a morning it has been"))
    assert abs(sum(p.values()) - 1.0) < 1e-9 and max(p, key=p.get) == "noise"
    changed = {**bank, "noise": bank["noise"] + ["a clause added after training"]}
    with pytest.raises(RuntimeError, match="train_nlu_classifier"):
        clause_model.load(changed, nlu.PROTOTYPES)


@pytest.mark.slow
def test_retraining_reproduces_the_shipped_weights():
    """The weights are what scripts/train_nlu_classifier.py makes of the bank today (one fit at the recorded C)."""
    done = subprocess.run([sys.executable, str(ROOT / "scripts/train_nlu_classifier.py"), "--check"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["same_sources"] and report["max_proba_diff"] <= 1e-3


def test_classifier_vetoes_small_talk_the_prototypes_take_for_a_request():
    """Our own sentences: near a request prototype, but small talk to a classifier that has read thousands of clauses of it."""
    for text in ("What a morning it has been.", "My cousin is joining us at table 2 later."):
        u = nlu.understand(text, {"guest_table": "table_3"})
        (clause,) = u.trace
        assert u.goals == [] and clause["score"] >= nlu.THRESHOLD and clause["p"] < nlu.CLASSIFIER_MIN_P, clause
    for text, goal in (("I'm parched.", {"predicate": "served", "item": "water", "target": "table_3"}),
                       ("My stomach keeps rumbling.", {"predicate": "served", "item": "bread", "target": "table_3"})):
        u = nlu.understand(text, {"guest_table": "table_3"})
        assert u.goals == [goal] and u.trace[0]["source"] == "embedding", u.trace
