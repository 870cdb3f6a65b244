"""Seeded generator of instruction-planning cases (``meia dataset planning --n N --seed S``).

Each case samples an executable set of sub-tasks from the symbolic domain - every goal predicate (served items,
lights, curtains, AC changes, table/floor cleaning, chairs) and so every skill - with a setup in which no goal holds
(the messes to clean are in it; some cases carry an unmentioned anomaly elsewhere, e.g. a dirty table nobody asked
about), and words it colloquially from the template-and-paraphrase bank ``meia/data/planning_bank.json`` (written
for this generator). Every case is a valid `meia.data.cases.Case`; the domain oracle finds a plan for its goals.
Case ``i`` depends only on ``(seed, i)``, so a larger ``n`` extends a smaller one.

    >>> from meia.data.planning_gen import generate_cases
    >>> [c["kind"] for c in generate_cases(4, seed=0)]
    ['short', 'long', 'short', 'long']
"""

from __future__ import annotations

import json
import random
from functools import lru_cache
from importlib.resources import files
from typing import Sequence

from meia.errors import BadInput

SHORT_GOALS = (2, 3)
LONG_GOALS = (3, 5)
_SINGLE = ("lights", "curtains", "ac")  # at most one goal of each per case
_MESS = {"table_clean": "dirty_tables", "floor_clean": "spills_near", "chairs_straight": "misplaced_chairs_at"}
_PREDICATES = ("served", "served", "lights", "curtains", "ac", "table_clean", "floor_clean", "chairs_straight")

__all__ = ["bank", "generate_case", "generate_cases", "write_cases"]


@lru_cache(maxsize=1)
def bank() -> dict:
    """The template-and-paraphrase bank (a data file of the package)."""
    return json.loads((files("meia.data") / "planning_bank.json").read_text(encoding="utf-8"))


def _sample_goals(rng: random.Random, n_goals: int, guest: str, tables: Sequence[str]):
    setup = {"dirty_tables": [], "spills_near": [], "misplaced_chairs_at": [], "lights": "on", "curtains": "open",
             "ac": {"power": "on", "temperature": rng.randint(20, 26)}}
    goals, used = [], set()
    while len(goals) < n_goals:
        pred = rng.choice(_PREDICATES)
        if pred in _SINGLE and pred in used:
            continue
        if pred == "served":
            item = rng.choice(("coffee", "water", "milk", "bread"))
            target = guest if rng.random() < 0.85 else rng.choice([t for t in tables if t != guest])
            count = min(n_goals - len(goals), rng.choice((1, 1, 1, 2, 2, 3)))
            goals += [{"predicate": "served", "item": item, "target": target}] * count
        elif pred == "lights":
            state = rng.choice(("on", "off"))
            setup["lights"] = "off" if state == "on" else "on"
            goals.append({"predicate": "lights", "state": state})
        elif pred == "curtains":
            state = rng.choice(("open", "closed"))
            setup["curtains"] = "closed" if state == "open" else "open"
            goals.append({"predicate": "curtains", "state": state})
        elif pred == "ac":
            change = rng.choice(("cooler", "warmer", "on", "off"))
            setup["ac"]["power"] = "off" if change == "on" else "on"
            goals.append({"predicate": "ac", "change": change})
        else:
            key = _MESS[pred]
            free = [t for t in tables if t not in setup[key]]
            target = guest if (guest in free and rng.random() < 0.5) else rng.choice(free)
            if pred == "floor_clean" and rng.random() < 0.3:
                key = "garbage_near"
                setup.setdefault(key, [])
            setup[key].append(target)
            goals.append({"predicate": pred, "target": target})
        used.add(pred)
    if rng.random() < 0.3:  # an anomaly nobody mentions: not a goal
        key = rng.choice(("dirty_tables", "spills_near", "misplaced_chairs_at"))
        pred = {v: k for k, v in _MESS.items()}[key]
        busy = {g.get("target") for g in goals if g["predicate"] == pred} | set(setup.get("garbage_near", []))
        spare = [t for t in tables if t not in setup[key] and t not in busy and t != guest]
        if spare:
            setup[key].append(rng.choice(spare))
    return setup, goals


def _table_words(rng: random.Random, table: str, guest: str) -> str:
    b = bank()
    return rng.choice(b["own_table"]) if table == guest else f"table {table.rsplit('_', 1)[1]}"


def _clauses(rng: random.Random, goals: list[dict], guest: str) -> list[str]:
    b = bank()
    out, served = [], {}
    for g in goals:  # served goals grouped into counts, in order of first mention
        if g["predicate"] == "served":
            served.setdefault((g["item"], g["target"]), 0)
            served[(g["item"], g["target"])] += 1
    said = set()
    for g in goals:
        pred = g["predicate"]
        if pred == "served":
            key = (g["item"], g["target"])
            if key in said:
                continue
            said.add(key)
            n = served[key]
            singular, plural = rng.choice(b["items"][g["item"]])
            count = "a" if n == 1 else b["count_words"][str(n)]
            if n == 1 and singular[0] in "aeiou":
                count = "an"
            which = "own" if g["target"] == guest else "other"
            text = rng.choice(b["served"][which]).format(n=count, item=singular if n == 1 else plural,
                                                         table=_table_words(rng, g["target"], guest))
        elif pred in ("lights", "curtains"):
            text = rng.choice(b[pred][g["state"]])
        elif pred == "ac":
            text = rng.choice(b["ac"][g["change"]])
        else:
            text = rng.choice(b[pred]).format(table=_table_words(rng, g["target"], guest))
        out.append(text)
    return out


def _sentence(clause: str) -> str:
    return clause[0].upper() + clause[1:]


def _lower(clause: str) -> str:
    """A clause continuing a sentence: lower-case first letter, except for "I" and "AC"-like words."""
    first = clause.split(" ", 1)[0]
    if first in ("I", "I'm", "I'd") or first.isupper():
        return clause
    return clause[0].lower() + clause[1:]


def generate_case(seed: int, index: int, tables: Sequence[str] | None = None) -> dict:
    """Case `index` of the seeded set: short for even indices, long for odd ones."""
    from meia.data.cases import case_domain, parse_case

    domain = case_domain(tables)
    rng = random.Random(f"planning-gen:{seed}:{index}")
    kind = "short" if index % 2 == 0 else "long"
    lo, hi = SHORT_GOALS if kind == "short" else LONG_GOALS
    guest = rng.choice(domain.tables)
    setup, goals = _sample_goals(rng, rng.randint(lo, hi), guest, domain.tables)
    clauses = _clauses(rng, goals, guest)
    b = bank()
    opener = rng.choice(b["openers"])
    text = opener + (_lower(clauses[0]) if opener.endswith(", ") else _sentence(clauses[0]))
    for clause in clauses[1:]:
        text += rng.choice(b["joiners"]) + _lower(clause)
    text += rng.choice(b["closers"])
    case = {"id": f"g{seed}-{index:04d}", "kind": kind, "instruction": text, "context": {"guest_table": guest},
            "setup": setup, "goals": goals}
    parse_case(case, tables)  # the one model of a valid case
    return case


def generate_cases(n: int, seed: int = 0, tables: Sequence[str] | None = None) -> list[dict]:
    """`n` cases from `seed` (half short, half long)."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise BadInput(f"--n must be a positive integer, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise BadInput(f"--seed must be an integer >= 0, got {seed!r}")
    return [generate_case(seed, i, tables) for i in range(n)]


def write_cases(cases: Sequence[dict], path) -> None:
    """Write the cases as JSON Lines, whole (a temporary file, then renamed)."""
    import os
    from pathlib import Path

    path = Path(path)
    tmp = path.with_name(f".{path.name}.partial")
    try:
        tmp.write_text("".join(json.dumps(c) + "\n" for c in cases), encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
