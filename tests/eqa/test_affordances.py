"""The affordance table: every table-top category has uses, the catalogue's first; uses unique; 'also' names real things."""

from __future__ import annotations

import pytest

from meia.errors import BadInput
from meia.eqa.affordances import affordances, parse_affordances, use_row, uses_of
from meia.sim.catalogue import ADDABLE, categories_for_surface


def test_every_table_category_has_two_uses_the_first_its_catalogue_affordance():
    for c in categories_for_surface("table"):
        uses = uses_of(c)
        assert len(uses) >= 2, c
        assert uses[0] == ADDABLE[c].affordance, c


def test_uses_are_unique_and_also_lists_name_other_things():
    rows = affordances()
    assert len({u.use for u in rows}) == len(rows)
    assert use_row("cut bread").also == ("knife",)
    assert use_row("watch a video").serving == {"tablet", "laptop"}
    with pytest.raises(BadInput):
        use_row("juggle flaming torches")


@pytest.mark.parametrize("rows,needle", [
    ([{"use": "a", "category": "teapot"}, {"use": "a", "category": "thermos"}], "listed twice"),
    ([{"use": "a", "category": "unicorn"}], "unknown category 'unicorn'"),
    ([{"use": "a", "category": "teapot", "also": ["dragon"]}], "'also' names 'dragon'"),
    ([{"use": "a?", "category": "teapot"}], "plain words"),
])
def test_bad_tables_are_refused(rows, needle):
    with pytest.raises(BadInput) as exc:
        parse_affordances({"version": 1, "uses": rows})
    assert needle in str(exc.value)
    with pytest.raises(BadInput, match="version"):
        parse_affordances({"version": 2, "uses": rows})
