"""eqa-v1-reworded-b: eqa-v1's scenes 7-12 with every question reworded by hand (blind to the parser).

The file must be the same dataset as eqa-v1's slice in everything but the question text, and the text must be
really new: never the template's rendering, no 5-word run shared with any template wording, and several
distinct sentence frames per template.
"""

from __future__ import annotations

import json
import re
from collections import defaultdict
from importlib.resources import files

import pytest

from meia.eqa import dataset as D

NAME = "eqa-v1-reworded-b.json"
CONTRACTIONS = {"what's": "what is", "there's": "there is", "it's": "it is", "i'm": "i am", "i'd": "i would",
                "you've": "you have", "phone's": "phone is", "isn't": "is not", "aren't": "are not",
                "that's": "that is", "where's": "where is", "don't": "do not"}


def tokens(text: str) -> list[str]:
    out = []
    for w in re.findall(r"[a-z0-9'-]+", text.lower()):
        out += CONTRACTIONS.get(w, w).split()
    return out


def grams(toks: list[str], n: int = 5) -> set:
    return {tuple(toks[i:i + n]) for i in range(len(toks) - n + 1)}


def template_runs(template: str, slots: list[str]) -> set:
    """5-word runs of the template rendered with these slots that hold at least 3 of the template's own words.

    (A run made of a slot and a connecting word, such as "to draw a straight line" around the use, is the
    question's content, not the template's frame.)
    """
    toks, mine = [], []
    parts = re.split(r"\{(\d)\}", D.TEMPLATES[template][1])
    for k, part in enumerate(parts):
        words = tokens(slots[int(part)]) if k % 2 else tokens(part)
        toks += words
        mine += [not k % 2] * len(words)
    return {tuple(toks[i:i + 5]) for i in range(len(toks) - 4) if sum(mine[i:i + 5]) >= 3}


def template_grams() -> set:
    """5-word runs of every template wording; a slot breaks a run (it is not a word of the template)."""
    out = set()
    for _, wording in D.TEMPLATES.values():
        for part in re.split(r"\{\d\}", wording):
            out |= grams(tokens(part))
    return out


@pytest.fixture(scope="module")
def both():
    path = files("meia.data") / NAME
    return D.load_dataset(str(path)), D.load_dataset(None)


@pytest.fixture(scope="module")
def pairs(both):
    new, old = both
    by_id = {q["id"]: q for q in old["questions"]}
    return [(q, by_id[q["id"]]) for q in new["questions"]]


def _slots(q: dict, objects: dict) -> list[str]:
    if q["template"] == "exists":
        return [D.words(q["category"])]
    if q["template"] == "affordance":
        return [q["use"]]
    return [D.words(objects[n]["category"]) for n in q["objects"]]


def test_same_scenes_and_fields_as_eqa_v1_scenes_7_to_12(both, pairs):
    new, old = both
    assert new["version"] == old["version"] == D.VERSION
    assert new["scenes"] == old["scenes"][6:12]
    sids = [s["id"] for s in old["scenes"][6:12]]
    assert [q["id"] for q, _ in pairs] == [q["id"] for q in old["questions"] if q["scene"] in sids]
    assert len(pairs) == 90
    for q, o in pairs:
        assert {k: v for k, v in q.items() if k not in ("question", "reworded")} == \
               {k: v for k, v in o.items() if k != "question"}, q["id"]
    assert new["visibility"]["scenes"] == {s: old["visibility"]["scenes"][s] for s in sids}
    assert {k: v for k, v in new["visibility"].items() if k != "scenes"} == \
           {k: v for k, v in old["visibility"].items() if k != "scenes"}


def test_check_dataset_reports_only_the_wording(both):
    new, _ = both
    rep = D.check_dataset(new, require_visibility=True)
    assert rep["counts"]["questions"] == 90 and rep["counts"]["scenes"] == 6
    assert len(rep["problems"]) == 90, rep["problems"][:5]
    assert all(re.fullmatch(r"q_\d{5}: wording .* is not the template's .*", p) for p in rep["problems"]), \
        [p for p in rep["problems"] if "wording" not in p]


def test_no_question_is_the_template_or_shares_a_5_word_run(both, pairs):
    new, _ = both
    tg = template_grams()
    objects = {s["id"]: {o["name"]: o for o in s["objects"]} for s in new["scenes"]}
    for q, o in pairs:
        rendered = D.render(q["template"], *_slots(q, objects[q["scene"]]))
        assert rendered == o["question"]
        assert tokens(q["question"]) != tokens(rendered), q["id"]
        mine = grams(tokens(q["question"]))
        assert not mine & tg, (q["id"], mine & tg)
        runs = template_runs(q["template"], _slots(q, objects[q["scene"]]))
        assert not mine & runs, (q["id"], mine & runs)
    texts = [q["question"] for q in new["questions"]]
    assert len(set(texts)) == len(texts)


def test_every_template_has_at_least_4_sentence_frames(both):
    """A frame: the first three words once the question's own names and use are taken out."""
    new, _ = both
    objects = {s["id"]: {o["name"]: o for o in s["objects"]} for s in new["scenes"]}
    frames = defaultdict(set)
    for q in new["questions"]:
        toks = tokens(q["question"])
        names = {w for s in _slots(q, objects[q["scene"]]) for w in tokens(s)}
        frames[q["template"]].add(tuple(w for w in toks if w not in names)[:3])
    for t in D.TEMPLATES:
        assert len(frames[t]) >= 4, (t, frames[t])
        own = tuple(w for w in tokens(D.TEMPLATES[t][1]) if not w.startswith("{"))[:3]
        assert own not in frames[t], (t, own)


def test_few_questions_rename_their_objects(both):
    """At most a quarter name a thing otherwise than by its category's words ('the knife for bread')."""
    new, _ = both
    objects = {s["id"]: {o["name"]: o for o in s["objects"]} for s in new["scenes"]}
    renamed = 0
    for q in new["questions"]:
        if q["template"] == "affordance":
            continue
        text = " ".join(tokens(q["question"]))
        renamed += any(" ".join(tokens(s)) not in text for s in _slots(q, objects[q["scene"]]))
    assert 0 < renamed <= len(new["questions"]) // 4
