"""The addable-object catalogue: enough categories, unique names and affordances, sane shapes."""

from __future__ import annotations

import re

import pytest

from meia.errors import BadInput
from meia.sim import catalogue
from meia.sim.catalogue import ADDABLE, Addable, categories_for_surface, category_for_affordance, get_addable

# The base cafe's names, copied from the brief so the test does not trust the module's own list.
BASE_NAMES = {
    "table", "chair", "sofa", "shelf", "plant", "lamp", "picture", "cup", "plate", "fork",
    "knife", "spoon", "napkin", "bottle", "menu", "coaster", "wall", "window", "door", "bar",
    "curtain", "coffee_machine", "kettle", "milk_station", "bread_cabinet", "towel_rack",
    "mop_station", "ac_unit", "ac_panel", "light_switch", "trash_bin", "towel", "mop",
    "bread", "milk", "coffee", "water", "dirt", "spill", "garbage",
}
SURFACES = {"table", "bar", "shelf", "floor"}
REQUIRED = {
    "teapot", "vase", "laptop", "book", "newspaper", "bread_knife", "scissors", "umbrella",
    "candle", "lighter", "board_game", "chess_set", "guitar", "camera", "headphones",
    "phone_charger", "tissue_box", "salt_shaker", "pepper_mill", "sugar_bowl", "honey_jar",
    "ketchup_bottle", "cutting_board", "watering_can", "fan", "calculator", "stapler", "tape",
    "notebook", "pen", "magnifying_glass", "first_aid_kit", "fire_extinguisher", "broom",
    "dustpan", "bucket", "alarm_clock", "remote_control", "toy_car", "teddy_bear",
    "basketball", "yoga_mat",
}
ENTRIES = list(ADDABLE.values())


def test_at_least_73_categories_and_80_in_practice():
    assert len(ADDABLE) >= 73  # the paper's count
    assert len(ADDABLE) >= 80


def test_required_everyday_items_present():
    assert REQUIRED <= set(ADDABLE), sorted(REQUIRED - set(ADDABLE))


def test_keys_match_entries_and_names_are_snake_case():
    assert all(isinstance(a, Addable) for a in ENTRIES)
    assert list(ADDABLE) == [a.category for a in ENTRIES]
    assert len({a.category for a in ENTRIES}) == len(ENTRIES)
    for a in ENTRIES:
        assert re.fullmatch(r"[a-z][a-z0-9]*(_[a-z0-9]+)*", a.category), a.category


def test_no_clash_with_base_names():
    assert not set(ADDABLE) & BASE_NAMES
    assert BASE_NAMES <= catalogue.RESERVED_NAMES


def test_affordances_unique_and_phrased_for_the_question():
    affs = [a.affordance for a in ENTRIES]
    assert len(set(affs)) == len(affs), [x for x in affs if affs.count(x) > 1]
    for a in ENTRIES:
        assert a.affordance == a.affordance.strip() and a.affordance, a.category
        assert a.affordance == a.affordance.lower(), a.category
        assert not a.affordance.startswith("to "), a.category
        assert not a.affordance.endswith(("?", ".")), a.category
        question = f"Is there anything in the cafe that I can use to {a.affordance}?"
        assert category_for_affordance(a.affordance) == a.category, question


def test_synonyms_are_distinct_words_and_do_not_name_other_things():
    names_as_words = {n.replace("_", " ") for n in set(ADDABLE) | BASE_NAMES}
    seen: dict[str, str] = {}
    for a in ENTRIES:
        assert isinstance(a.synonyms, tuple)
        for syn in a.synonyms:
            assert syn == syn.strip().lower() and syn, (a.category, syn)
            assert syn not in names_as_words, (a.category, syn)
            assert syn not in seen, (a.category, syn, seen.get(syn))
            seen[syn] = a.category


def test_sizes_positive_plausible_and_consistent_with_shape():
    for a in ENTRIES:
        assert len(a.size) == 3 and all(isinstance(s, float) for s in a.size), a.category
        assert all(0.0 < s <= 2.0 for s in a.size), a.category
        w, d, h = a.size
        if a.shape == "cylinder":
            assert w == pytest.approx(d), a.category
        elif a.shape == "sphere":
            assert w == pytest.approx(d) == pytest.approx(h), a.category
        else:
            assert a.shape == "box", a.category
        if set(a.surfaces) & {"table", "bar", "shelf"}:
            assert max(a.size) <= 0.6, a.category


def test_surfaces_and_colours_valid():
    for a in ENTRIES:
        assert a.surfaces and set(a.surfaces) <= SURFACES, a.category
        assert len(set(a.surfaces)) == len(a.surfaces), a.category
        assert len(a.rgba) == 4 and all(0.0 <= c <= 1.0 for c in a.rgba), a.category
        assert a.rgba[3] > 0.0, a.category


def test_every_surface_has_items_and_large_things_stay_on_the_floor():
    for surface in sorted(SURFACES):
        names = categories_for_surface(surface)
        assert names and all(surface in ADDABLE[n].surfaces for n in names)
        assert names == [n for n in ADDABLE if surface in ADDABLE[n].surfaces]
    table = categories_for_surface("table")
    assert len(table) >= 40
    for n in ("fire_extinguisher", "broom", "guitar", "basketball", "yoga_mat", "umbrella"):
        assert ADDABLE[n].surfaces == ("floor",)
        assert n not in table


def test_entries_are_frozen():
    a = get_addable("teapot")
    with pytest.raises(Exception):
        a.size = (1.0, 1.0, 1.0)  # type: ignore[misc]
    assert hash(a) == hash(ADDABLE["teapot"])


def test_get_addable_finds_and_forgives_case():
    assert get_addable("bread_knife") is ADDABLE["bread_knife"]
    assert get_addable("Bread Knife") is ADDABLE["bread_knife"]


def test_get_addable_unknown_names_the_value_and_suggests():
    with pytest.raises(BadInput) as exc:
        get_addable("tea_pott")
    assert "tea_pott" in str(exc.value) and "teapot" in str(exc.value)
    with pytest.raises(BadInput) as exc:
        get_addable("torch")
    assert "'torch'" in str(exc.value) and "flashlight" in str(exc.value)
    with pytest.raises(BadInput) as exc:
        get_addable("zzqxv")
    assert "zzqxv" in str(exc.value)
    with pytest.raises(BadInput) as exc:
        get_addable("kettle")
    assert "kettle" in str(exc.value) and "base" in str(exc.value)
    assert isinstance(exc.value, ValueError)


def test_bad_surface_and_affordance_name_the_value():
    with pytest.raises(BadInput, match="ceiling"):
        categories_for_surface("ceiling")
    with pytest.raises(BadInput, match="fly to the moon"):
        category_for_affordance("fly to the moon")


def test_invalid_entry_rejected():
    with pytest.raises(ValueError):
        Addable("x", (0.1, 0.1, 0.1), "cone", (1, 1, 1, 1), ("table",), "do x")
    with pytest.raises(ValueError):
        Addable("x", (0.1, 0.1, 0.1), "box", (1, 1, 1, 1), ("roof",), "do x")
    with pytest.raises(ValueError):
        Addable("x", (0.0, 0.1, 0.1), "box", (1, 1, 1, 1), ("table",), "do x")
