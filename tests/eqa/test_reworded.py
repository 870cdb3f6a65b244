"""The EQA set in new wording (`eqa-v1-reworded.json`): eqa-v1's first 6 scenes, every question reworded by hand.

It must be the same questions (scenes, ids, templates, answers, every field but the text) in words the generator
never produces: no question is its template's rendering, none shares a 5-word run with a template's own words,
every template is asked in at least 4 sentence frames, and each question still names its objects (by their
category words, or a name a person would use, declared in the question's ``reworded`` note as
``<category> as "<name>"``; a reworded use as ``use as "<words>"``).
"""

from __future__ import annotations

import json
import re
from collections import defaultdict
from pathlib import Path

import pytest

from meia.eqa.dataset import TEMPLATES, check_dataset, expected_text, load_dataset, render, words, SceneFacts

REWORDED = Path(__file__).resolve().parents[2] / "src" / "meia" / "data" / "eqa-v1-reworded.json"
SCENES = 6


@pytest.fixture(scope="module")
def reworded():
    return json.loads(REWORDED.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def original(packaged):
    ids = [s["id"] for s in packaged["scenes"][:SCENES]]
    return {"scenes": packaged["scenes"][:SCENES], "questions": [q for q in packaged["questions"] if q["scene"] in ids]}


def tokens(text: str) -> list[str]:
    return re.findall(r"[a-z0-9']+", text.lower())


def declared(q: dict) -> dict:
    """The names the note declares: ``{category or "use": phrase}``."""
    return dict(re.findall(r'(\w+) as "([^"]+)"', q.get("reworded", "")))


def slots(facts: SceneFacts, q: dict) -> list[tuple[str, str]]:
    """(key, words) of what the question must name: its objects' categories, or the asked category / use."""
    if q["template"] == "exists":
        return [(q["category"], words(q["category"]))]
    if q["template"] == "affordance":
        return [("use", q["use"])]
    return [(c, words(c)) for c in (facts.objects[n]["category"] for n in q["objects"])]


def frame(facts: SceneFacts, q: dict) -> str:
    """The question's sentence frame: its text with the named things taken out."""
    text = q["question"].lower()
    alias = declared(q)
    for key, plain in slots(facts, q):
        phrase = alias.get(key, plain).lower()
        text = re.sub(rf"\b{re.escape(phrase)}\b", "_", text)
    return " ".join(tokens(text.replace("_", " SLOT ")))


def frame_runs(template: str, rendered_slots: list[str], n: int = 5) -> set[tuple[str, ...]]:
    """The `n`-word runs of a template's rendering that hold at least one of the template's own words."""
    parts = re.split(r"(\{\d\})", TEMPLATES[template][1])
    toks: list[tuple[str, bool]] = []
    for p in parts:
        m = re.fullmatch(r"\{(\d)\}", p)
        if m:
            toks += [(t, False) for t in tokens(rendered_slots[int(m.group(1))])]
        else:
            toks += [(t, True) for t in tokens(p)]
    return {tuple(t for t, _ in toks[i:i + n]) for i in range(len(toks) - n + 1)
            if any(own for _, own in toks[i:i + n])}


def runs(text: str, n: int = 5) -> set[tuple[str, ...]]:
    t = tokens(text)
    return {tuple(t[i:i + n]) for i in range(len(t) - n + 1)}


def test_loads_with_the_packaged_loader():
    data = load_dataset(REWORDED)
    assert data["version"] == 1 and len(data["scenes"]) == SCENES and len(data["questions"]) == 90


def test_same_scenes_and_questions_but_the_text(reworded, original):
    assert reworded["scenes"] == original["scenes"]
    assert [q["id"] for q in reworded["questions"]] == [q["id"] for q in original["questions"]]
    for new, old in zip(reworded["questions"], original["questions"]):
        assert {k: v for k, v in new.items() if k not in ("question", "reworded")} == \
               {k: v for k, v in old.items() if k != "question"}, new["id"]
        assert new["question"] != old["question"] and new["reworded"], new["id"]


def test_answers_still_follow_from_the_scenes(reworded):
    """The packaged checks pass on everything but the wording (answers, balance, visibility, counts)."""
    report = check_dataset(reworded, require_visibility=True)
    wording = [p for p in report["problems"] if "is not the template's" in p]
    assert len(wording) == 90
    assert [p for p in report["problems"] if p not in wording] == []


def test_no_template_rendering_and_no_shared_5_word_run(reworded):
    facts = {s["id"]: SceneFacts(s) for s in reworded["scenes"]}
    fixed = set()  # every template's own 5-word runs (its words between the slots)
    for t, (_, wording) in TEMPLATES.items():
        for part in re.split(r"\{\d\}", wording):
            fixed |= runs(part)
    bad = []
    for q in reworded["questions"]:
        f = facts[q["scene"]]
        assert q["question"] != expected_text(f, q)
        rendered_slots = [s for _, s in slots(f, q)]
        assert q["question"].lower() != render(q["template"], *rendered_slots).lower()
        shared = runs(q["question"]) & (fixed | frame_runs(q["template"], rendered_slots))
        if shared:
            bad.append((q["id"], q["question"], sorted(shared)))
    assert bad == []


def test_every_question_names_its_things(reworded):
    facts = {s["id"]: SceneFacts(s) for s in reworded["scenes"]}
    renamed = 0
    for q in reworded["questions"]:
        f, alias = facts[q["scene"]], declared(q)
        for key, plain in slots(f, q):
            phrase = alias.get(key, plain)
            assert re.search(rf"\b{re.escape(phrase.lower())}\b", q["question"].lower()), (q["id"], phrase)
        assert set(alias) <= {k for k, _ in slots(f, q)}, q["id"]
        plurals = {k for k, v in alias.items() if k != "use" and v.lower().rstrip("s") == words(k)}
        renamed += any(k != "use" and k not in plurals for k in alias)
    assert renamed <= len(reworded["questions"]) // 4


def test_at_least_4_sentence_frames_per_template(reworded):
    facts = {s["id"]: SceneFacts(s) for s in reworded["scenes"]}
    frames = defaultdict(set)
    for q in reworded["questions"]:
        frames[q["template"]].add(frame(facts[q["scene"]], q))
    assert set(frames) == set(TEMPLATES)
    for t, fs in frames.items():
        assert len(fs) >= 4, (t, sorted(fs))
