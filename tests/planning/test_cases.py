"""planning-v1 (the hand-written 40) and the seeded generator of `meia dataset planning`."""

import json
import re
from collections import Counter
from pathlib import Path

import pytest

import meia.data
from meia.data.cases import read_cases
from meia.data.planning_gen import bank, generate_cases
from meia.domain import PREDICATES, goals_met, solve

DATA = Path(meia.data.__file__).parent
PLANNING_V1 = DATA / "cases" / "planning-v1.jsonl"


def _grams(text, n=5):
    toks = re.findall(r"[a-z0-9']+", text.lower())
    return {tuple(toks[i:i + n]) for i in range(len(toks) - n + 1)}


def _strings(obj):
    if isinstance(obj, str):
        yield obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield k
            yield from _strings(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _strings(v)


def _reference_grams():
    ref = set()
    for s in _strings(json.loads((DATA / "nlu_lexicon.json").read_text())):
        ref |= _grams(s)
    for name in ("instructions", "heldout"):
        for line in (DATA / "cases" / f"{name}.jsonl").read_text().splitlines():
            if line.strip():
                ref |= _grams(json.loads(line)["instruction"])
    return ref


def test_planning_v1_is_twenty_short_twenty_long_valid_and_reachable():
    rows = read_cases(PLANNING_V1)
    assert all(err is None for _, _, err in rows), [e for _, _, e in rows if e]
    cases = [c for _, c, _ in rows]
    assert Counter(c.kind for c in cases) == {"short": 20, "long": 20}
    preds = Counter()
    for c in cases:
        n = len(c.goals)
        assert (2 <= n <= 3) if c.kind == "short" else (3 <= n <= 5), c.id
        state = c.initial_state()
        assert not any(goals_met(c.domain_goals(), state)), c.id  # every sub-task has something to do
        assert solve(case_domain_default(), state, c.domain_goals()), c.id
        preds.update(g.predicate for g in c.goals)
    assert set(preds) == set(PREDICATES)


def case_domain_default():
    from meia.data.cases import case_domain

    return case_domain()


def test_planning_v1_wording_is_not_copied_from_the_lexicon_or_other_cases():
    ref = _reference_grams()
    copied = {}
    for line in PLANNING_V1.read_text().splitlines():
        case = json.loads(line)
        hit = _grams(case["instruction"]) & ref
        if hit:
            copied[case["id"]] = sorted(" ".join(g) for g in hit)
    assert copied == {}


def test_bank_is_not_copied_either():
    ref = _reference_grams()
    for s in _strings(bank()):
        text = s.replace("{n}", "two").replace("{item}", "coffees").replace("{table}", "table 3")
        assert not (_grams(text) & ref), s


def test_generated_cases_validate_and_the_oracle_reaches_their_goals():
    from meia.data.cases import case_domain, parse_case

    cases = generate_cases(60, seed=3)
    domain = case_domain()
    preds, kinds, anomalies = Counter(), Counter(), 0
    for raw in cases:
        case = parse_case(raw)
        n = len(case.goals)
        assert (2 <= n <= 3) if case.kind == "short" else (3 <= n <= 5)
        state = case.initial_state()
        assert not any(goals_met(case.domain_goals(), state)), raw["id"]
        plan = solve(domain, state, case.domain_goals())
        assert plan
        preds.update(g.predicate for g in case.goals)
        kinds[case.kind] += 1
        targets = {g.target for g in case.goals if g.target}
        messes = set(raw["setup"]["dirty_tables"]) | set(raw["setup"]["spills_near"]) | set(
            raw["setup"]["misplaced_chairs_at"]) | set(raw["setup"].get("garbage_near", []))
        anomalies += bool(messes - targets)
    assert set(preds) == set(PREDICATES)
    assert kinds == {"short": 30, "long": 30}
    assert anomalies >= 5  # unmentioned anomalies in the setup


def test_generator_is_seeded_and_prefix_stable():
    a, b = generate_cases(10, seed=7), generate_cases(12, seed=7)
    assert a == b[:10]
    assert generate_cases(10, seed=8) != a
    with pytest.raises(Exception, match="--n"):
        generate_cases(0, seed=1)


def test_dataset_planning_cli_writes_valid_lines(tmp_path, capsys):
    from meia.cli import main

    out = tmp_path / "gen.jsonl"
    assert main(["dataset", "planning", "--n", "6", "--seed", "2", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n"] == 6 and summary["short"] == 3
    rows = read_cases(out)
    assert len(rows) == 6 and all(err is None for _, _, err in rows)
    assert [json.loads(x) for x in out.read_text().splitlines()] == generate_cases(6, seed=2)
    assert main(["dataset", "planning", "--n", "0"]) == 2
    assert "bad --n 0" in capsys.readouterr().err
