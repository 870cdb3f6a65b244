"""EQA scenes: the default cafe plus objects from the addable catalogue, standing on table tops.

A scene is a dict in the format of DESIGN section 6::

    {"id": "scene_000", "seed": 0,
     "objects": [{"name": "teapot_1", "category": "teapot", "table": "table_4",
                  "position": [16.61, 2.95, 0.75], "yaw": 0.0}]}

`build_scene` builds it: from its ``objects`` list whenever the scene gives one (so that any file in
the DESIGN format can be run), and from `generate_objects` (its ``seed``) otherwise. ``position`` is
the world position of the object's base (its bottom centre) on the table top; ``yaw`` is optional.

The base cafe is always ``CafeWorld(WORLD_SEED)`` (the default cafe); a scene's seed only chooses what is
added and where. The generator places each object on a table top (its whole footprint inside the top, 3 cm
from the edge), clear of the table's own setting (plates, cups, cutlery, napkins, the decoration) and of
the other added objects by 1.5 cm, on one of 1 cm raster cells; it rests flat there, which
`settle_drift` verifies in physics.

Categories the base cafe already holds (`BASE_OVERLAP`: book on the shelves; candle, salt_shaker,
sugar_bowl and vase on the tables) are never added by the generator, so that every added object is the one
object of its category in the scene and "the teapot" names it. A scene file may still add them; the
dataset checks (`meia.eqa.dataset`) then refuse any question that names them.

This module is simulator side: it reads the layout's truth (where the base items stand) and, in
`object_views`, the robot's reachable floor from the simulator's own occupancy grid.
"""

from __future__ import annotations

import math
import random
import re
from functools import lru_cache

import numpy as np

from meia.errors import BadInput
from meia.sim import layout as L
from meia.sim.catalogue import ADDABLE, categories_for_surface, get_addable

WORLD_SEED = 0
"""Seed of the base cafe every scene is built on (the default cafe)."""

EDGE_MARGIN = 0.03
"""An added object's footprint keeps this far (m) inside the table top's edge."""

CLEARANCE = 0.015
"""Gap (m) the generator keeps between an added object and anything else on the table."""

RES = 0.01
"""Raster cell (m) of the table-top free-space maps."""

PAIR_TABLES = 4
"""Tables that get two added objects in a generated scene."""

SINGLE_TABLES = 2
"""Tables that get one added object in a generated scene."""

_NAME_RE = re.compile(r"^(?P<base>[a-z][a-z_]*?)(?:_(?P<k>\d+))?$")


def name_prefix(name: str) -> str:
    """``"vase_3"`` -> ``"vase"``, ``"coffee_machine"`` -> ``"coffee_machine"`` (the thing a name is of)."""
    m = _NAME_RE.match(name)
    return m.group("base") if m else name


@lru_cache(maxsize=1)
def _base_layout():
    specs, tables = L.build_layout(WORLD_SEED)
    return tuple(specs), {t.name: t for t in tables}


@lru_cache(maxsize=1)
def base_things() -> frozenset:
    """What the base cafe holds, by the name of the thing (``knife``, ``vase``, ``ac_unit``, ``towel`` ...)."""
    specs, _ = _base_layout()
    return frozenset({name_prefix(s.name) for s in specs} | {"towel", "mop"})


BASE_OVERLAP = tuple(sorted(c for c in ADDABLE if c in base_things()))
"""Addable categories the base cafe already holds (book, candle, salt_shaker, sugar_bowl, vase)."""


def base_objects_of(category: str) -> list[dict]:
    """The base cafe's objects that are things of `category` (``vase`` -> the vases on the tables)."""
    specs, _ = _base_layout()
    return [{"name": s.name, "table": s.table, "position": list(s.position)} for s in specs if name_prefix(s.name) == category]


def tables() -> dict:
    """The base cafe's tables (`TableSpec` by name)."""
    return dict(_base_layout()[1])


def addable_on_tables() -> list[str]:
    """The categories a generated scene may add: allowed on tables and not already in the base cafe."""
    return [c for c in categories_for_surface("table") if c not in BASE_OVERLAP]


# ---------------------------------------------------------------- table-top free space
def _footprint(X, Y, shape, w, d, x, y, yaw, pad=0.0) -> np.ndarray:
    dx, dy = X - x, Y - y
    if shape == "box":
        c, s = math.cos(yaw), math.sin(yaw)
        u, v = c * dx + s * dy, -s * dx + c * dy
        return (np.abs(u) <= w / 2 + pad) & (np.abs(v) <= d / 2 + pad)
    return dx * dx + dy * dy <= (min(w, d) / 2 + pad) ** 2


@lru_cache(maxsize=64)
def _top_raster(table_name: str, pad: float):
    """Cell centres of a table top, the cells inside its edge margin, and the cells its own setting covers."""
    specs, tabs = _base_layout()
    table = tabs[table_name]
    w, d = table.size
    x0, y0 = table.center[0] - w / 2, table.center[1] - d / 2
    shape = (int(round(d / RES)), int(round(w / RES)))
    X, Y = np.meshgrid(x0 + (np.arange(shape[1]) + 0.5) * RES, y0 + (np.arange(shape[0]) + 0.5) * RES)
    inside = (np.abs(X - table.center[0]) <= w / 2 - EDGE_MARGIN) & (np.abs(Y - table.center[1]) <= d / 2 - EDGE_MARGIN)
    taken = np.zeros(shape, dtype=bool)
    for s in specs:
        if s.table == table_name and s.category != "chair" and s.position[2] >= table.height - 0.01:
            for shp, (pw, pd, _h), (ox, oy, _oz), _ in s.parts:
                c, sn = math.cos(s.yaw), math.sin(s.yaw)
                px, py = s.position[0] + c * ox - sn * oy, s.position[1] + sn * ox + c * oy
                taken |= _footprint(X, Y, shp, pw, pd, px, py, s.yaw, pad)
    for arr in (X, Y, inside, taken):
        arr.setflags(write=False)
    return x0, y0, X, Y, inside, taken


class TableTop:
    """Free-space raster of one table top: base items marked, added objects marked as they are placed."""

    def __init__(self, table, pad: float = CLEARANCE):
        self.table = table
        self.x0, self.y0, self.X, self.Y, self.inside, base = _top_raster(table.name, pad)
        self.shape = self.X.shape
        self.taken = base.copy()

    def footprint(self, shape: str, w: float, d: float, x: float, y: float, yaw: float, pad: float = 0.0):
        """The cells under a footprint (a turned rectangle, or a disc) grown by `pad`: (row slice, col slice, mask)."""
        reach = math.hypot(w, d) / 2 + pad + RES
        c0, c1 = max(int((x - reach - self.x0) / RES), 0), min(int((x + reach - self.x0) / RES) + 1, self.shape[1])
        r0, r1 = max(int((y - reach - self.y0) / RES), 0), min(int((y + reach - self.y0) / RES) + 1, self.shape[0])
        rs, cs = slice(r0, max(r0, r1)), slice(c0, max(c0, c1))
        cells = _footprint(self.X[rs, cs], self.Y[rs, cs], shape, w, d, x, y, yaw, pad)
        if cells.size and not cells.any():  # thinner than a cell between cell centres: the cell under its centre
            r, c = int((y - self.y0) / RES) - r0, int((x - self.x0) / RES) - c0
            if 0 <= r < cells.shape[0] and 0 <= c < cells.shape[1]:
                cells[r, c] = True
        return rs, cs, cells

    def fits(self, category: str, x: float, y: float, yaw: float) -> tuple[bool, str]:
        """Whether an object of `category` with its base centre at (x, y), turned by `yaw`, fits here (and why not)."""
        a = ADDABLE[category]
        if not self._within(a, x, y, yaw):
            return False, f"it overhangs the edge of {self.table.name} (keep {EDGE_MARGIN * 100:.0f} cm inside)"
        rs, cs, cells = self.footprint(a.shape, a.size[0], a.size[1], x, y, yaw)
        if not cells.any():
            return False, "its footprint misses the table"
        if np.any(cells & self.taken[rs, cs]):
            return False, f"it overlaps something already on {self.table.name}"
        return True, ""

    def _within(self, a, x, y, yaw) -> bool:
        w, d = self.table.size
        if a.shape == "box":
            c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
            hx, hy = (c * a.size[0] + s * a.size[1]) / 2, (s * a.size[0] + c * a.size[1]) / 2
        else:
            hx = hy = min(a.size[0], a.size[1]) / 2
        cx, cy = self.table.center
        return abs(x - cx) + hx <= w / 2 - EDGE_MARGIN + 1e-9 and abs(y - cy) + hy <= d / 2 - EDGE_MARGIN + 1e-9

    def take(self, category: str, x: float, y: float, yaw: float, pad: float = CLEARANCE) -> None:
        a = ADDABLE[category]
        rs, cs, cells = self.footprint(a.shape, a.size[0], a.size[1], x, y, yaw, pad)
        self.taken[rs, cs] |= cells

    def place(self, category: str, rng: random.Random, tries: int = 400):
        """A free spot (x, y, yaw) for `category` on this top, or None; cells already taken stay free of it."""
        a = ADDABLE[category]
        free = np.flatnonzero(self.inside & ~self.taken)
        if not len(free):
            return None
        for _ in range(tries):
            yaw = 0.0 if a.shape != "box" else round(rng.choice((0.0, math.pi / 2)) + rng.uniform(-0.35, 0.35), 3)
            r, c = divmod(int(free[rng.randrange(len(free))]), self.shape[1])
            x = round(float(self.X[r, c]) + rng.uniform(-RES / 2, RES / 2), 3)
            y = round(float(self.Y[r, c]) + rng.uniform(-RES / 2, RES / 2), 3)
            ok, _ = self.fits(category, x, y, yaw)
            if ok:
                return x, y, yaw
        return None


# ---------------------------------------------------------------- generation and validation
def generate_objects(seed: int) -> list[dict]:
    """The added objects of the scene with `seed`: `PAIR_TABLES` tables with two, `SINGLE_TABLES` with one.

    Deterministic (Python's `random.Random(seed)`, which is stable across Python versions): six distinct tables,
    distinct categories (`addable_on_tables`, at most one object a category), each placed at a free spot.
    """
    seed = L.check_seed(seed)
    rng = random.Random(seed)
    names = sorted(tables(), key=lambda n: int(n.split("_")[1]))
    chosen = rng.sample(names, PAIR_TABLES + SINGLE_TABLES)
    pool = addable_on_tables()
    rng.shuffle(pool)
    out = []
    for k, tname in enumerate(chosen):
        top = TableTop(tables()[tname])
        for _ in range(2 if k < PAIR_TABLES else 1):
            for cat in list(pool):
                spot = top.place(cat, rng, tries=60)
                if spot is None:
                    continue
                x, y, yaw = spot
                top.take(cat, x, y, yaw)
                pool.remove(cat)
                out.append({"name": f"{cat}_1", "category": cat, "table": tname,
                            "position": [x, y, round(top.table.height, 3)], "yaw": yaw})
                break
            else:  # pragma: no cover - the catalogue always has something small enough
                raise RuntimeError(f"scene seed {seed}: nothing fits on {tname}")
    return out


def _num(v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise BadInput(f"{what}: expected a finite number, got {v!r}")
    return float(v)


def validate_scene(scene) -> dict:
    """A scene dict checked and normalised (``objects`` filled from the seed when absent).

    Raises:
        BadInput: the scene is not an object, its id or seed is bad, or an object has an unknown category, a
            table that does not exist, a position off that table's top, a footprint overlapping the table's
            setting or another added object, or a name the cafe already uses.
    """
    if isinstance(scene, (int, np.integer)) and not isinstance(scene, bool):
        scene = {"id": f"seed_{int(scene)}", "seed": int(scene)}
    if not isinstance(scene, dict):
        raise BadInput(f"a scene must be an object with id, seed and objects, got {type(scene).__name__}")
    sid = scene.get("id")
    if not isinstance(sid, str) or not sid:
        raise BadInput(f"scene id must be a non-empty string, got {sid!r}")
    seed = scene.get("seed")
    if seed is not None:
        try:
            seed = L.check_seed(seed)
        except BadInput as exc:
            raise BadInput(f"scene {sid}: {exc}") from None
    objects = scene.get("objects")
    if objects is None:
        if seed is None:
            raise BadInput(f"scene {sid} has neither objects nor a seed to generate them from")
        objects = generate_objects(seed)
    if not isinstance(objects, list):
        raise BadInput(f"scene {sid}: objects must be a list, got {type(objects).__name__}")
    specs, _ = _base_layout()
    base_names = {s.name for s in specs} | {"towel", "mop"}
    tops: dict[str, TableTop] = {}
    seen: set[str] = set()
    out = []
    for k, o in enumerate(objects):
        where = f"scene {sid}, object {k}"
        if not isinstance(o, dict):
            raise BadInput(f"{where}: expected an object with name, category, table, position")
        missing = [f for f in ("name", "category", "table", "position") if f not in o]
        if missing:
            raise BadInput(f"{where}: missing {', '.join(missing)}")
        name = o["name"]
        if not isinstance(name, str) or not re.fullmatch(r"[a-z][a-z0-9_]*", name):
            raise BadInput(f"{where}: bad name {name!r} (lowercase letters, digits and _)")
        if name in seen or name in base_names:
            raise BadInput(f"{where}: the name {name!r} is already taken in the cafe")
        seen.add(name)
        try:
            a = get_addable(o["category"])
        except BadInput as exc:
            raise BadInput(f"{where} ({name}): {exc}") from None
        if "table" not in a.surfaces:
            raise BadInput(f"{where} ({name}): a {a.category} does not stand on a table (it goes on: {', '.join(a.surfaces)})")
        tname = o["table"]
        if tname not in tables():
            raise BadInput(f"{where} ({name}): no table {tname!r} in the cafe; tables are table_1 ... table_{len(tables())}")
        pos = o["position"]
        if not isinstance(pos, (list, tuple)) or len(pos) != 3:
            raise BadInput(f"{where} ({name}): position must be [x, y, z], got {pos!r}")
        x, y, z = (_num(v, f"{where} ({name}) position") for v in pos)
        yaw = _num(o.get("yaw", 0.0), f"{where} ({name}) yaw")
        t = tables()[tname]
        if abs(z - t.height) > 0.01:
            raise BadInput(f"{where} ({name}): z = {z:.3f} is not on the top of {tname} (z = {t.height:.2f})")
        top = tops.setdefault(tname, TableTop(t, pad=0.0))
        ok, why = top.fits(a.category, x, y, yaw)
        if not ok:
            raise BadInput(f"{where} ({name}) at ({x:.3f}, {y:.3f}): {why}")
        top.take(a.category, x, y, yaw, pad=0.0)
        out.append({"name": name, "category": a.category, "table": tname, "position": [x, y, z], "yaw": yaw})
    return {**scene, "id": sid, "seed": seed, "objects": out}


def build_scene(scene, world=None, settle: bool = False):
    """The `CafeWorld` of `scene` (a scene dict, or an int seed): the default cafe plus the scene's objects.

    `world`: add to this world instead of building a new one (it must be the default cafe without added
    objects, see `clear_scene`). `settle`: check in physics that every added object rests where it was put
    (`settle_drift`); a drift over 1 cm is a `BadInput`.
    """
    from meia.sim.world import CafeWorld  # noqa: PLC0415

    sc = validate_scene(scene)
    own = world is None
    world = CafeWorld(WORLD_SEED) if own else world
    try:
        for o in sc["objects"]:
            world.add_object(o["category"], o["position"], o.get("yaw", 0.0), name=o["name"])
        world.scene = sc
        if settle:
            drift = settle_drift(world, [o["name"] for o in sc["objects"]])
            bad = {n: d for n, d in drift.items() if d > 0.01}
            if bad:
                raise BadInput(f"scene {sc['id']}: objects do not rest where placed: " +
                               ", ".join(f"{n} moved {d * 100:.1f} cm" for n, d in bad.items()))
    except BaseException:
        if own:
            world.close()
        raise
    return world


def clear_scene(world) -> None:
    """Remove a scene's added objects from `world` (which then holds the default cafe again)."""
    for name in [n for n, o in world.objects.items() if o.attrs.get("added")]:
        world.remove_object(name)
    world.scene = None


def settle_drift(world, names, steps: int = 240, mass: float = 0.3) -> dict[str, float]:
    """Let the objects `names` fall under gravity for `steps` physics steps (1 s); return how far each moved (m).

    The objects are given mass, stepped together, then put back exactly where they were and made static
    again, so the world is unchanged.
    """
    c = world.client
    start = {}
    for n in names:
        body = world.object(n).body
        start[n] = c.getBasePositionAndOrientation(body)
        c.changeDynamics(body, -1, mass=mass)
        c.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0])
    for _ in range(steps):
        c.stepSimulation()
    drift = {}
    for n in names:
        body = world.object(n).body
        p = np.array(c.getBasePositionAndOrientation(body)[0])
        drift[n] = float(np.linalg.norm(p - np.array(start[n][0])))
        c.resetBasePositionAndOrientation(body, *start[n])
        c.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0])
        c.changeDynamics(body, -1, mass=0.0)
    return drift


# ---------------------------------------------------------------- visibility from where the robot can stand
class StandingFloor:
    """Where the robot can stand in the default cafe: free cells of the simulator's inflated occupancy grid
    connected to the start pose (computed once; added table-top objects never change the floor)."""

    def __init__(self, world):
        from collections import deque  # noqa: PLC0415

        blocked, frame = world.nav_grid()
        self.frame = frame
        reach = np.zeros_like(blocked)
        r0, c0 = frame.to_cell(L.START_POSE[0], L.START_POSE[1])
        q = deque([(r0, c0)])
        reach[r0, c0] = True
        h, w = blocked.shape
        while q:
            r, c = q.popleft()
            for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                rr, cc = r + dr, c + dc
                if 0 <= rr < h and 0 <= cc < w and not reach[rr, cc] and not blocked[rr, cc]:
                    reach[rr, cc] = True
                    q.append((rr, cc))
        self.reach = reach

    def ok(self, x: float, y: float) -> bool:
        r, c = self.frame.to_cell(x, y)
        return bool(self.frame.inside(r, c) and self.reach[r, c])


def object_views(world, names, floor: StandingFloor | None = None, min_pixels: int = 20, max_tries: int = 8,
                 width: int = 320, height: int = 240) -> dict[str, dict]:
    """For each object, a reachable pose from which the head camera's segmentation shows it.

    Stand spots are tried nearest first on rings 0.5-1.5 m round the object (16 headings a ring, at most
    `max_tries` renders an object); the base faces the object and the neck pitches to aim the head camera at
    it. Each record: ``pixels`` (the object's segmentation pixels in a `width` x `height` head image, the most
    found), ``pose`` [x, y, yaw] and ``neck_pitch`` of that view, ``visible`` (pixels >= `min_pixels`). The
    robot is put back where it was.
    """
    robot = world.robot
    floor = floor or StandingFloor(world)
    pose0, joints0 = robot.pose, robot.joint_positions()
    out = {}
    try:
        for name in names:
            obj = world.object(name)
            lo, hi = world.aabb(name)
            target = (lo + hi) / 2
            spots = []
            for radius in np.arange(0.5, 1.51, 0.1):
                for k in range(16):
                    ang = 2 * math.pi * k / 16
                    x, y = target[0] + radius * math.cos(ang), target[1] + radius * math.sin(ang)
                    if floor.ok(x, y):
                        spots.append((round(float(radius), 2), k, x, y))
            best = {"pixels": 0, "pose": None, "neck_pitch": None, "visible": False}
            used_headings: set[int] = set()
            tries = 0
            for radius, k, x, y in spots:
                if tries >= max_tries:
                    break
                if k in used_headings:  # spread the tries round the object
                    continue
                used_headings.add(k)
                tries += 1
                yaw = math.atan2(target[1] - y, target[0] - x)
                robot.set_base_pose(x, y, yaw)
                robot.set_joint_positions({"neck_yaw": 0.0, "neck_pitch": 0.25})
                eye, _ = robot.camera_pose_world("head")
                pitch = math.atan2(eye[2] - target[2], math.hypot(target[0] - eye[0], target[1] - eye[1]))
                pitch = robot.set_joint_positions({"neck_pitch": pitch})["neck_pitch"]
                obs = robot.observe("head", width, height)
                px = int(np.count_nonzero(obs.segmentation == obj.id))
                if px > best["pixels"]:
                    best = {"pixels": px, "pose": [round(float(x), 3), round(float(y), 3), round(float(yaw), 3)],
                            "neck_pitch": round(float(pitch), 3), "visible": px >= min_pixels}
                if best["visible"]:
                    break
            out[name] = best
    finally:
        robot.set_base_pose(*pose0)
        robot.set_joint_positions(joints0)
    return out
