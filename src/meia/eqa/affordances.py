"""What things are for: the versioned table ``meia/data/affordances.json`` behind the affordance questions.

Each row is a use ("cut bread"), the category it belongs to (``bread_knife``) and the other things that
could serve it too (``also``: addable categories, or the base cafe's own things such as ``knife``,
``napkin``, ``ac_unit``). A question "Is there anything in the cafe that I can use to <use>?" is asked
only when exactly one thing that serves the use is in the scene and it is an added object (answer yes),
or none is (answer no); so "cut bread" is never asked, since every table is laid with knives.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files

from meia.errors import BadInput

VERSION = 1


@dataclass(frozen=True)
class Use:
    use: str
    category: str
    also: tuple[str, ...] = ()

    @property
    def serving(self) -> frozenset:
        """Every thing that could serve this use (its category and `also`)."""
        return frozenset((self.category, *self.also))


def parse_affordances(data) -> tuple[Use, ...]:
    """Rows of an affordance table (a parsed ``affordances.json``), checked.

    Raises:
        BadInput: wrong version, a row without use or category, an unknown category, an ``also`` name that is
            neither an addable category nor a thing of the base cafe, or a use listed twice.
    """
    from meia.sim.catalogue import ADDABLE  # noqa: PLC0415
    from meia.sim.scenes import base_things  # noqa: PLC0415

    if not isinstance(data, dict) or data.get("version") != VERSION:
        raise BadInput(f"affordance table: expected version {VERSION}, got {data.get('version') if isinstance(data, dict) else data!r}")
    rows = data.get("uses")
    if not isinstance(rows, list) or not rows:
        raise BadInput("affordance table: 'uses' must be a non-empty list")
    known = set(ADDABLE) | set(base_things())
    out, seen = [], {}
    for k, r in enumerate(rows):
        if not isinstance(r, dict) or not isinstance(r.get("use"), str) or not isinstance(r.get("category"), str):
            raise BadInput(f"affordance table row {k}: expected {{'use': str, 'category': str, 'also': [...]}}")
        use = " ".join(r["use"].split())
        if not use or use != r["use"] or use.endswith(("?", ".")):
            raise BadInput(f"affordance table row {k}: the use {r['use']!r} must be plain words without end punctuation")
        if r["category"] not in ADDABLE:
            raise BadInput(f"affordance table row {k} ({use!r}): unknown category {r['category']!r}")
        also = tuple(r.get("also", ()))
        for a in also:
            if a not in known or a == r["category"]:
                raise BadInput(f"affordance table row {k} ({use!r}): 'also' names {a!r}, which is neither another "
                               "addable category nor a thing of the base cafe")
        if use in seen:
            raise BadInput(f"affordance table: the use {use!r} is listed twice ({seen[use]} and {r['category']})")
        seen[use] = r["category"]
        out.append(Use(use, r["category"], also))
    return tuple(out)


@lru_cache(maxsize=1)
def affordances() -> tuple[Use, ...]:
    """The packaged affordance table (``meia/data/affordances.json``)."""
    text = (files("meia.data") / "affordances.json").read_text(encoding="utf-8")
    return parse_affordances(json.loads(text))


def uses_of(category: str) -> list[str]:
    """The uses listed for `category`, the catalogue's affordance first."""
    return [u.use for u in affordances() if u.category == category]


def use_row(use: str) -> Use:
    """The row of `use` (exact words, spaces collapsed)."""
    key = " ".join(str(use).split())
    for u in affordances():
        if u.use == key:
            return u
    raise BadInput(f"no use {use!r} in the affordance table")
