"""Guests in the simulated cafe: bodies that arrive at the door, follow the robot, sit down and leave.

This module is simulator side (it may read the world's truth). The robot sees guests only through its
cameras: each guest is one object of the world, category ``"guest"``, kind ``"guest"``, named
``guest_<n>`` (a counter per world), so the head segmentation labels its pixels
``("guest_3", "guest")`` through `RobotIO.label`, like any other object.

Bodies
    A guest is a static multi-part PyBullet body (no mass, no physics drift), built like the layout's
    furniture from boxes, cylinders and spheres (`meia.sim.layout.Part`): shoes, legs, hips, torso,
    arms, hands, neck, head and hair, in clothes colours that differ from guest to guest (chosen from
    the guest's number, so deterministic). Standing, a guest is about 1.6-1.8 m tall (the height
    varies a little per guest); seated, about 1.4 m. The local frame faces +x, like a chair's.
    A guest changes pose (standing -> seated) by being rebuilt under the same name: the name is
    stable, the segmentation id of the new body is new. Every placement goes through
    ``resetBasePositionAndOrientation`` or a new body, and bumps ``world.version``.

    Seated figures stay within the chair's footprint (0.42 m square) except the shins and shoes,
    which go under the table top (the knees stay below its underside), so the robot can still stand at
    the table and serve it.

Functions
    `arrive`, `follow`, `seat`, `leave` move a `GuestGroup`; `occupied` and `table_features` are truth
    for grading (``meia.eval``) and never for the robot.

Table features (`table_features`), from the layout geometry; distances are between the table top's
rectangle and the thing's floor-plane bounding box:

    ``window``  within `WINDOW_M` (2.9 m) of a window pane (the south row: table_1 ... table_4)
    ``bar``     within `BAR_M` (4.0 m) of the bar (the north row by the bar: table_9, table_10, table_11)
    ``door``    within `DOOR_M` (4.0 m) of the entrance door (table_1)
    ``quiet``   at least `QUIET_DOOR_M` (9.0 m) from the door and `QUIET_SERVICE_M` (5.0 m) from the bar
                and the service stations (coffee machine, kettle, milk station, bread cabinet, trash
                bin): the far east side (table_3, table_4, table_7, table_8, table_12)

In the default cafe each threshold is at least 0.2 m away from the nearest table on either side of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from meia.errors import BadInput
from meia.sim import layout as L

GUEST_CATEGORY = "guest"
GUEST_KIND = "guest"

GUEST_RADIUS = 0.25
"""Half-width of a standing guest on the floor plane (arms included): placements keep this clear of
everything else on the true occupancy grid."""

GUEST_SPACING = 0.55
"""Minimum distance between the centres of two standing guests."""

ROBOT_CLEARANCE = 0.7
"""Minimum distance from a standing guest's centre to the robot's centre (and to its start pose)."""

FOLLOW_NEAR_M, FOLLOW_FAR_M = 1.0, 2.5
"""A following group trails the end of the robot's path: its first row about 1.0 m behind, its last
at most about 2.5 m."""

SEAT_TOP_Z = 0.495
"""Height of a chair's seat (the layout's chair: seat board centred at 0.47 m, 5 cm thick)."""

WINDOW_M = 2.9
BAR_M = 4.0
DOOR_M = 4.0
QUIET_DOOR_M = 9.0
QUIET_SERVICE_M = 5.0
SERVICE_STATIONS = ("bar", "coffee_machine", "kettle", "milk_station", "bread_cabinet", "trash_bin")
FEATURES = ("window", "bar", "quiet", "door")

# clothes and looks, chosen by the guest's number
SHIRTS = ((0.8, 0.2, 0.2, 1), (0.2, 0.45, 0.8, 1), (0.25, 0.6, 0.3, 1), (0.95, 0.75, 0.2, 1), (0.55, 0.3, 0.65, 1),
          (0.95, 0.55, 0.35, 1), (0.2, 0.65, 0.7, 1), (0.9, 0.9, 0.9, 1), (0.3, 0.3, 0.35, 1), (0.85, 0.4, 0.6, 1))
TROUSERS = ((0.15, 0.2, 0.35, 1), (0.25, 0.25, 0.25, 1), (0.45, 0.35, 0.25, 1), (0.1, 0.1, 0.12, 1),
            (0.35, 0.4, 0.3, 1), (0.6, 0.55, 0.45, 1))
SKIN = ((0.96, 0.8, 0.69, 1), (0.87, 0.67, 0.52, 1), (0.72, 0.52, 0.38, 1), (0.55, 0.38, 0.26, 1), (0.4, 0.27, 0.18, 1))
HAIR = ((0.1, 0.07, 0.05, 1), (0.35, 0.22, 0.1, 1), (0.8, 0.65, 0.35, 1), (0.55, 0.55, 0.55, 1), (0.6, 0.25, 0.1, 1))
SHOES = (0.12, 0.1, 0.09, 1)
SCALES = (0.94, 1.0, 0.97, 1.03, 0.99)


@dataclass
class GuestGroup:
    """Guests who came in together. `wish`: ``"window"``, ``"quiet"``, ``"bar"`` or None; `table`: where they sit."""

    id: str
    guests: list[str]
    profiles: list[str]
    wish: str | None = None
    table: str | None = None
    chairs: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"id": self.id, "guests": list(self.guests), "profiles": list(self.profiles), "wish": self.wish,
                "table": self.table, "chairs": list(self.chairs)}


# ---------------------------------------------------------------- looks and parts
def guest_look(n: int) -> dict:
    """The colours and height scale of guest number `n` (deterministic)."""
    return {"shirt": SHIRTS[(n * 7 + 3) % len(SHIRTS)], "trousers": TROUSERS[(n * 5 + 1) % len(TROUSERS)],
            "skin": SKIN[(n * 3) % len(SKIN)], "hair": HAIR[(n * 2 + 1) % len(HAIR)], "scale": SCALES[n % len(SCALES)]}


MAX_PARTS = 16
"""PyBullet builds at most 16 shapes into one compound body (more crash the physics server)."""


def standing_parts(look: dict) -> tuple:
    """A standing figure (local frame faces +x), about 1.74 m tall times ``look["scale"]``."""
    s = float(look["scale"])
    sh, tr, sk, ha = look["shirt"], look["trousers"], look["skin"], look["hair"]

    def b(size, off, rgba):
        return L.box(tuple(v * s for v in size), tuple(v * s for v in off), rgba)

    def c(d, h, off, rgba):
        return L.cyl(d * s, h * s, tuple(v * s for v in off), rgba)

    parts = []
    for side in (-1, 1):
        parts.append(b((0.24, 0.1, 0.07), (0.04, side * 0.1, 0.035), SHOES))
        parts.append(c(0.13, 0.82, (0.0, side * 0.1, 0.48), tr))
        parts.append(c(0.08, 0.62, (0.0, side * 0.21, 1.2), sh))
        parts.append(L.sphere(0.09 * s, (0.0, side * 0.21 * s, 0.86 * s), sk))
    parts += [
        b((0.2, 0.34, 0.16), (0.0, 0.0, 0.93), tr),
        b((0.22, 0.34, 0.52), (0.0, 0.0, 1.26), sh),
        c(0.09, 0.06, (0.0, 0.0, 1.55), sk),
        L.sphere(0.21 * s, (0.0, 0.0, 1.64 * s), sk),
        b((0.13, 0.2, 0.07), (-0.04, 0.0, 1.71), ha),
    ]
    return tuple(parts)


def seated_parts(look: dict) -> tuple:
    """A seated figure on a layout chair (local frame = the chair's: faces +x, towards the table).

    Hips, torso, arms and head within the chair's 0.42 m square; thighs reach 0.31 m forward at
    0.50-0.63 m height, shins and shoes go under the table top. About 1.4 m tall.
    """
    s = float(look["scale"])
    sh, tr, sk, ha = look["shirt"], look["trousers"], look["skin"], look["hair"]
    z0 = SEAT_TOP_Z

    def up(size, off, rgba, shape="box"):  # the upper body scales from the seat up
        size = (size[0], size[1], size[2] * s)
        off = (off[0], off[1], z0 + (off[2] - z0) * s)
        if shape == "box":
            return L.box(size, off, rgba)
        if shape == "cylinder":
            return L.cyl(size[0], size[2], off, rgba)
        return L.sphere(size[0], off, rgba)

    parts = []
    for side in (-1, 1):
        y = side * 0.085
        parts.append(L.box((0.42, 0.13, 0.13), (0.1, y, 0.565), tr))  # thigh
        parts.append(L.cyl(0.11, 0.5, (0.27, y, 0.27), tr))  # shin
        parts.append(L.box((0.2, 0.09, 0.06), (0.33, y, 0.03), SHOES))
        parts.append(up((0.06, 0.06, 0.34), (-0.05, side * 0.18, 0.95), sh, "cylinder"))  # upper arm
        parts.append(L.box((0.24, 0.06, 0.06), (0.07, side * 0.18, 0.76), sh))  # forearm on the lap
        parts.append(L.box((0.08, 0.06, 0.05), (0.23, side * 0.18, 0.76), sk))  # hand
    parts += [
        up((0.2, 0.3, 0.5), (-0.07, 0.0, 0.89), sh),
        up((0.09, 0.09, 0.06), (-0.07, 0.0, 1.17), sk, "cylinder"),
        up((0.21, 0.21, 0.21), (-0.06, 0.0, 1.29), sk, "sphere"),
        up((0.13, 0.2, 0.07), (-0.1, 0.0, 1.36), ha),
    ]
    return tuple(parts)


# ---------------------------------------------------------------- bodies
def _next_number(world) -> int:
    n = getattr(world, "_guest_counter", 0) + 1
    world._guest_counter = n
    return n


def _next_group_id(world) -> str:
    n = getattr(world, "_guest_group_counter", 0) + 1
    world._guest_group_counter = n
    return f"group_{n}"


def guests(world) -> list[str]:
    """Names of every guest body in `world`, in creation order."""
    return [o.name for o in world.objects.values() if o.kind == GUEST_KIND]


def _rebuild(world, name: str, pose: str, xy, yaw: float, **extra):
    """(Re)create guest `name` in `pose` ("standing" / "seated") at floor point `xy` turned by `yaw`."""
    old = world.objects.get(name)
    attrs = dict(old.attrs) if old is not None else {}
    attrs.pop("parts", None)
    attrs.update(extra)
    attrs["pose"] = pose
    if old is not None:
        world.remove_object(name)
    look = guest_look(attrs["number"])
    parts = standing_parts(look) if pose == "standing" else seated_parts(look)
    assert len(parts) <= MAX_PARTS, len(parts)
    return world._create(name, GUEST_CATEGORY, parts, (float(xy[0]), float(xy[1]), 0.0), float(yaw), mass=0.0,
                         kind=GUEST_KIND, **attrs)


def _place(world, name: str, xy, yaw: float) -> None:
    obj = world.object(name)
    world.client.resetBasePositionAndOrientation(obj.body, [float(xy[0]), float(xy[1]), 0.0],
                                                 [0, 0, math.sin(yaw / 2), math.cos(yaw / 2)])
    world.version += 1


def _check_size(size) -> int:
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or not 1 <= size <= 6:
        raise BadInput(f"bad group size {size!r}: expected a whole number from 1 to 6")
    return int(size)


class _FreeSpace:
    """Where a standing guest may be put: the true occupancy (minus `skip`) grown by `GUEST_RADIUS`,
    minus discs around the robot and around guests already placed."""

    def __init__(self, world, skip=(), res: float = 0.05):
        from meia.common.gridpath import GridFrame, inflate  # noqa: PLC0415

        bounds = world.NAV_BOUNDS
        occ = world.occupancy(res, bounds=bounds, skip=skip)
        self.frame = GridFrame(bounds[0][0], bounds[1][0], res, occ.shape)
        self.blocked = inflate(occ, GUEST_RADIUS, res)
        rx, ry, _ = world.robot.pose
        self.keep_off = [(rx, ry, ROBOT_CLEARANCE), (L.START_POSE[0], L.START_POSE[1], ROBOT_CLEARANCE)]

    def free(self, x: float, y: float) -> bool:
        r, c = self.frame.to_cell(x, y)
        if not self.frame.inside(r, c) or self.blocked[r, c]:
            return False
        if not (0.0 < x < L.ROOM[0] and 0.0 < y < L.ROOM[1]):
            return False
        return all(math.hypot(x - a, y - b) >= d for a, b, d in self.keep_off)

    def take(self, x: float, y: float) -> None:
        self.keep_off.append((x, y, GUEST_SPACING))

    def nearest_free(self, x: float, y: float, max_m: float = 1.5):
        """The free point nearest to (x, y) on a 5 cm lattice around it, or None within `max_m`."""
        res = self.frame.resolution
        k = int(max_m / res)
        offs = sorted(((i, j) for i in range(-k, k + 1) for j in range(-k, k + 1) if i * i + j * j <= k * k),
                      key=lambda ij: (ij[0] ** 2 + ij[1] ** 2, ij))
        for i, j in offs:
            px, py = x + i * res, y + j * res
            if self.free(px, py):
                return (px, py)
        return None


DOOR_INSIDE = ((L.DOOR_X[0] + L.DOOR_X[1]) / 2, 0.45)
"""The floor point just inside the entrance where arriving guests gather around."""


def arrive(world, size: int, profiles, wish: str | None = None, group_id: str | None = None) -> GuestGroup:
    """A group of `size` guests standing just inside the door, facing into the room, clear of the robot.

    `profiles`: one profile id per guest (a list of `size` strings; a single string is used for all).
    Spots are taken greedily nearest to `DOOR_INSIDE` on a 10 cm lattice, each free of furniture by
    `GUEST_RADIUS`, `GUEST_SPACING` from the others and `ROBOT_CLEARANCE` from the robot and its start.
    """
    size = _check_size(size)
    profiles = [profiles] * size if isinstance(profiles, str) else list(profiles)
    if len(profiles) != size or not all(isinstance(p, str) and p for p in profiles):
        raise BadInput(f"arrive: expected {size} profile ids (one per guest), got {profiles!r}")
    if wish is not None and wish not in ("window", "quiet", "bar"):
        raise BadInput(f"bad seating wish {wish!r}: use window, quiet, bar or none")
    space = _FreeSpace(world)
    dx, dy = DOOR_INSIDE
    lattice = sorted(((dx + 0.1 * i, dy + 0.1 * j) for i in range(-25, 26) for j in range(0, 30)),
                     key=lambda p: (round(math.hypot(p[0] - dx, p[1] - dy), 6), p))
    spots = []
    for x, y in lattice:
        if space.free(x, y):
            spots.append((x, y))
            space.take(x, y)
            if len(spots) == size:
                break
    if len(spots) < size:
        raise BadInput(f"no room for {size} guests at the door")
    group = GuestGroup(group_id or _next_group_id(world), [], profiles, wish, None)
    for (x, y), profile in zip(spots, profiles):
        n = _next_number(world)
        name = f"guest_{n}"
        _rebuild(world, name, "standing", (x, y), math.pi / 2, number=n, group=group.id, profile=profile,
                 chair=None, seated_at=None)
        group.guests.append(name)
    return group


def _point_behind(path: list, s: float):
    """The point `s` metres back along `path` from its end, and the walking direction there."""
    pts = [tuple(map(float, p[:2])) for p in path]
    for k in range(len(pts) - 1, 0, -1):
        (ax, ay), (bx, by) = pts[k - 1], pts[k]
        seg = math.hypot(bx - ax, by - ay)
        if seg < 1e-9:
            continue
        heading = math.atan2(by - ay, bx - ax)
        if s <= seg:
            t = s / seg
            return (bx - t * (bx - ax), by - t * (by - ay)), heading
        s -= seg
    # past the start: keep going back along the first segment's direction
    if len(pts) >= 2:
        for k in range(1, len(pts)):
            (ax, ay), (bx, by) = pts[0], pts[k]
            if math.hypot(bx - ax, by - ay) > 1e-9:
                h = math.atan2(by - ay, bx - ax)
                return (ax - s * math.cos(h), ay - s * math.sin(h)), h
    return pts[-1], math.pi / 2


def follow(world, group: GuestGroup, path_xy) -> list[tuple[str, float, float]]:
    """Put the standing `group` behind the robot along `path_xy` (the robot's path, ending where it is).

    Guests walk in rows of two: row ``j`` stands ``1.0 + 0.6 j`` m back along the path (so the last of
    six is 2.2 m back), pairs 0.3 m either side of it, each facing the way the robot went. A spot that
    is not free on the true occupancy grid (furniture grown by `GUEST_RADIUS`, the robot, the guests
    already placed) moves to the nearest free point within 1.5 m; a guest with no free point nearby
    stays where it was. Returns ``[(name, x, y)]``.
    """
    path = [tuple(p) for p in path_xy]
    if not path or not all(len(p) >= 2 and all(math.isfinite(float(v)) for v in p[:2]) for p in path):
        raise BadInput(f"follow: the path must be a non-empty list of (x, y), got {path_xy!r}")
    names = [n for n in group.guests if n in world.objects]
    if any(world.objects[n].attrs.get("pose") != "standing" for n in names):
        raise BadInput(f"follow: {group.id} is seated; only a standing group follows")
    space = _FreeSpace(world, skip=names)
    out = []
    n = len(names)
    for k, name in enumerate(names):
        row, col = divmod(k, 2)
        alone = col == 0 and k == n - 1
        s = min(FOLLOW_NEAR_M + 0.6 * row, FOLLOW_FAR_M)
        (px, py), h = _point_behind(path, s)
        lateral = 0.0 if alone else (0.3 if col == 0 else -0.3)
        x, y = px - lateral * math.sin(h), py + lateral * math.cos(h)
        spot = (x, y) if space.free(x, y) else space.nearest_free(x, y)
        if spot is None:
            cur = world.position(name)
            spot = (float(cur[0]), float(cur[1]))
        space.take(*spot)
        _place(world, name, spot, h)
        out.append((name, float(spot[0]), float(spot[1])))
    return out


def free_chairs(world, table: str, ignore=()) -> list[str]:
    """Chairs of `table` that no guest sits on (guests in `ignore` not counted), in seat order."""
    world.check_table(table)
    taken = {world.objects[g].attrs.get("chair") for g in guests(world) if g not in set(ignore)}
    chairs = [c for c in world.chairs_of(table) if c not in taken]
    return sorted(chairs, key=lambda c: world.objects[c].attrs.get("seat", 0))


def seat(world, group: GuestGroup, table: str) -> list[str]:
    """Seat each guest of `group` on a free chair of `table`, facing the table; returns the chairs used.

    A guest sits on the chair where the chair stands now (its current pose). `BadInput` when the table
    has fewer free chairs than the group has guests, or the group has already left.
    """
    world.check_table(table)
    names = [n for n in group.guests if n in world.objects]
    if not names:
        raise BadInput(f"seat: {group.id} has no guests in the cafe")
    chairs = free_chairs(world, table, ignore=names)
    if len(chairs) < len(names):
        raise BadInput(f"{table} has {len(chairs)} free chairs for a group of {len(names)}")
    used = []
    for name, chair in zip(names, chairs):
        p = world.position(chair)
        _rebuild(world, name, "seated", (p[0], p[1]), world.yaw(chair), chair=chair, seated_at=table)
        used.append(chair)
    group.table = table
    group.chairs = used
    return used


def seated_group(world, table: str, size: int, profiles, group_id: str | None = None) -> GuestGroup:
    """A group that is already sitting at `table` (guests who came before the round): bodies made seated."""
    size = _check_size(size)
    profiles = [profiles] * size if isinstance(profiles, str) else list(profiles)
    chairs = free_chairs(world, table)
    if len(chairs) < size:
        raise BadInput(f"{table} has {len(chairs)} free chairs for a group of {size}")
    group = GuestGroup(group_id or _next_group_id(world), [], profiles, None, table, chairs[:size])
    for chair, profile in zip(chairs, profiles):
        n = _next_number(world)
        p = world.position(chair)
        name = f"guest_{n}"
        _rebuild(world, name, "seated", (p[0], p[1]), world.yaw(chair), number=n, group=group.id, profile=profile,
                 chair=chair, seated_at=table)
        group.guests.append(name)
    return group


def leave(world, group: GuestGroup) -> None:
    """The guests of `group` leave the cafe: their bodies are removed."""
    for name in group.guests:
        if name in world.objects and world.objects[name].kind == GUEST_KIND:
            world.remove_object(name)


def remove_all(world) -> int:
    """Remove every guest from `world`; returns how many there were."""
    names = guests(world)
    for name in names:
        world.remove_object(name)
    return len(names)


def occupied(world) -> dict[str, list[str]]:
    """Truth: every table -> the guests seated at it (an empty list for a free table). For grading only."""
    out = {t: [] for t in world.tables}
    for g in guests(world):
        t = world.objects[g].attrs.get("seated_at")
        if t is not None:
            out[t].append(g)
    return out


def _rect_gap(a, b) -> float:
    """Floor-plane distance between two axis-aligned rectangles ``(x0, y0, x1, y1)`` (0 if they overlap)."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return math.hypot(dx, dy)


def _rect_of(world, name: str):
    lo, hi = world.aabb(name)
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def _spec_rect(spec) -> tuple:
    """Floor-plane bounding rectangle of a layout `ObjectSpec` (its parts at its pose)."""
    x, y, _ = spec.position
    c, s_ = math.cos(spec.yaw), math.sin(spec.yaw)
    xs, ys = [], []
    for _shape, (w, d, _h), (ox, oy, _oz), _ in spec.parts:
        for u in (ox - w / 2, ox + w / 2):
            for v in (oy - d / 2, oy + d / 2):
                xs.append(x + c * u - s_ * v)
                ys.append(y + s_ * u + c * v)
    return (min(xs), min(ys), max(xs), max(ys))


def _features(tables: dict, rects: dict) -> dict[str, set[str]]:
    windows = [r for n, r in rects.items() if n.startswith("window_")]
    door, bar = rects["door"], rects["bar"]
    service = [rects[n] for n in SERVICE_STATIONS if n in rects]
    out = {}
    for name, t in tables.items():
        (cx, cy), (w, d) = t.center, t.size
        top = (cx - w / 2, cy - d / 2, cx + w / 2, cy + d / 2)
        tags = set()
        if windows and min(_rect_gap(top, r) for r in windows) <= WINDOW_M:
            tags.add("window")
        if _rect_gap(top, bar) <= BAR_M:
            tags.add("bar")
        if _rect_gap(top, door) <= DOOR_M:
            tags.add("door")
        if _rect_gap(top, door) >= QUIET_DOOR_M and all(_rect_gap(top, r) >= QUIET_SERVICE_M for r in service):
            tags.add("quiet")
        out[name] = tags
    return out


_LAYOUT_FEATURES: dict | None = None


def table_features(world=None) -> dict[str, set[str]]:
    """Truth: table -> its tags among ``window``, ``bar``, ``quiet``, ``door`` (thresholds in the module doc).

    From `world`'s bodies, or (no world) from the default layout's geometry, which gives the same tags.
    """
    global _LAYOUT_FEATURES
    if world is None:
        if _LAYOUT_FEATURES is None:
            specs, tables = L.build_layout(0)
            rects = {s.name: _spec_rect(s) for s in specs
                     if s.name.startswith("window_") or s.name in ("door",) + SERVICE_STATIONS}
            _LAYOUT_FEATURES = _features({t.name: t for t in tables}, rects)
        return {k: set(v) for k, v in _LAYOUT_FEATURES.items()}
    names = [n for n, o in world.objects.items() if o.category == "structure" and n.startswith("window_")]
    rects = {n: _rect_of(world, n) for n in names + ["door"] + [n for n in SERVICE_STATIONS if n in world.objects]}
    return _features(world.tables, rects)


def suitable_tables(world, size: int, wish: str | None, taken=None) -> list[str]:
    """Truth: free tables with at least `size` seats and the `wish` tag (any tag for no wish).

    `taken`: table -> number of guests seated there (default: the world's `occupied`); a table with
    anyone at it is not free.
    """
    if taken is None:
        taken = {t: len(v) for t, v in occupied(world).items()}
    feats = table_features(world)
    return [t for t, spec in world.tables.items()
            if not taken.get(t) and spec.seats >= size and (wish is None or wish in feats[t])]


def positions(world) -> list[tuple[str, float, float]]:
    """Truth: ``[(name, x, y)]`` of every guest (for reports and grading)."""
    out = []
    for g in guests(world):
        p = world.position(g)
        out.append((g, float(p[0]), float(p[1])))
    return out


__all__ = ["BAR_M", "DOOR_M", "FEATURES", "GUEST_CATEGORY", "GUEST_KIND", "GUEST_RADIUS", "GuestGroup",
           "QUIET_DOOR_M", "QUIET_SERVICE_M", "WINDOW_M", "arrive", "follow", "free_chairs", "guest_look", "guests",
           "leave", "occupied", "positions", "remove_all", "seat", "seated_group", "seated_parts", "standing_parts",
           "suitable_tables", "table_features"]
