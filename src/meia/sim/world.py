"""`CafeWorld`: the PyBullet cafe with its objects, devices, anomalies and robot.

Example:
    >>> from meia.sim import CafeWorld
    >>> world = CafeWorld(seed=0)
    >>> obs = world.robot.observe("head")
    >>> world.describe_id(int(obs.segmentation[120, 160]))  # doctest: +SKIP
    ('table_1', 'table')
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field

import numpy as np

from meia.domain import AC_SETUP_KEYS, MESS_SETUP_KEYS, ON_OFF, OPEN_CLOSED, SETUP_KEYS, TEMP_MAX, TEMP_MIN
from meia.errors import BadInput
from meia.sim import layout as L
from meia.sim.client import BulletClient
from meia.sim.devices import Devices
from meia.sim.ginger import Robot
from meia.sim.types import NO_OBJECT

COVERAGE_TO_CLEAN = 0.9
"""A mess is gone once the cleaning tool's strokes have passed over this share of its area."""


@dataclass
class WorldObject:
    """A named object in the world. ``id`` is what segmentation images carry."""

    id: int
    name: str
    category: str
    body: int
    kind: str
    table: str | None = None
    attrs: dict = field(default_factory=dict)


class CafeWorld:
    """The simulated cafe (PyBullet, DIRECT mode), deterministic from `seed`.

    Attributes:
        objects: name -> `WorldObject`, in creation order.
        tables: the `TableSpec` of each table.
        devices: lights, curtains, AC and dispensers (`Devices`).
        robot: the Ginger-like `Robot`.
    """

    def __init__(self, seed: int = 0):
        self.seed = L.check_seed(seed)
        self.client = BulletClient()
        self.objects: dict[str, WorldObject] = {}
        self._by_id: list[WorldObject | None] = []
        self._body_lut = np.full(1, NO_OBJECT, dtype=np.int32)
        self.frames = 0
        self.version = 0  # bumped whenever objects appear, vanish or are moved by the simulator
        self.held: str | None = None
        self._robot_io = None
        self.faults = None  # `meia.sim.faults.WorldFaults` when a run injects faults (off by default)
        specs, tables = L.build_layout(self.seed)
        self.tables = {t.name: t for t in tables}
        for s in specs:
            self._create(s.name, s.category, s.parts, s.position, s.yaw, mass=0.0, kind=s.kind, table=s.table, **s.attrs)
        self.devices = Devices(self)
        self._spawn_tools()
        self.robot = Robot(self, L.START_POSE)
        self.devices.set_lights("on")
        self.devices.set_ac(power="on", temperature=24, mode="cool")
        self.initial_ac = self.devices.ac.as_dict()

    # ------------------------------------------------------------------ objects
    def _create(self, name, category, parts, position, yaw=0.0, mass=0.0, kind="static", table=None, **attrs) -> WorldObject:
        if name in self.objects:
            raise BadInput(f"an object named {name!r} already exists")
        c = self.client
        col = c.collision_shape(tuple(parts))
        vis = c.visual_shape(tuple(parts))
        body = c.createMultiBody(mass, col, vis, list(position), [0, 0, math.sin(yaw / 2), math.cos(yaw / 2)])
        obj = WorldObject(len(self._by_id), name, category, body, kind, table, dict(attrs))
        obj.attrs.setdefault("parts", tuple(parts))
        self.objects[name] = obj
        self._by_id.append(obj)
        if body >= len(self._body_lut) - 1:
            lut = np.full(body + 64, NO_OBJECT, dtype=np.int32)
            lut[: len(self._body_lut)] = self._body_lut
            self._body_lut = lut
        self._body_lut[body + 1] = obj.id
        self.version += 1
        return obj

    def spawn(self, name, category, parts, position, yaw=0.0, mass=0.2, kind="movable", **attrs) -> WorldObject:
        """Create a dynamic object (an item, a tool, dirt) during the run."""
        return self._create(name, category, parts, position, yaw, mass=mass, kind=kind, **attrs)

    def add_object(self, category: str, position, yaw: float = 0.0, name: str | None = None) -> WorldObject:
        """Place an object of an addable catalogue `category` with its base at world `position`."""
        from meia.sim.catalogue import get_addable  # noqa: PLC0415

        a = get_addable(category)
        if name is None:
            k = 1
            while f"{a.category}_{k}" in self.objects:
                k += 1
            name = f"{a.category}_{k}"
        w, d, h = a.size
        parts = [(a.shape, (w, d, h), (0.0, 0.0, h / 2), a.rgba)]
        pos = [float(v) for v in position]
        if len(pos) != 3 or not all(math.isfinite(v) for v in pos):
            raise BadInput(f"bad position {position!r}: expected three finite numbers")
        return self._create(name, a.category, parts, pos, yaw, mass=0.0, kind="movable", affordance=a.affordance, added=True)

    def remove_object(self, name: str) -> None:
        obj = self.object(name)
        if self.robot.grip is not None and self.robot.grip.name == name:
            self.robot.release(settle_steps=0)
        self.client.removeBody(obj.body)
        self._body_lut[obj.body + 1] = NO_OBJECT
        self._by_id[obj.id] = None
        del self.objects[name]
        self.version += 1

    def object(self, name: str) -> WorldObject:
        """The object called `name`; an unknown name is a `BadInput` with close matches."""
        if name in self.objects:
            return self.objects[name]
        close = difflib.get_close_matches(str(name), list(self.objects), n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise BadInput(f"unknown object {name!r}{hint}")

    def describe_id(self, obj_id: int) -> tuple[str, str] | None:
        """The semantic sensor: segmentation id -> (name, category), None for no object."""
        if 0 <= obj_id < len(self._by_id) and self._by_id[obj_id] is not None:
            o = self._by_id[obj_id]
            return (o.name, o.category)
        return None

    def body_ids_to_object_ids(self, seg: np.ndarray) -> np.ndarray:
        """Map PyBullet's per-pixel body ids to object ids (the robot's own body -> NO_OBJECT)."""
        seg = np.where((seg >= -1) & (seg < len(self._body_lut) - 1), seg, -1)
        return self._body_lut[seg + 1].astype(np.int32)

    def position(self, name: str) -> np.ndarray:
        """Ground-truth base position (for goal checks and evaluation; never for perception)."""
        return np.array(self.client.getBasePositionAndOrientation(self.object(name).body)[0])

    def yaw(self, name: str) -> float:
        orn = self.client.getBasePositionAndOrientation(self.object(name).body)[1]
        return float(self.client.getEulerFromQuaternion(orn)[2])

    def aabb(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.client.getAABB(self.object(name).body)
        return np.array(lo), np.array(hi)

    def center_of(self, name: str) -> np.ndarray:
        lo, hi = self.aabb(name)
        return (lo + hi) / 2

    def make_dynamic(self, name: str, mass: float = 0.2) -> None:
        """Give a static object mass so that it can be carried and can fall."""
        obj = self.object(name)
        if self.client.getDynamicsInfo(obj.body, -1)[0] <= 0:
            self.client.changeDynamics(obj.body, -1, mass=mass)

    def make_static(self, name: str) -> None:
        """Fix an object where it is (a tool hung back on its rack)."""
        obj = self.object(name)
        self.client.resetBaseVelocity(obj.body, [0, 0, 0], [0, 0, 0])
        self.client.changeDynamics(obj.body, -1, mass=0.0)

    def clean_contact(self, tool: str, kinds=("dirt",), margin: float = 0.03) -> list[str]:
        """Remove the anomalies of `kinds` that the tool's body touches (bounding boxes within `margin`).

        This is the physical effect of wiping or mopping: dirt comes off where the towel
        passes, a spill where the mop head passes.
        """
        lo, hi = self.aabb(tool)
        lo, hi = lo - margin, hi + margin
        removed = []
        for obj in [o for o in self.objects.values() if o.kind in kinds]:
            olo, ohi = self.aabb(obj.name)
            if np.all(olo <= hi) and np.all(ohi >= lo):
                self.remove_object(obj.name)
                removed.append(obj.name)
        return removed

    def tool_stroke(self, tool: str, margin: float = 0.01) -> list[str]:
        """One stroke of a held cleaning tool: mark the part of each mess it passes over.

        A mess comes off only once the tool's footprint has covered ``COVERAGE_TO_CLEAN`` of
        its area over all strokes (the towel takes dirt off a table, the mop spills and
        garbage off the floor); the tool must touch it (its lowest point within 3 cm of the
        mess's top). Returns the messes removed by this stroke.
        """
        kinds = ("dirt",) if tool == "towel" else ("spill", "garbage")
        lo, hi = self.aabb(tool)
        removed = []
        for obj in [o for o in self.objects.values() if o.kind in kinds]:
            olo, ohi = self.aabb(obj.name)
            if lo[2] > ohi[2] + 0.03 or hi[2] < olo[2] - 0.03:
                continue
            if np.any(lo[:2] - margin > ohi[:2]) or np.any(hi[:2] + margin < olo[:2]):
                continue
            pts = obj.attrs.get("_area")
            if pts is None:
                pts = obj.attrs["_area"] = self._footprint_samples(obj)
                obj.attrs["covered"] = np.zeros(len(pts), dtype=bool)
            inside = np.all((pts >= lo[:2] - margin) & (pts <= hi[:2] + margin), axis=1)
            obj.attrs["covered"] |= inside
            if obj.attrs["covered"].mean() >= COVERAGE_TO_CLEAN:
                self.remove_object(obj.name)
                removed.append(obj.name)
        return removed

    def coverage(self, name: str) -> float:
        """The share of a mess's area the cleaning tool has passed over (evaluation and tests)."""
        obj = self.object(name)
        covered = obj.attrs.get("covered")
        return 0.0 if covered is None else float(covered.mean())

    def _footprint_samples(self, obj: WorldObject, step: float = 0.02) -> np.ndarray:
        """Floor-plane sample points (2 cm apart) of an object's shape at its current pose."""
        pos, orn = self.client.getBasePositionAndOrientation(obj.body)
        yaw = self.client.getEulerFromQuaternion(orn)[2]
        c, s_ = math.cos(yaw), math.sin(yaw)
        out = []
        for shape, (w, d, _h), (ox, oy, _oz), _ in obj.attrs["parts"]:
            us, vs = np.meshgrid(np.arange(-w / 2 + step / 2, w / 2, step), np.arange(-d / 2 + step / 2, d / 2, step))
            u, v = us.ravel(), vs.ravel()
            if shape != "box":
                keep = (u / (w / 2)) ** 2 + (v / (d / 2)) ** 2 <= 1.0
                u, v = u[keep], v[keep]
            u, v = u + ox, v + oy
            out.append(np.stack([pos[0] + c * u - s_ * v, pos[1] + s_ * u + c * v], axis=1))
        pts = np.concatenate(out) if out else np.zeros((0, 2))
        return pts if len(pts) else np.array([[pos[0], pos[1]]])

    PRESSABLE = ("ac_button_power", "ac_button_temp_up", "ac_button_temp_down", "ac_button_mode", "light_switch",
                 "curtains", "coffee_machine", "kettle", "milk_station", "bread_cabinet")

    def press_at(self, point, margin: float = 0.03) -> bool:
        """The palm pushes at world `point`: the control there reacts. Returns whether anything clicked.

        AC buttons act on the unit; the light switch is a rocker (its upper half on, lower half
        off); the curtain control's upper half opens, its lower half closes; a dispenser's
        front makes its item appear.
        """
        p = np.asarray(point, dtype=float)
        best, best_key = None, None
        for name in self.PRESSABLE:
            if name not in self.objects:
                continue
            lo, hi = self.aabb(name)
            gap = float(np.linalg.norm(p - np.clip(p, lo, hi)))
            if gap > margin:
                continue
            key = (round(gap, 3), float(np.prod(hi - lo)))
            if best_key is None or key < best_key:
                best, best_key = (name, lo, hi), key
        if best is None:
            return False
        name, lo, hi = best
        upper = p[2] >= (lo[2] + hi[2]) / 2
        if name.startswith("ac_button_"):
            self.devices.press(name)
        elif name == "light_switch":
            self.devices.set_lights("on" if upper else "off")
        elif name == "curtains":
            self.devices.set_curtains("open" if upper else "closed")
        elif self.faults is not None and self.faults.stock_empty(name, self.frames):
            pass  # out of stock: the machine clicks and makes nothing
        else:
            self.devices.dispense(name)
        return True

    def hang_tool(self, name: str):
        """Can the held tool `name` be hung where it is? Only on its own hook (within 15 cm of it)."""
        from meia.sim.ginger import ActionResult  # noqa: PLC0415

        obj = self.object(name)
        home = obj.attrs.get("home")
        if obj.kind != "tool" or home is None:
            return ActionResult(False, f"{name} is not a tool that hangs anywhere")
        hook = np.asarray(self.objects[home].attrs["tool_at"], dtype=float)
        d = float(np.linalg.norm(self.position(name)[:2] - hook[:2]))
        if d > 0.15:
            return ActionResult(False, f"no hook here: the {name}'s hook is {d:.2f} m away")
        return ActionResult(True, "")

    def robot_io(self):
        """The robot's boundary (`meia.sim.robot_api.RobotIO`): what control and agents may use."""
        if self._robot_io is None:
            from meia.sim.robot_api import RobotIO  # noqa: PLC0415

            self._robot_io = RobotIO(self)
        return self._robot_io

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.client.stepSimulation()

    def lighting(self) -> dict:
        return self.devices.lighting()

    def categories(self) -> list[str]:
        return sorted({o.category for o in self.objects.values()})

    def close(self) -> None:
        self.robot.close()
        self.devices.close()
        self.client.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------------ stations and tools
    def stations(self) -> list[str]:
        return list(L.STATIONS)

    def table_names(self) -> list[str]:
        return list(self.tables)

    def check_table(self, name: str) -> str:
        if name not in self.tables:
            close = difflib.get_close_matches(str(name), list(self.tables), n=2)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise BadInput(f"unknown table {name!r}{hint}; tables are table_1 ... table_{len(self.tables)}")
        return name

    def _spawn_tools(self) -> None:
        rack = self.objects["towel_rack"].attrs["tool_at"]
        self.spawn("towel", "equipment", [("box", (0.06, 0.3, 0.3), (0, 0, -0.15), (0.95, 0.95, 1.0, 1))], rack, mass=0.0,
                   kind="tool", home="towel_rack")
        mop = self.objects["mop_station"].attrs["tool_at"]
        self.spawn("mop", "equipment", [("cylinder", (0.03, 0.03, 1.2), (0, 0, 0.6), (0.7, 0.6, 0.4, 1)),
                                        ("box", (0.1, 0.35, 0.05), (0, 0, 0.02), (0.3, 0.5, 0.8, 1))], mop, mass=0.0,
                   kind="tool", home="mop_station")

    # ------------------------------------------------------------------ anomalies
    def set_up(self, setup: dict | None) -> None:
        """Apply an instruction case's ``setup`` (DESIGN section 4); unknown keys are `BadInput`."""
        setup = dict(setup or {})
        for key in setup:
            if key not in SETUP_KEYS:
                raise BadInput(f"unknown setup key {key!r}; allowed keys: {', '.join(SETUP_KEYS)}")
        for key in MESS_SETUP_KEYS:
            value = setup.get(key, [])
            if not isinstance(value, (list, tuple)):
                raise BadInput(f"setup key {key!r} must be a list of table names, got {value!r}")
            for t in value:
                self.check_table(t)
        for key, allowed in (("lights", ON_OFF), ("curtains", OPEN_CLOSED)):
            if key in setup and setup[key] not in allowed:
                raise BadInput(f"bad setup {key} {setup[key]!r}; use {' or '.join(map(repr, allowed))}")
        ac = setup.get("ac", {})
        ac_keys = AC_SETUP_KEYS + ("mode",)
        if not isinstance(ac, dict) or set(ac) - set(ac_keys):
            raise BadInput(f"bad setup ac {ac!r}: expected an object with keys {', '.join(ac_keys)}")
        if ac.get("power", "on") not in ON_OFF:
            raise BadInput(f"bad setup ac power {ac['power']!r}; use 'on' or 'off'")
        temp = ac.get("temperature")
        if "temperature" in ac and (isinstance(temp, bool) or not isinstance(temp, int) or not TEMP_MIN <= temp <= TEMP_MAX):
            raise BadInput(f"bad setup ac temperature {temp!r}; use a whole number of degrees in {TEMP_MIN}..{TEMP_MAX}")
        if "lights" in setup:
            self.devices.set_lights(setup["lights"])
        if "curtains" in setup:
            self.devices.set_curtains(setup["curtains"])
        if ac:
            self.devices.set_ac(**ac)
        for t in setup.get("dirty_tables", []):
            self.make_dirty(t)
        for t in setup.get("spills_near", []):
            self.make_spill(t)
        for t in setup.get("garbage_near", []):
            self.make_spill(t, kind="garbage")
        for t in setup.get("misplaced_chairs_at", []):
            self.misplace_chairs(t)
        self.initial_ac = self.devices.ac.as_dict()

    def make_dirty(self, table: str) -> str:
        t = self.tables[self.check_table(table)]
        k = sum(1 for o in self.objects.values() if o.kind == "dirt") + 1
        cx, cy = t.center
        name = f"dirt_{k}"
        while name in self.objects:
            k += 1
            name = f"dirt_{k}"
        # a coffee stain at the table's east end, where a robot standing at that end can wipe it
        self._create(name, "anomaly", [("box", (0.26, 0.2, 0.004), (0, 0, 0.002), (0.35, 0.25, 0.1, 1))],
                     (cx + t.size[0] / 2 - 0.2, cy + 0.02, t.height + 0.001), 0.3, kind="dirt", table=table)
        return name

    def spill_spot(self, table: str) -> tuple[float, float]:
        """A floor spot beside `table`, in the aisle clear of its chairs."""
        t = self.tables[table]
        cx, cy = t.center
        return (cx + t.size[0] / 2 + 0.55, cy)

    def make_spill(self, table: str, kind: str = "spill") -> str:
        self.check_table(table)
        x, y = self.spill_spot(table)
        k = sum(1 for o in self.objects.values() if o.kind == kind) + 1
        name = f"{kind}_{k}"
        if kind == "spill":
            parts = [("cylinder", (0.6, 0.6, 0.004), (0, 0, 0.002), (0.3, 0.2, 0.1, 1))]
        else:
            parts = [("sphere", (0.09, 0.09, 0.09), (0, 0, 0.045), (0.9, 0.9, 0.85, 1)),
                     ("box", (0.1, 0.06, 0.03), (0.12, 0.05, 0.015), (0.7, 0.2, 0.2, 1))]
        self._create(name, "anomaly", parts, (x, y, 0.0), kind=kind, table=table)
        return name

    def misplace_chairs(self, table: str) -> list[str]:
        """Push the first two chairs of `table` out of place (away from it, turned)."""
        self.check_table(table)
        t = self.tables[table]
        moved = []
        for obj in [o for o in self.objects.values() if o.category == "chair" and o.table == table][:2]:
            hx, hy, hyaw = obj.attrs["home"]
            away = 1.0 if hy > t.center[1] else -1.0
            self.client.resetBasePositionAndOrientation(
                obj.body, [hx + 0.25, hy + away * 0.4, 0], [0, 0, math.sin((hyaw + 0.7) / 2), math.cos((hyaw + 0.7) / 2)])
            moved.append(obj.name)
        self.version += 1
        return moved

    def chairs_of(self, table: str) -> list[str]:
        return [o.name for o in self.objects.values() if o.category == "chair" and o.table == table]

    def straighten_chair(self, name: str) -> None:
        obj = self.object(name)
        x, y, yaw = obj.attrs["home"]
        self.client.resetBasePositionAndOrientation(obj.body, [x, y, 0], [0, 0, math.sin(yaw / 2), math.cos(yaw / 2)])
        self.version += 1

    def anomalies(self) -> list[dict]:
        return [{"name": o.name, "kind": o.kind, "table": o.table} for o in self.objects.values() if o.kind in ("dirt", "spill", "garbage")]

    def state(self) -> dict:
        return {**self.devices.state(), "held": self.held, "anomalies": self.anomalies(),
                "misplaced_chairs": [t for t in self.tables if not self.chairs_straight(t)]}

    def chairs_straight(self, table: str, tol_m: float = 0.1, tol_rad: float = 0.2) -> bool:
        for name in self.chairs_of(table):
            hx, hy, hyaw = self.objects[name].attrs["home"]
            p = self.position(name)
            dyaw = abs((self.yaw(name) - hyaw + math.pi) % (2 * math.pi) - math.pi)
            if math.hypot(p[0] - hx, p[1] - hy) > tol_m or dyaw > tol_rad:
                return False
        return True

    # ------------------------------------------------------------------ ground-truth layout (evaluation, sim motion)
    TIE_TOLERANCE = 1e-6
    """m: with ``boundary=True`` a shape's face within this of a cell's reach counts as touching the cell."""

    def occupancy(self, resolution: float = 0.05, band=(0.05, 1.9), bounds=((-0.5, 20.5), (-0.5, 14.5)),
                  skip=(), boundary: bool = False) -> "np.ndarray":
        """True occupancy grid (bool, [row=y, col=x]): the floor-plane footprint of every shape in a height band.

        Each part of each body is rasterised as what it is (a turned rectangle for a box,
        a disc for a cylinder or sphere), at the body's current pose. `skip`: names left out
        (e.g. the guests being placed, see `meia.sim.guests`).

        A cell is occupied when it overlaps a shape: its centre lies within half a cell of the shape.
        A face lying exactly on a cell boundary (the walls at x = 0 and y = 0, grid-aligned tables)
        touches the cells on both sides. By default which of them is marked is left to the
        floating-point rounding of the cell centres, which keeps the east and north wall lines and
        drops the west and south ones: the physics (bumper contacts, guests' and viewpoints' free
        floor) and the EQA dataset's recorded viewpoints were built on that grid and keep it.
        ``boundary=True`` decides every tie the same way (both cells touch the face, within
        `TIE_TOLERANCE`): the layout the memory is scored against (`meia.eval.memory_eval`).
        """
        tol = self.TIE_TOLERANCE if boundary else 0.0
        (x0, x1), (y0, y1) = bounds
        nx, ny = int(round((x1 - x0) / resolution)), int(round((y1 - y0) / resolution))
        grid = np.zeros((ny, nx), dtype=bool)
        skip = set(skip)
        for obj in self.objects.values():
            if obj.name in ("floor", "ceiling") or obj.name == self.held or obj.name in skip:
                continue
            pos, orn = self.client.getBasePositionAndOrientation(obj.body)
            yaw = self.client.getEulerFromQuaternion(orn)[2]
            c, s_ = math.cos(yaw), math.sin(yaw)
            for shape, (w, d, h), (ox, oy, oz), _ in obj.attrs["parts"]:
                zc = pos[2] + oz
                if shape == "sphere":
                    h = min(w, d, h)
                if zc + h / 2 < band[0] or zc - h / 2 > band[1]:
                    continue
                px, py = pos[0] + c * ox - s_ * oy, pos[1] + s_ * ox + c * oy
                r = math.hypot(w, d) / 2
                c0, c1 = max(int((px - r - x0) / resolution), 0), min(int((px + r - x0) / resolution) + 1, nx)
                r0, r1 = max(int((py - r - y0) / resolution), 0), min(int((py + r - y0) / resolution) + 1, ny)
                if c0 >= c1 or r0 >= r1:
                    continue
                gx = x0 + (np.arange(c0, c1) + 0.5) * resolution - px
                gy = y0 + (np.arange(r0, r1) + 0.5) * resolution - py
                X, Y = np.meshgrid(gx, gy)
                if shape == "box":
                    u, v = c * X + s_ * Y, -s_ * X + c * Y
                    reach_u = w / 2 + resolution / 2 + tol
                    reach_v = d / 2 + resolution / 2 + tol
                    inside = (np.abs(u) <= reach_u) & (np.abs(v) <= reach_v)
                else:
                    inside = X ** 2 + Y ** 2 <= (min(w, d) / 2 + resolution / 2 + tol) ** 2
                grid[r0:r1, c0:c1] |= inside
        return grid

    NAV_BOUNDS = ((-0.5, 20.5), (-0.5, 14.5))

    def nav_grid(self, resolution: float = 0.05, radius: float | None = None):
        """The true occupancy grid inflated by the robot's radius, with its `GridFrame`."""
        from meia.common.gridpath import GridFrame, inflate  # noqa: PLC0415
        from meia.sim.robot import BASE_RADIUS  # noqa: PLC0415

        occ = self.occupancy(resolution, bounds=self.NAV_BOUNDS)
        frame = GridFrame(self.NAV_BOUNDS[0][0], self.NAV_BOUNDS[1][0], resolution, occ.shape)
        return inflate(occ, BASE_RADIUS if radius is None else radius, resolution), frame

    def move_robot(self, x: float, y: float, yaw: float):
        """Drive the robot to pose (x, y, yaw) along a collision-free path on the true layout.

        The path is planned on the simulator's own occupancy grid (this is the
        simulator's "precise movement to coordinates"; the agent's navigation plans on
        its own memory instead). Returns an `ActionResult` with ``length_m``.
        """
        from meia.common.gridpath import plan_path  # noqa: PLC0415
        from meia.sim.ginger import ActionResult  # noqa: PLC0415

        for v in (x, y, yaw):
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise BadInput(f"bad pose value {v!r}: expected a finite number")
        blocked, frame = self.nav_grid()
        rx, ry, _ = self.robot.pose
        path = plan_path(blocked, frame, (rx, ry), (x, y))
        if path is None:
            return ActionResult(False, f"no collision-free path to ({x:.2f}, {y:.2f})", {"length_m": 0.0})
        # the drive is checked against a slightly thinner margin than the planner's, so that
        # cutting a grid corner by a few centimetres is not taken for a collision
        body, _ = self.nav_grid(radius=0.2)

        def free(px, py):
            r, c = frame.to_cell(px, py)
            return frame.inside(r, c) and not body[r, c]

        return self.robot.drive_path(path, final_yaw=yaw, is_free=free)
