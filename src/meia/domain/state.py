"""The symbolic cafe: named places, the robot/world state, and building it from a case's `setup`.

Pure Python, no PyBullet. A `CafeDomain` fixes which names exist (the stations of DESIGN section 2,
the tables of one cafe, and any other objects known from memory, e.g. ``plant_3``); a `CafeState`
is one frozen, hashable snapshot of everything the skills read or change. The names and numbers
(stations, items, setup keys, the AC range) come from `meia.domain.vocabulary`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from typing import Iterable, Mapping

from meia.domain.vocabulary import (  # noqa: F401 - re-exported: meia.domain.state names stay importable
    AC_SETUP_KEYS, DEFAULT_AC_POWER, DEFAULT_CURTAINS, DEFAULT_LIGHTS, DEFAULT_TABLE_COUNT, DEFAULT_TEMPERATURE, FOOD,
    HELD_ITEMS, MESS_SETUP_KEYS, ON_OFF, OPEN_CLOSED, SETUP_KEYS, SOURCE, STATIONS, TEMP_MAX, TEMP_MIN, TOOLS,
)
from meia.errors import BadInput


def _natural_key(name: str):
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


class CafeDomain:
    """The names a plan may use: stations, tables and other known objects.

    `tables` are the cafe's tables (any names not clashing with a station); `objects` are further
    known names (from memory) that `move_to` may target but nothing else acts on.
    """

    def __init__(self, tables: Iterable[str], objects: Iterable[str] = ()):
        tables = tuple(tables)
        if not tables:
            raise BadInput("a cafe domain needs at least one table")
        for name in tables:
            if not isinstance(name, str) or not name:
                raise BadInput(f"table names must be non-empty strings, got {name!r}")
            if name in STATIONS:
                raise BadInput(f"table name {name!r} clashes with a station name")
        if len(set(tables)) != len(tables):
            raise BadInput(f"duplicate table names in {list(tables)}")
        extra = set()
        for name in objects:
            if not isinstance(name, str) or not name:
                raise BadInput(f"object names must be non-empty strings, got {name!r}")
            extra.add(name)
        self.tables: tuple[str, ...] = tables
        self.stations: tuple[str, ...] = STATIONS
        self.objects: tuple[str, ...] = tuple(sorted(extra - set(tables) - set(STATIONS), key=_natural_key))
        self.known: frozenset[str] = frozenset(STATIONS) | frozenset(tables) | frozenset(self.objects)
        self._table_set = frozenset(tables)

    @classmethod
    def default(cls, n_tables: int = DEFAULT_TABLE_COUNT, objects: Iterable[str] = ()) -> "CafeDomain":
        """A domain with tables ``table_1`` ... ``table_<n_tables>``."""
        if not isinstance(n_tables, int) or n_tables < 1:
            raise BadInput(f"n_tables must be a positive integer, got {n_tables!r}")
        return cls([f"table_{i}" for i in range(1, n_tables + 1)], objects)

    def is_table(self, name: str) -> bool:
        return name in self._table_set

    def kind(self, name: str) -> str | None:
        """``"table"``, ``"station"``, ``"object"``, or None for a name the domain does not know."""
        if name in self._table_set:
            return "table"
        if name in STATIONS:
            return "station"
        if name in self.known:
            return "object"
        return None

    def require_table(self, name, what: str) -> str:
        if not isinstance(name, str) or not self.is_table(name):
            raise BadInput(f"{what}: {name!r} is not a table of this cafe (tables: {self.tables_text()})")
        return name

    def tables_text(self) -> str:
        if len(self.tables) > 4 and all(t == f"table_{i}" for i, t in enumerate(self.tables, 1)):
            return f"table_1 ... table_{len(self.tables)}"
        return ", ".join(self.tables)

    def initial_state(self, setup: Mapping | None = None, at: str = "door") -> "CafeState":
        """The state of an instruction case's `setup` (DESIGN section 4), robot at `at`, hand empty."""
        return state_from_setup(self, setup, at)

    def __repr__(self) -> str:
        return f"CafeDomain(tables={list(self.tables)!r}, objects={list(self.objects)!r})"


@dataclass(frozen=True)
class CafeState:
    """Everything the skills read or change; frozen and hashable (used as a search node).

    `served` is a multiset kept as a sorted tuple of ``(item, table, count)``; `ac_initial` is the
    AC's ``(power, temperature)`` when the case started, the reference of the ``ac`` goal. `spills`
    holds the tables with a floor mess near them: a setup's ``spills_near`` and ``garbage_near`` both
    land here (one mop clears either).
    """

    place: str = "door"
    held: str | None = None
    lights: str = DEFAULT_LIGHTS
    curtains: str = DEFAULT_CURTAINS
    ac_power: str = DEFAULT_AC_POWER
    temperature: int = DEFAULT_TEMPERATURE
    ac_initial: tuple[str, int] = (DEFAULT_AC_POWER, DEFAULT_TEMPERATURE)
    dirty_tables: frozenset[str] = field(default_factory=frozenset)
    spills: frozenset[str] = field(default_factory=frozenset)
    misplaced_chairs: frozenset[str] = field(default_factory=frozenset)
    served: tuple[tuple[str, str, int], ...] = ()

    def served_count(self, item: str, table: str) -> int:
        for it, tb, n in self.served:
            if it == item and tb == table:
                return n
        return 0

    def with_served(self, item: str, table: str) -> "CafeState":
        """This state with one more `item` on `table`."""
        counts = {(it, tb): n for it, tb, n in self.served}
        counts[(item, table)] = counts.get((item, table), 0) + 1
        served = tuple(sorted((it, tb, n) for (it, tb), n in counts.items()))
        return replace(self, served=served)

    def to_dict(self) -> dict:
        return {
            "place": self.place,
            "held": self.held,
            "lights": self.lights,
            "curtains": self.curtains,
            "ac": {"power": self.ac_power, "temperature": self.temperature},
            "ac_initial": {"power": self.ac_initial[0], "temperature": self.ac_initial[1]},
            "dirty_tables": sorted(self.dirty_tables, key=_natural_key),
            "spills_near": sorted(self.spills, key=_natural_key),
            "misplaced_chairs_at": sorted(self.misplaced_chairs, key=_natural_key),
            "served": [{"item": it, "target": tb, "count": n} for it, tb, n in self.served],
        }


def require_state(state) -> "CafeState":
    """`state` itself if it is a `CafeState`, else `BadInput` (build one with `CafeDomain.initial_state`)."""
    if not isinstance(state, CafeState):
        raise BadInput(f"expected a CafeState (see CafeDomain.initial_state), got {type(state).__name__}")
    return state


def _table_list(domain: CafeDomain, key: str, value) -> frozenset[str]:
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple, set, frozenset)):
        raise BadInput(f"setup.{key} must be a list of table names, got {value!r}")
    for name in value:
        domain.require_table(name, f"setup.{key}")
    return frozenset(value)


def _choice(key: str, value, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise BadInput(f"setup.{key} must be one of {'/'.join(allowed)}, got {value!r}")
    return value


def state_from_setup(domain: CafeDomain, setup: Mapping | None = None, at: str = "door") -> CafeState:
    """Build the initial `CafeState`; raises `BadInput` naming any unknown key or bad value."""
    if setup is None:
        setup = {}
    if not isinstance(setup, Mapping):
        raise BadInput(f"setup must be an object, got {setup!r}")
    unknown = [k for k in setup if k not in SETUP_KEYS]
    if unknown:
        raise BadInput(f"unknown setup key {unknown[0]!r} (allowed: {', '.join(SETUP_KEYS)})")
    if not isinstance(at, str) or domain.kind(at) is None:
        raise BadInput(f"start place {at!r} is not a known object")
    power, temperature = DEFAULT_AC_POWER, DEFAULT_TEMPERATURE
    if "ac" in setup:
        ac = setup["ac"]
        if not isinstance(ac, Mapping):
            raise BadInput(f"setup.ac must be an object with power/temperature, got {ac!r}")
        bad = [k for k in ac if k not in AC_SETUP_KEYS]
        if bad:
            raise BadInput(f"unknown setup key 'ac.{bad[0]}' (allowed: {', '.join(AC_SETUP_KEYS)})")
        power = _choice("ac.power", ac.get("power", power), ON_OFF)
        temperature = ac.get("temperature", temperature)
        if isinstance(temperature, bool) or not isinstance(temperature, int) or not TEMP_MIN <= temperature <= TEMP_MAX:
            raise BadInput(f"setup.ac.temperature must be an integer in {TEMP_MIN}..{TEMP_MAX}, got {temperature!r}")
    return CafeState(
        place=at,
        held=None,
        lights=_choice("lights", setup.get("lights", DEFAULT_LIGHTS), ON_OFF),
        curtains=_choice("curtains", setup.get("curtains", DEFAULT_CURTAINS), OPEN_CLOSED),
        ac_power=power,
        temperature=temperature,
        ac_initial=(power, temperature),
        dirty_tables=_table_list(domain, "dirty_tables", setup.get("dirty_tables", [])),
        spills=_table_list(domain, "spills_near", setup.get("spills_near", []))
        | _table_list(domain, "garbage_near", setup.get("garbage_near", [])),
        misplaced_chairs=_table_list(domain, "misplaced_chairs_at", setup.get("misplaced_chairs_at", [])),
    )
