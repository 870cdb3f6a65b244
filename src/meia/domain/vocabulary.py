"""The cafe's vocabulary: every name and number that the domain, the simulator and the case files share.

This module is the single source of these values (DESIGN sections 2-4). `meia.domain` builds its state,
skills and goals on it; `meia.sim` imports it from `meia.domain` (never the other way round); the case
model in `meia.data.cases` validates case files with it. Pure Python, no imports from the package.

    >>> from meia.domain.vocabulary import PREDICATE_ARGS, TABLE
    >>> PREDICATE_ARGS["served"]["item"], PREDICATE_ARGS["served"]["target"] is TABLE
    (('coffee', 'water', 'milk', 'bread'), True)
"""

from __future__ import annotations

# ---------------------------------------------------------------------------- places
STATIONS: tuple[str, ...] = (
    "door", "bar", "coffee_machine", "kettle", "milk_station", "bread_cabinet", "towel_rack",
    "mop_station", "ac_panel", "light_switch", "curtains", "trash_bin",
)
"""Canonical station names (DESIGN section 2)."""

DEFAULT_TABLE_COUNT = 12
"""The default cafe has tables ``table_1`` ... ``table_12`` (the simulator's layout builds exactly these)."""

DEFAULT_TABLES: tuple[str, ...] = tuple(f"table_{i}" for i in range(1, DEFAULT_TABLE_COUNT + 1))

NEAR_TABLE_RADIUS_M = 1.8
"""A floor mess (spill, garbage) within this distance of a table's centre is "near" that table: the
``floor_clean`` goal of that table reads it, and ``mop_floor`` names that table as its target."""

# ---------------------------------------------------------------------------- things the robot holds
FOOD: tuple[str, ...] = ("coffee", "water", "milk", "bread")
"""Items that can be served with `place` (the simulator's dispensers make exactly these)."""

TOOLS: tuple[str, ...] = ("towel", "mop")
"""Cleaning tools: released only by `put_back` at their station."""

HELD_ITEMS: tuple[str, ...] = FOOD + TOOLS

SOURCE: dict[str, tuple[str, str]] = {
    "coffee": ("make_coffee", "coffee_machine"),
    "water": ("pour_water", "kettle"),
    "milk": ("grab_milk", "milk_station"),
    "bread": ("grab_bread", "bread_cabinet"),
    "towel": ("take_towel", "towel_rack"),
    "mop": ("take_mop", "mop_station"),
}
"""item -> (the skill that puts it in the hand, the station where that skill works)."""

# ---------------------------------------------------------------------------- devices
ON_OFF: tuple[str, ...] = ("on", "off")
OPEN_CLOSED: tuple[str, ...] = ("open", "closed")

TEMP_MIN, TEMP_MAX = 16, 30
"""AC set-point range in whole degrees Celsius; `cooler` / `warmer` move it by 1 and clamp to it."""

AC_CHANGES: tuple[str, ...] = ("cooler", "warmer", "on", "off")
"""What an ``ac`` goal asks for, and the `control_ac` actions (one button press each)."""

DEFAULT_LIGHTS, DEFAULT_CURTAINS, DEFAULT_AC_POWER, DEFAULT_TEMPERATURE = "on", "open", "on", 24
"""Device states of a fresh cafe (and of a case whose setup leaves them out)."""

# ---------------------------------------------------------------------------- a case's setup
MESS_SETUP_KEYS: tuple[str, ...] = ("dirty_tables", "spills_near", "garbage_near", "misplaced_chairs_at")
"""Setup keys whose value is a list of table names. ``garbage_near`` is a floor mess like a spill:
the domain folds it into the spills (``floor_clean`` / ``mop_floor``)."""

AC_SETUP_KEYS: tuple[str, ...] = ("power", "temperature")
"""Keys of ``setup.ac`` (the simulator also takes a ``mode``, which no goal reads)."""

SETUP_KEYS: tuple[str, ...] = MESS_SETUP_KEYS + ("lights", "curtains", "ac")
"""Every key a case's ``setup`` may have (all optional; DESIGN section 4)."""

# ---------------------------------------------------------------------------- goals
TABLE = "table"
"""Argument spec meaning "a table name of the cafe at hand" (the tables differ per cafe)."""

PREDICATE_ARGS: dict[str, dict[str, tuple[str, ...] | str]] = {
    "served": {"item": FOOD, "target": TABLE},
    "lights": {"state": ON_OFF},
    "curtains": {"state": OPEN_CLOSED},
    "ac": {"change": AC_CHANGES},
    "table_clean": {"target": TABLE},
    "floor_clean": {"target": TABLE},
    "chairs_straight": {"target": TABLE},
}
"""predicate -> {argument: its allowed values, or `TABLE`} (DESIGN section 4)."""

PREDICATES: dict[str, tuple[str, ...]] = {pred: tuple(args) for pred, args in PREDICATE_ARGS.items()}
"""predicate -> its fields besides ``predicate``, in order."""

__all__ = [
    "AC_CHANGES", "AC_SETUP_KEYS", "DEFAULT_AC_POWER", "DEFAULT_CURTAINS", "DEFAULT_LIGHTS", "DEFAULT_TABLES",
    "DEFAULT_TABLE_COUNT", "DEFAULT_TEMPERATURE", "FOOD", "HELD_ITEMS", "MESS_SETUP_KEYS", "NEAR_TABLE_RADIUS_M",
    "ON_OFF", "OPEN_CLOSED", "PREDICATES", "PREDICATE_ARGS", "SETUP_KEYS", "SOURCE", "STATIONS", "TABLE",
    "TEMP_MAX", "TEMP_MIN", "TOOLS",
]
