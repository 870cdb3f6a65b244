"""The default cafe: a deterministic layout of ~800 objects in 13 categories.

Description:
    A 20 m x 14 m room (x in [0, 20], y in [0, 14]) with walls, seven windows and
    their curtains, an entrance door in the south wall near x = 2, a bar along the
    north wall with the coffee machine, kettle and milk station on it, a bread
    cabinet, towel rack, mop station, trash bin, light switch, curtain control and an
    air conditioner with its control panel; twelve tables of 2, 4 and 6 seats with
    their chairs, laid for guests; sofas, shelves of bottles and books, plants, lamps
    and pictures.

Randomisation:
    The fixed layout (walls, tables, stations, shelves, sofas) is the same for every
    seed. The seed moves the movable things: chairs jitter by a few centimetres, the
    tableware is laid with small offsets and turns, each table's decoration differs,
    the shelves hold a different mix of bottles and books, plants shift.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from meia.domain import STATIONS  # noqa: F401 - the domain's canonical station names (DESIGN section 2)
from meia.errors import BadInput

ROOM = (20.0, 14.0)
WALL_H = 3.0
WALL_T = 0.2
DOOR_X = (1.4, 2.6)
START_POSE = (2.0, 1.0, math.pi / 2)

CATEGORIES = (
    "structure", "table", "chair", "sofa", "shelf", "tableware", "bottle", "book",
    "plant", "lamp", "picture", "decor", "equipment",
)

# colours
WOOD = (0.55, 0.36, 0.2, 1.0)
DARK_WOOD = (0.35, 0.22, 0.12, 1.0)
WHITE = (0.95, 0.95, 0.93, 1.0)
METAL = (0.6, 0.62, 0.65, 1.0)
BLACK = (0.08, 0.08, 0.08, 1.0)
WALL = (0.86, 0.82, 0.74, 1.0)
GLASS = (0.55, 0.75, 0.9, 1.0)
CURTAIN = (0.55, 0.12, 0.15, 1.0)


Part = tuple  # (shape, (w, d, h), (ox, oy, oz), rgba)


@dataclass
class ObjectSpec:
    """One object of the layout: what it is, what it looks like, where it starts."""

    name: str
    category: str
    parts: tuple
    position: tuple
    yaw: float = 0.0
    kind: str = "static"  # static | station | device_part | movable
    table: str | None = None  # the table it belongs to (chairs, tableware, decor)
    attrs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class TableSpec:
    name: str
    seats: int
    center: tuple
    size: tuple  # top (w along x, d along y)
    height: float = 0.75


def box(size, offset=(0, 0, 0), rgba=WOOD) -> Part:
    return ("box", tuple(float(v) for v in size), tuple(float(v) for v in offset), tuple(rgba))


def cyl(diameter, height, offset=(0, 0, 0), rgba=WHITE) -> Part:
    return ("cylinder", (float(diameter), float(diameter), float(height)), tuple(float(v) for v in offset), tuple(rgba))


def sphere(diameter, offset=(0, 0, 0), rgba=WHITE) -> Part:
    d = float(diameter)
    return ("sphere", (d, d, d), tuple(float(v) for v in offset), tuple(rgba))


TABLE_SIZES = {2: (0.7, 0.7), 4: (1.2, 0.8), 6: (1.8, 0.9)}
# row-major from the door: the seat count of each table
TABLE_SEATS = (2, 4, 4, 6, 4, 2, 6, 4, 6, 4, 2, 2)
TABLE_XS = (4.5, 8.5, 12.5, 16.5)
TABLE_YS = (3.0, 6.4, 9.8)


def table_specs() -> list[TableSpec]:
    out = []
    k = 0
    for y in TABLE_YS:
        for x in TABLE_XS:
            seats = TABLE_SEATS[k]
            k += 1
            out.append(TableSpec(f"table_{k}", seats, (x, y), TABLE_SIZES[seats]))
    return out


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0 or seed >= 2**32:
        raise BadInput(f"bad seed {seed!r}: expected an integer in [0, 2**32)")
    return int(seed)


def seat_poses(t: TableSpec) -> list[tuple[float, float, float]]:
    """Home (x, y, yaw) of each chair of a table; a chair faces the table."""
    cx, cy = t.center
    w, d = t.size
    per_side = t.seats // 2
    xs = {1: (0.0,), 2: (-0.3, 0.3), 3: (-0.6, 0.0, 0.6)}[per_side]
    out = []
    for side in (-1, 1):
        for ox in xs:
            yaw = math.pi / 2 if side < 0 else -math.pi / 2
            out.append((cx + ox, cy + side * (d / 2 + 0.32), yaw))
    return out


def chair_parts(rgba=DARK_WOOD) -> tuple:
    legs = tuple(box((0.04, 0.04, 0.45), (sx * 0.18, sy * 0.18, 0.225), rgba) for sx in (-1, 1) for sy in (-1, 1))
    # local frame: the chair faces +x (towards the table); the back is at -x
    return (box((0.42, 0.42, 0.05), (0, 0, 0.47), rgba), box((0.05, 0.42, 0.45), (-0.19, 0, 0.72), rgba)) + legs


def table_parts(t: TableSpec) -> tuple:
    w, d = t.size
    top = box((w, d, 0.04), (0, 0, t.height - 0.02), WOOD)
    legs = tuple(
        box((0.05, 0.05, t.height - 0.04), (sx * (w / 2 - 0.06), sy * (d / 2 - 0.06), (t.height - 0.04) / 2), DARK_WOOD)
        for sx in (-1, 1) for sy in (-1, 1)
    )
    return (top,) + legs


class _Builder:
    def __init__(self, seed: int):
        self.rng = np.random.default_rng(seed)
        self.specs: list[ObjectSpec] = []
        self.counts: dict[str, int] = {}

    def name(self, base: str) -> str:
        self.counts[base] = self.counts.get(base, 0) + 1
        return f"{base}_{self.counts[base]}"

    def add(self, name, category, parts, position, yaw=0.0, kind="static", table=None, **attrs) -> ObjectSpec:
        spec = ObjectSpec(name, category, tuple(parts), tuple(float(v) for v in position), float(yaw), kind, table, attrs)
        self.specs.append(spec)
        return spec

    def jitter(self, scale: float) -> float:
        return float(self.rng.uniform(-scale, scale))


def build_layout(seed: int = 0) -> tuple[list[ObjectSpec], list[TableSpec]]:
    """All objects of the default cafe for `seed` (see the module docstring)."""
    seed = check_seed(seed)
    b = _Builder(seed)
    tables = table_specs()
    _structure(b)
    _tables(b, tables)
    _bar_and_stations(b)
    _furniture(b)
    return b.specs, tables


# ---------------------------------------------------------------- structure
def _structure(b: _Builder) -> None:
    W, H = ROOM
    b.add("floor", "structure", [box((W + 2 * WALL_T, H + 2 * WALL_T, 0.02), (0, 0, -0.01), (0.7, 0.66, 0.6, 1))], (W / 2, H / 2, 0))
    b.add("ceiling", "structure", [box((W + 2 * WALL_T, H + 2 * WALL_T, 0.05), (0, 0, WALL_H + 0.025), (0.93, 0.92, 0.9, 1))], (W / 2, H / 2, 0))
    b.add("wall_north", "structure", [box((W + 2 * WALL_T, WALL_T, WALL_H), (0, 0, WALL_H / 2), WALL)], (W / 2, H + WALL_T / 2, 0))
    b.add("wall_west", "structure", [box((WALL_T, H, WALL_H), (0, 0, WALL_H / 2), WALL)], (-WALL_T / 2, H / 2, 0))
    b.add("wall_east", "structure", [box((WALL_T, H, WALL_H), (0, 0, WALL_H / 2), WALL)], (W + WALL_T / 2, H / 2, 0))
    x0, x1 = DOOR_X
    left = x0 + WALL_T
    b.add("wall_south_1", "structure", [box((left, WALL_T, WALL_H), (0, 0, WALL_H / 2), WALL)], (left / 2 - WALL_T, -WALL_T / 2, 0))
    right = W + WALL_T - x1
    b.add("wall_south_2", "structure", [box((right, WALL_T, WALL_H), (0, 0, WALL_H / 2), WALL)], (x1 + right / 2, -WALL_T / 2, 0))
    # lintel above the door, and the door itself (closed, in the gap)
    b.add("wall_south_3", "structure", [box((x1 - x0, WALL_T, 0.8), (0, 0, 2.6), WALL)], ((x0 + x1) / 2, -WALL_T / 2, 0))
    b.add("door", "structure", [box((x1 - x0, 0.06, 2.2), (0, 0, 1.1), (0.4, 0.25, 0.12, 1)), box((0.04, 0.08, 0.15), (0.45, 0.06, 1.0), METAL)],
          ((x0 + x1) / 2, -0.05, 0), kind="station")
    # windows: four on the south wall, two on the east wall, each with two curtain panels
    for x in (6.0, 10.0, 14.0, 18.0):
        win = b.add(b.name("window"), "structure", [box((2.0, 0.03, 1.6), (0, 0, 1.6), GLASS)], (x, 0.015, 0))
        _curtains_for(b, win, axis="x")
    for y in (3.5, 10.5):
        win = b.add(b.name("window"), "structure", [box((0.03, 2.0, 1.6), (0, 0, 1.6), GLASS)], (W - 0.015, y, 0))
        _curtains_for(b, win, axis="y")


def curtain_offsets(state: str) -> tuple[float, float]:
    """Offsets of a window's two panels from its centre, along the wall."""
    return (-0.5, 0.5) if state == "closed" else (-1.42, 1.42)


def _curtains_for(b: _Builder, win: ObjectSpec, axis: str) -> None:
    wx, wy, _ = win.position
    for k, off in enumerate(curtain_offsets("open")):
        if axis == "x":
            parts = [box((1.0, 0.04, 2.3), (0, 0, 1.45), CURTAIN)]
            pos = (wx + off, wy + 0.1, 0)
        else:
            parts = [box((0.04, 1.0, 2.3), (0, 0, 1.45), CURTAIN)]
            pos = (wx - 0.1, wy + off, 0)
        b.add(b.name("curtain"), "decor", parts, pos, kind="device_part", window=win.name, axis=axis, side=k,
              center=(wx, wy))


# ---------------------------------------------------------------- tables
def _tables(b: _Builder, tables: list[TableSpec]) -> None:
    for t in tables:
        cx, cy = t.center
        b.add(t.name, "table", table_parts(t), (cx, cy, 0), kind="station", seats=t.seats, size=t.size, height=t.height)
        for k, (x, y, yaw) in enumerate(seat_poses(t)):
            x, y, yaw = x + b.jitter(0.03), y + b.jitter(0.03), yaw + b.jitter(0.05)
            b.add(b.name("chair"), "chair", chair_parts(), (x, y, 0), yaw, kind="movable", table=t.name, home=(x, y, yaw), seat=k)
            _place_setting(b, t, x, y)
        _table_decor(b, t)
        # pendant lamp above the table
        b.add(b.name("lamp"), "lamp", [cyl(0.02, 0.5, (0, 0, 2.55), BLACK), cyl(0.4, 0.2, (0, 0, 2.2), (0.9, 0.85, 0.6, 1))],
              (cx, cy, 0), kind="device_part", light=True)


def _place_setting(b: _Builder, t: TableSpec, chair_x: float, chair_y: float) -> None:
    """Plate, cup, cutlery and napkin in front of one seat."""
    cx, cy = t.center
    side = 1 if chair_y > cy else -1
    px = chair_x + b.jitter(0.02)
    py = cy + side * (t.size[1] / 2 - 0.17) + b.jitter(0.015)
    z = t.height
    b.add(b.name("plate"), "tableware", [cyl(0.24, 0.02, (0, 0, 0.01), WHITE)], (px, py, z), kind="movable", table=t.name)
    cup_dx = 0.16 + b.jitter(0.02)
    b.add(b.name("cup"), "tableware", [cyl(0.08, 0.1, (0, 0, 0.05), (0.92, 0.92, 0.88, 1))], (px + cup_dx, py - side * 0.08, z),
          kind="movable", table=t.name)
    turn = b.jitter(0.15)
    for k, (base, dx) in enumerate((("fork", -0.15), ("knife", 0.15), ("spoon", 0.19))):
        b.add(b.name(base), "tableware", [box((0.02, 0.18, 0.01), (0, 0, 0.005), METAL)], (px + dx, py, z), turn,
              kind="movable", table=t.name)
    b.add(b.name("napkin"), "tableware", [box((0.14, 0.14, 0.006), (0, 0, 0.003), (0.9, 0.9, 1.0, 1))],
          (px - 0.15, py - side * 0.12, z), kind="movable", table=t.name)


DECOR = {
    "vase": lambda: [cyl(0.09, 0.2, (0, 0, 0.1), (0.2, 0.45, 0.7, 1)), sphere(0.12, (0, 0, 0.24), (0.9, 0.3, 0.4, 1))],
    "candle": lambda: [cyl(0.06, 0.12, (0, 0, 0.06), (0.97, 0.95, 0.85, 1))],
    "menu": lambda: [box((0.15, 0.04, 0.22), (0, 0, 0.11), (0.15, 0.3, 0.2, 1))],
    "sugar_bowl": lambda: [cyl(0.09, 0.07, (0, 0, 0.035), WHITE)],
    "salt_shaker": lambda: [cyl(0.035, 0.09, (0, 0, 0.045), (0.9, 0.9, 0.9, 1))],
}


def _table_decor(b: _Builder, t: TableSpec) -> None:
    cx, cy = t.center
    kinds = sorted(DECOR)
    chosen = [kinds[i] for i in b.rng.choice(len(kinds), size=4, replace=False)]
    for k, kind in enumerate(chosen):
        ox = (-0.18 + 0.12 * k) * (t.size[0] / 0.7) ** 0.5 + b.jitter(0.02)
        oy = b.jitter(0.04)
        b.add(b.name(kind), "decor", DECOR[kind](), (cx + ox, cy + oy, t.height), b.jitter(1.0), kind="movable", table=t.name)


# ---------------------------------------------------------------- bar and stations
BAR = {"x": (2.0, 10.0), "y": 12.9, "depth": 0.7, "height": 1.05}


def _bar_and_stations(b: _Builder) -> None:
    x0, x1 = BAR["x"]
    y, d, h = BAR["y"], BAR["depth"], BAR["height"]
    b.add("bar", "structure", [box((x1 - x0, d, h), (0, 0, h / 2), DARK_WOOD), box((x1 - x0 + 0.1, d + 0.1, 0.04), (0, 0, h + 0.02), (0.2, 0.2, 0.22, 1))],
          ((x0 + x1) / 2, y, 0), kind="station")
    top = h + 0.04
    front = y - d / 2
    b.add("coffee_machine", "equipment",
          [box((0.4, 0.4, 0.45), (0, 0, 0.225), (0.15, 0.15, 0.16, 1)), box((0.12, 0.1, 0.05), (0, -0.22, 0.2), METAL),
           box((0.3, 0.12, 0.02), (0, -0.2, 0.01), METAL)],
          (3.0, y, top), kind="station", dispense=(3.0, front + 0.12, top))
    b.add("kettle", "equipment", [cyl(0.18, 0.25, (0, 0, 0.125), METAL), box((0.03, 0.12, 0.12), (0.1, 0, 0.15), BLACK)],
          (4.5, y, top), kind="station", dispense=(4.75, front + 0.12, top))
    b.add("milk_station", "equipment",
          [box((0.45, 0.35, 0.35), (0, 0, 0.175), (0.92, 0.92, 0.95, 1)), box((0.15, 0.05, 0.05), (0, -0.2, 0.12), (0.3, 0.5, 0.9, 1))],
          (6.0, y, top), kind="station", dispense=(6.3, front + 0.12, top))
    b.add("bread_cabinet", "equipment",
          [box((0.8, 0.5, 1.0), (0, 0, 0.5), (0.75, 0.55, 0.3, 1)), box((0.7, 0.02, 0.5), (0, -0.26, 0.7), GLASS)],
          (11.0, 13.7, 0), kind="station", dispense=(11.0, 13.35, 1.0))
    for k in range(40):  # cups and glasses along the back of the bar
        x = 7.0 + 0.075 * k + b.jitter(0.005)
        if k % 2:
            b.add(b.name("cup"), "tableware", [cyl(0.07, 0.09, (0, 0, 0.045), WHITE)], (x, y + 0.22, top), kind="movable")
        else:
            b.add(b.name("glass"), "tableware", [cyl(0.065, 0.12, (0, 0, 0.06), (0.8, 0.9, 0.95, 1))], (x, y + 0.22, top), kind="movable")
    for x in (7.6, 8.4, 9.2):
        # bar stools: east end of the bar, clear of the stations
        b.add(b.name("stool"), "chair", [cyl(0.36, 0.05, (0, 0, 0.75), BLACK), cyl(0.06, 0.72, (0, 0, 0.36), METAL)],
              (x, front - 0.35, 0), kind="movable", home=(x, front - 0.35, 0.0))
    # west wall: light switch near the door, towel rack, mop station, trash bin
    b.add("light_switch", "equipment", [box((0.03, 0.1, 0.14), (0, 0, 1.25), WHITE), box((0.02, 0.04, 0.06), (0.02, 0, 1.25), BLACK)],
          (0.015, 1.3, 0), kind="station")
    b.add("towel_rack", "equipment", [box((0.08, 0.6, 1.2), (0, 0, 0.6), METAL), box((0.2, 0.6, 0.03), (0.1, 0, 1.0), METAL)],
          (0.05, 9.6, 0), kind="station", tool_at=(0.22, 9.6, 0.96))
    b.add("mop_station", "equipment", [box((0.4, 0.5, 0.3), (0, 0, 0.15), (0.2, 0.5, 0.3, 1)), box((0.05, 0.5, 1.0), (-0.18, 0, 0.8), METAL)],
          (0.25, 10.8, 0), kind="station", tool_at=(0.3, 10.8, 0.3))
    b.add("trash_bin", "equipment", [cyl(0.45, 0.7, (0, 0, 0.35), (0.25, 0.3, 0.25, 1))], (0.35, 12.2, 0), kind="station")
    b.add("curtains", "equipment", [box((0.2, 0.03, 0.3), (0, 0, 1.25), WHITE), box((0.06, 0.02, 0.06), (0, 0.02, 1.3), (0.2, 0.2, 0.6, 1))],
          (4.0, 0.015, 0), kind="station")
    # air conditioner high on the east wall, its control panel within reach, its buttons separate bodies
    b.add("ac_unit", "equipment", [box((0.25, 1.2, 0.35), (0, 0, 2.45), WHITE), box((0.02, 0.4, 0.05), (-0.13, 0, 2.35), (0.3, 0.3, 0.3, 1))],
          (W_EAST - 0.125, 7.3, 0), kind="device_part")
    b.add("ac_panel", "equipment", [box((0.03, 0.3, 0.36), (0, 0, 0), (0.9, 0.9, 0.92, 1))], (W_EAST - 0.015, AC_PANEL_Y, AC_PANEL_Z), kind="station")
    b.add("ac_display", "equipment", [box((0.01, 0.2, 0.08), (0, 0, 0), (0.1, 0.1, 0.1, 1))], (W_EAST - 0.035, AC_PANEL_Y, AC_PANEL_Z + 0.11), kind="device_part")
    for name, (dy, dz), rgba in AC_BUTTONS:
        b.add(name, "equipment", [box((0.02, 0.06, 0.05), (0, 0, 0), rgba)], (W_EAST - 0.04, AC_PANEL_Y + dy, AC_PANEL_Z + dz), kind="device_part")


W_EAST = ROOM[0]
AC_PANEL_Y = 6.4
AC_PANEL_Z = 1.25
AC_BUTTONS = (
    ("ac_button_power", (0.08, 0.0), (0.85, 0.1, 0.1, 1)),
    ("ac_button_mode", (-0.08, 0.0), (0.2, 0.6, 0.2, 1)),
    ("ac_button_temp_up", (0.08, -0.1), (0.9, 0.55, 0.1, 1)),
    ("ac_button_temp_down", (-0.08, -0.1), (0.1, 0.35, 0.85, 1)),
)


# ---------------------------------------------------------------- furniture and decoration
def _furniture(b: _Builder) -> None:
    W, H = ROOM
    # shelves: three on the west wall, three behind the bar
    shelves = [((0.2, y), math.pi / 2) for y in (3.0, 4.6, 6.2)] + [((x, 13.78), math.pi) for x in (3.5, 6.0, 8.5)]
    for (x, y), yaw in shelves:
        name = b.name("shelf")
        boards = tuple(box((1.2, 0.35, 0.03), (0, 0, z), DARK_WOOD) for z in (0.02, 0.4, 0.8, 1.2, 1.6, 2.0))
        sides = tuple(box((0.03, 0.35, 2.0), (sx * 0.6, 0, 1.0), DARK_WOOD) for sx in (-1, 1))
        b.add(name, "shelf", boards + sides, (x, y, 0), yaw - math.pi / 2, kind="static")
        c, s = math.cos(yaw - math.pi / 2), math.sin(yaw - math.pi / 2)
        for z in (0.035, 0.415, 0.815, 1.215, 1.615):
            for k in range(8):
                lx = -0.5 + k * (1.0 / 7) + b.jitter(0.01)
                px, py = x + c * lx, y + s * lx
                if b.rng.random() < 0.5:
                    colour = tuple(float(v) for v in b.rng.uniform(0.1, 0.8, 3)) + (1.0,)
                    b.add(b.name("bottle"), "bottle", [cyl(0.07, 0.26, (0, 0, 0.13), colour)], (px, py, z), kind="movable")
                else:
                    colour = tuple(float(v) for v in b.rng.uniform(0.1, 0.9, 3)) + (1.0,)
                    b.add(b.name("book"), "book", [box((0.04, 0.2, 0.26), (0, 0, 0.13), colour)], (px, py, z), yaw - math.pi / 2,
                          kind="movable")
    # sofas: three along the north wall east of the bar, one on the west wall
    for x in (13.2, 15.6, 18.0):
        b.add(b.name("sofa"), "sofa", _sofa_parts(), (x, 13.45, 0), -math.pi / 2)
    b.add(b.name("sofa"), "sofa", _sofa_parts(), (0.5, 7.9, 0), 0.0)
    # plants
    for x, y in ((0.5, 0.6), (19.4, 0.6), (19.4, 13.4), (11.9, 13.4), (0.5, 13.4), (3.3, 0.5), (8.0, 0.5), (12.0, 0.5),
                 (16.0, 0.5), (19.5, 2.2), (19.5, 8.9), (19.5, 12.2), (0.5, 2.1), (0.5, 8.9), (10.5, 6.4), (14.5, 6.4)):
        x, y = x + b.jitter(0.05), y + b.jitter(0.05)
        b.add(b.name("plant"), "plant", [cyl(0.35, 0.4, (0, 0, 0.2), (0.45, 0.25, 0.15, 1)), sphere(0.6, (0, 0, 0.75), (0.15, 0.5, 0.2, 1))],
              (x, y, 0), kind="movable")
    # floor lamps
    for x, y in ((19.5, 5.0), (12.0, 12.9), (0.5, 11.5), (19.5, 10.0), (10.5, 0.5), (1.0, 5.4)):
        b.add(b.name("lamp"), "lamp", [cyl(0.3, 0.03, (0, 0, 0.015), BLACK), cyl(0.03, 1.5, (0, 0, 0.75), BLACK),
                                       cyl(0.35, 0.3, (0, 0, 1.6), (0.9, 0.85, 0.6, 1))], (x, y, 0), kind="device_part", light=True)
    # pictures on the walls
    for k, x in enumerate((12.5, 14.8, 17.2, 19.0)):
        b.add(b.name("picture"), "picture", [box((0.8, 0.03, 0.6), (0, 0, 0), _picture_colour(b))], (x, H - 0.02, 1.9))
    for y in (8.4, 12.9):
        b.add(b.name("picture"), "picture", [box((0.03, 0.8, 0.6), (0, 0, 0), _picture_colour(b))], (W - 0.02, y, 1.7))
    for y in (2.3, 5.5, 9.0, 11.0, 12.8):
        b.add(b.name("picture"), "picture", [box((0.03, 0.7, 0.5), (0, 0, 0), _picture_colour(b))], (0.02, y, 2.3))
    for x in (4.0, 8.0, 12.0, 16.0):
        b.add(b.name("picture"), "picture", [box((0.6, 0.03, 0.4), (0, 0, 0), _picture_colour(b))], (x, 0.02, 2.65))


def _picture_colour(b: _Builder) -> tuple:
    return tuple(float(v) for v in b.rng.uniform(0.2, 0.9, 3)) + (1.0,)


def _sofa_parts() -> tuple:
    c = (0.25, 0.3, 0.45, 1)
    # local frame faces +x; the back is at -x
    return (box((0.8, 2.0, 0.42), (0, 0, 0.21), c), box((0.2, 2.0, 0.5), (-0.3, 0, 0.67), c),
            box((0.8, 0.18, 0.25), (0, 0.91, 0.545), c), box((0.8, 0.18, 0.25), (0, -0.91, 0.545), c))
