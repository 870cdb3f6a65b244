"""The robot as host: where it waits, how it sees and counts arriving guests, leads them, notices messes.

The robot's side of a round of the closed-loop cafe (paper, "Human-Robot Interaction": the robot
chooses an appropriate location to wait for guests, interacts with them, guides them to a seat).
Everything here decides from the robot's own interface (`RobotIO`) and its memory (MEM, the guest
sightings); the world side of a round (guests arriving, following, sitting down, anomalies turning up)
and the grading live in `meia.eval.pipeline`.

Decisions and their numbers:

* **Waiting spot** (`waiting_pose`): from MEM's ``door`` entry, the free map cell `WAIT_MIN_M` to
  `WAIT_MAX_M` from the door's centre with the shortest path from the robot, facing the door; so the
  robot stands where arriving guests are in its head camera's view without blocking the entrance.
* **Looking**: a look is one head-camera image fed to MEM and to the `GuestSightings`. At the waiting spot
  the robot looks round (`scan`: the base turned to `SCAN_HEADINGS` headings, the neck at `SCAN_PITCH`), so
  that the tables it can see from there are "looked at" and the guests sitting at them are seen. Arrivals
  are counted from looks towards the door (`count_arrivals`): standing guests seen within `ARRIVAL_M` of
  the door that were not seen there before.
* **Leading** (`lead`): a standing spot beside the chosen table (as `move_to` picks one), a shortest path on
  the map, driven in legs of about `LEG_M`; after each leg ``on_leg(path driven so far)`` (the world moves
  the guests after the robot). A bump ends the leg-wise driving and the rest is driven by the navigator,
  which re-plans round what it touched.
* **Noticing** (`survey`, `noticed_goals`): after looking round where it stands (a full turn at two neck
  pitches), a spill or garbage on the floor or dirt on a table in MEM that was not there before becomes a
  cleaning goal (the table it belongs to as `meia.control.belief` assigns it), and so does a table within
  `NEAR_TABLES_M` with a chair that MEM, after the looks, places `CHAIR_OFF_M` off the cafe's standard seating.
* **Guests' poses** (`look_at_guests`, `guest_pose`): after seating the robot faces the table and looks at
  the guests; a seated guest faces the table across its long side.
"""

from __future__ import annotations

import math
from typing import Callable

from meia.control.belief import messes_seen
from meia.control.navigation import NavResult, Navigator
from meia.control.perceive import head_look
from meia.perception.guests import GuestSightings

WAIT_MIN_M, WAIT_MAX_M = 1.7, 2.6
SCAN_HEADINGS = 8
SCAN_PITCH = 0.2
ARRIVAL_M = 3.0
LEG_M = 1.5
SURVEY = ((0.55, 8), (0.85, 4))
"""The survey for messes where the robot stands: (neck pitch, number of base headings round a full turn)."""
GUEST_LOOKS = ((0.0, 0.0), (0.0, 0.8), (0.0, -0.8), (-0.2, 0.0))
"""(neck pitch, neck yaw) of the looks at a table's guests (their heads in view, so seated ones read as seated)."""
CHAIR_NEAR_M = 1.0
"""A remembered chair within this of a table's footprint (and nearer it than any other table) is that table's."""
CHAIR_OFF_M = 0.12
"""A chair remembered this far from every seat of its table's standard seating is out of place (chairs at
their seats are remembered within ~2 cm of them; a knocked one moves ~0.5 m, MEM follows it part of the way)."""
NEAR_TABLES_M = 3.5

MESS_GOALS = {"dirty_tables": "table_clean", "spills": "floor_clean"}


class Host:
    """The robot's host behaviour on a `RobotIO` with an explored `MultimodalMemory`.

    Args:
        robot: the `RobotIO`.
        memory: MEM (updated by every look).
        navigator: shared with the skills when given (its bump map then carries over).
        on_look: called with each observation looked at (e.g. to keep camera frames).
    """

    def __init__(self, robot, memory, navigator: Navigator | None = None,
                 on_look: Callable | None = None):
        self.robot = robot
        self.memory = memory
        self.nav = navigator or Navigator(robot, memory)
        self.sightings = GuestSightings(tables=self.tables())
        self.on_look = on_look
        self.looks = 0

    # ------------------------------------------------------------------ memory views
    def tables(self) -> dict[str, tuple[float, float]]:
        """The tables of MEM: name -> (x, y)."""
        return {e.name: (float(e.position[0]), float(e.position[1]))
                for e in self.memory.language.entries() if e.category == "table"}

    def where(self, name: str) -> tuple[float, float] | None:
        e = self.memory.language.find(name)
        return None if e is None else (float(e.position[0]), float(e.position[1]))

    # ------------------------------------------------------------------ looking
    def look(self, pitch: float | None = None, yaw: float = 0.0):
        """One head-camera image into MEM and the guest sightings."""
        obs = head_look(self.robot, self.memory, pitch, yaw)
        self.sightings.update(obs, self.robot.label)
        self.looks += 1
        if self.on_look is not None:
            self.on_look(obs)
        return obs

    def scan(self, headings: int = SCAN_HEADINGS, pitch: float = SCAN_PITCH) -> None:
        """Turn round on the spot looking (the base back at its heading afterwards)."""
        x, y, yaw0 = self.robot.pose
        for k in range(headings):
            self.robot.turn_to(yaw0 + 2 * math.pi * k / headings)
            self.look(pitch)
        self.robot.turn_to(yaw0)

    def survey(self) -> list:
        """Looks at the floor and the tables round where the robot stands, a full turn (to notice messes);
        returns the observations (the base ends at its heading)."""
        x, y, yaw0 = self.robot.pose
        views = []
        for pitch, headings in SURVEY:
            for k in range(headings):
                self.robot.turn_to(yaw0 + 2 * math.pi * k / headings)
                views.append(self.look(pitch))
        self.robot.turn_to(yaw0)
        return views

    def look_at_guests(self, table: str) -> None:
        """Face `table` and look at the people sitting round it."""
        t = self.where(table)
        x, y, yaw0 = self.robot.pose
        if t is not None:
            self.robot.turn_to(math.atan2(t[1] - y, t[0] - x))
        for pitch, yaw in GUEST_LOOKS:
            self.look(pitch, yaw)
        self.robot.turn_to(yaw0)

    def guest_pose(self, name: str, table: str | None) -> tuple[tuple[float, float] | None, float | None]:
        """Where the robot saw guest `name` and the way it faces: a seated guest faces its table across the
        table's long side (the cafe's seating, `meia.control.chairs`). ``(None, None)`` if never seen."""
        s = self.sightings.guests.get(name)
        if s is None:
            return None, None
        t = self.where(table) if table else None
        yaw = None
        if t is not None and s.seated:
            yaw = math.pi / 2 if s.y < t[1] else -math.pi / 2
        return (s.x, s.y), yaw

    # ------------------------------------------------------------------ waiting and greeting
    def waiting_pose(self):
        """``(x, y, yaw)`` near the door facing it (see the module docstring), or a reason string."""
        door = self.memory.language.find("door")
        if door is None:
            return "the door is not in memory"
        dx, dy = float(door.position[0]), float(door.position[1])
        footprint = (dx, dy, max(float(door.size[0]) / 2, 0.05), max(float(door.size[1]) / 2, 0.05))
        pose = self.nav.standing_pose_at(footprint, "door", reach=WAIT_MAX_M, avoid=(dx, dy, WAIT_MIN_M))
        if isinstance(pose, str):
            return pose
        x, y, _, _ = pose
        return (x, y, math.atan2(dy - y, dx - x))

    def go_wait(self) -> NavResult:
        """Drive to the waiting spot and look round the cafe from there."""
        pose = self.waiting_pose()
        if isinstance(pose, str):
            return NavResult(False, pose, 0.0, self.robot.pose)
        res = self.nav.go_to(*pose, look=self.look)
        self.scan()
        if res.ok:
            self.robot.turn_to(pose[2])
        return res

    def count_arrivals(self, before=()) -> list[str]:
        """Look towards the door; the standing guests seen within `ARRIVAL_M` of it, not in `before`."""
        door = self.where("door")
        x, y, yaw = self.robot.pose
        if door is not None:
            self.robot.turn_to(math.atan2(door[1] - y, door[0] - x))
        for pitch, yaw_ in ((0.1, 0.0), (0.1, 0.5), (0.1, -0.5), (-0.1, 0.0)):
            self.look(pitch, yaw_)
        skip = set(before)
        out = []
        for s in self.sightings.guests.values():
            if s.name in skip or s.seated:
                continue
            if door is None or math.hypot(s.x - door[0], s.y - door[1]) <= ARRIVAL_M:
                out.append(s.name)
        return sorted(out, key=lambda n: (len(n), n))

    # ------------------------------------------------------------------ leading
    def lead(self, table: str, on_leg: Callable[[list], None] | None = None, leg_m: float = LEG_M) -> NavResult:
        """Walk to a standing spot beside `table` in legs, calling ``on_leg(trail)`` after each leg."""
        from meia.common.gridpath import plan_path  # noqa: PLC0415

        pose = self.nav.standing_pose(table)
        if isinstance(pose, str):
            return NavResult(False, pose, 0.0, self.robot.pose)
        gx, gy, gyaw, _ = pose
        start = self.robot.pose
        trail = [(float(start[0]), float(start[1]))]
        path = plan_path(self.nav.free_where_standing(self.nav.blocked()), self.nav.frame(), start[:2], (gx, gy))
        if path is None:
            return NavResult(False, f"unreachable: no path on the map to {table}", 0.0, self.robot.pose)
        total = 0.0
        legs = split_legs([trail[0], *path], leg_m)
        for k, leg in enumerate(legs):
            last = k == len(legs) - 1
            res = self.robot.drive(leg, final_yaw=gyaw if last else None, free_near_start=0.3 if k == 0 else 0.0)
            total += res.data.get("length_m", 0.0)
            here = self.robot.pose
            trail += [tuple(map(float, p)) for p in leg[:-1]] + [(float(here[0]), float(here[1]))]
            if on_leg is not None:
                on_leg(list(trail))
            if not res.ok:
                if "contact" in res.data:
                    self.nav.mark_bump(res.data["contact"])
                self.look()
                rest = self.nav.move_to(table, look=self.look)
                total += rest.length_m
                here = self.robot.pose
                trail.append((float(here[0]), float(here[1])))
                if on_leg is not None:
                    on_leg(list(trail))
                return NavResult(rest.ok, rest.reason, total, here, 1, {"target": table, "trail": trail})
        for p in trail:
            self.nav.mark_been(*p)
        return NavResult(True, "", total, self.robot.pose, 0, {"target": table, "trail": trail})

    # ------------------------------------------------------------------ noticing
    def messes_now(self) -> dict[str, frozenset]:
        """The messes MEM holds now (table names per kind), as `meia.control.belief` assigns them."""
        return messes_seen(self.memory)

    def noticed_goals(self, before: dict[str, frozenset]) -> list[dict]:
        """Cleaning goals for the messes in MEM now that were not in `before`, and for the tables near the
        robot with a chair out of place (call it after a `survey`)."""
        now = self.messes_now()
        goals = []
        for field, predicate in MESS_GOALS.items():
            for table in sorted(now.get(field, frozenset()) - before.get(field, frozenset())):
                goals.append({"predicate": predicate, "target": table})
        x, y, _ = self.robot.pose
        for table, (tx, ty) in sorted(self.tables().items()):
            if math.hypot(tx - x, ty - y) <= NEAR_TABLES_M and self.chairs_out_of_place(table):
                goals.append({"predicate": "chairs_straight", "target": table})
        return goals

    def remembered_chairs(self, table: str) -> list:
        """The remembered chairs of `table` (see `CHAIR_NEAR_M`)."""
        tables = self.memory.language.by_category("table")
        t = self.memory.language.find(table)
        if t is None:
            return []

        def gap(e, p):
            return math.hypot(max(abs(p[0] - e.position[0]) - e.size[0] / 2, 0.0),
                              max(abs(p[1] - e.position[1]) - e.size[1] / 2, 0.0))

        out = []
        for c in self.memory.language.by_category("chair"):
            g = gap(t, c.position)
            if g <= CHAIR_NEAR_M and all(gap(o, c.position) >= g for o in tables):
                out.append(c)
        return out

    def chairs_out_of_place(self, table: str) -> list[str]:
        """Chairs of `table` whose remembered position (MEM, re-estimated by every look) is more than
        `CHAIR_OFF_M` from every seat of the cafe's standard seating (`meia.control.chairs.seat_slots` of the
        remembered table). A chair not seen since it moved keeps its old place in MEM and is not flagged."""
        from meia.control.chairs import seat_slots  # noqa: PLC0415

        t = self.memory.language.find(table)
        chairs = self.remembered_chairs(table)
        if t is None or len(chairs) < 2:
            return []
        slots = seat_slots(t.position[:2], t.size[:2], len(chairs))
        return [c.name for c in chairs
                if min(math.hypot(c.position[0] - sx, c.position[1] - sy) for sx, sy, _ in slots) > CHAIR_OFF_M]


def split_legs(points: list, leg_m: float) -> list[list[tuple[float, float]]]:
    """The polyline `points` (start first) cut into legs of about `leg_m` metres; each leg's waypoints
    exclude its start point (as `RobotIO.drive` takes them) and end where the next leg starts."""
    pts = [(float(p[0]), float(p[1])) for p in points]
    legs: list[list[tuple[float, float]]] = []
    cur: list[tuple[float, float]] = []
    run = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        seg = math.dist(a, b)
        pos = 0.0
        while seg - pos > 1e-9:
            room = leg_m - run
            if seg - pos <= room:
                run += seg - pos
                cur.append(b)
                break
            pos += room
            t = pos / seg
            cut = (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
            cur.append(cut)
            legs.append(cur)
            cur, run = [], 0.0
    if cur:
        if legs and run < 0.25 * leg_m:  # a stub at the end joins the leg before it
            legs[-1] += cur
        else:
            legs.append(cur)
    return legs


__all__ = ["Host", "split_legs", "WAIT_MIN_M", "WAIT_MAX_M", "LEG_M", "ARRIVAL_M"]
