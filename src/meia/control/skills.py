"""The paper's skills, executed in the PyBullet cafe (DESIGN section 3).

Each skill checks what it needs as the robot perceives it (is it next to the station? is
its hand empty?), acts through the robot's body (`RobotIO`: navigation, IK reach,
grasp/suction, presses) and returns a `SkillResult` with a reason when it fails. Targets
are found through MEM and the head camera, never through the simulator's poses; the
simulator only answers physical contact (a pressed button, a towel over dirt). A skill
reports success only when the robot sees its effect (the item on the table, the mess gone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from meia.control.chairs import (STRAIGHT_M, STRAIGHT_RAD, assign_slots, carry_pose, chair_pose, is_straight, pose_error,
                                 seat_slots, view_shows_chair)
from meia.common.ac_display import AC_BUTTON_NAMES
from meia.common.geometry import bearing
from meia.control.explore import look
from meia.control.navigation import Navigator
from meia.control.perceive import (HEAD_PITCHES, head_look, in_view_share, labels_in_view, locate, object_points,
                                   seen_with_prefix, visible_names)

AT_DISTANCE = 1.0
"""A skill that needs the robot "at" X accepts it within this many metres of X's footprint."""

PRODUCERS = {
    "make_coffee": ("coffee_machine", "coffee"),
    "pour_water": ("kettle", "water"),
    "grab_bread": ("bread_cabinet", "bread"),
    "grab_milk": ("milk_station", "milk"),
}
TOOLS = {"take_towel": ("towel_rack", "towel"), "take_mop": ("mop_station", "mop")}
PLACE_STANCES = 3
"""place tries up to this many stances at a table (here, closer in, another side) before giving up."""
PLACE_GAP_M = 0.012
"""All of a placed item must stay this far from the table's edges and from what stands on the top."""
GRASP_REACH_M = 0.25
"""When the arm cannot reach an item from where the robot stands, it steps in to stand this close to it."""
PRESS_TRIES = 2
"""A press that did not give way (felt through the palm) is pushed again once."""
PRODUCE_TRIES = 3
"""A station that made nothing is operated again, up to this many times in all."""
ARM_REACH_XY_M = 0.85
"""Table-top points farther than this from the base's centre are tried last by place (the arm rarely gets there)."""
MIN_GAP_M = 0.065
"""A spot this close to something on the table is a last resort (a cup is 8.5 cm across)."""
PLACE_REACH_M = 0.3
"""A stance taken for place stands at most this far beyond the robot's radius from the table's edge."""
CLEAN_LOOK_STANCES = 3
"""A cleaning skill that sees no mess where one was reported looks from up to this many more sides of the table."""
CURTAIN_TURN_RAD, CURTAIN_LOOKS = 1.4, 3
"""After pressing the curtains' switch the head turns to at most this many remembered panels this far to a side."""
CHAIR_YAWS = (0.0, 0.7, -0.7, 1.4, -1.4)
CHAIR_NEAR_M = 1.0
"""A remembered chair within this distance of a table's footprint (and nearest that table) is one of its chairs."""
CHAIR_STAND_M = 0.62
"""straighten_chair stands this far behind a chair's centre to hold its back."""
VERIFY_M, VERIFY_RAD = STRAIGHT_M, STRAIGHT_RAD
"""A carried chair counts as straight when seen this close to its seat: the goal allows 0.1 m / 0.2 rad
from where the chair stood, which is itself up to ~4 cm / 0.05 rad off the standard seat, and a
whole-back view estimates the pose to ~1.5 cm."""
CHAIR_VIEW_M = (1.1, 1.45)
"""straighten_chair looks at a chair it sees badly from these distances, on the side away from its table."""
CHAIR_VIEW_TURNS = (0.0, 0.5, -0.5, 1.0, -1.0)
NEAR_TABLE_M = 1.8
"""A mess within this distance of a table's centre is that table's mess (as the goal checks count it)."""
PART_FROM_TOP = {"light_switch": (0.02, 0.11), "curtains": (0.04, 0.2)}
"""Where the upper and lower halves of the two-way controls are pressed: metres below the seen top edge."""
HEAD_HEIGHT_M = 1.45
"""The head camera's height above the floor, near enough to aim the head at something."""
CLEAN_PASSES = 3
"""Cleaning passes per mess (each from another standing spot) before the skill gives up."""
GONE_SHARE, VIEW_BACK_M = 0.25, 0.9
"""A mess not seen after a pass is gone only if this share of its last points was in view, not hidden behind
something nearer (the robot may stand over a floor mess); else the skill steps back to stand at least this far
from it and looks again. A mess is one thing to the head segmentation, so any of its place seen without it
shows it gone; a quarter leaves room for the held towel, which hides ~60 % of a table-top mess's place from
the stance after a pass."""
TOWEL_SPACING = 0.04
MOP_SPACING = 0.08
"""Stroke spacing (metres) of the towel and the mop: narrower than the tool, so that the strokes overlap."""
AC_BUTTONS = {"power": "ac_button_power", "cooler": "ac_button_temp_down", "warmer": "ac_button_temp_up"}


@dataclass
class SkillResult:
    skill: str
    ok: bool
    reason: str = ""
    data: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"skill": self.skill, "ok": self.ok, "reason": self.reason}


class SkillRunner:
    """Runs one skill call at a time against a world and its memory.

    Args:
        robot, memory: the robot (`RobotIO`) and its `MultimodalMemory`.
        ac_guide: ``ac_guide(action, obs, buttons, display_id, panel_id) -> [button names]``
            chooses the AC panel buttons to press from the panel image (the VLM role); the
            default picks by the buttons' functions and the display state read from the image.
    """

    def __init__(self, robot, memory, ac_guide=None):
        self.robot = robot
        self.memory = memory
        self.nav = Navigator(robot, memory)
        self.ac_guide = ac_guide or default_ac_guide

    # what the hand holds, as the robot noted it when it grasped (kept with the robot, not this runner)
    @property
    def holding(self) -> str | None:
        """The held object's name (its label when it was grasped)."""
        g = self.robot.grip
        return None if g is None else g.name

    @property
    def held_item(self) -> str | None:
        """The held thing's kind: coffee / water / milk / bread / towel / mop."""
        return self.robot.held_notes.get("kind") if self.robot.grip is not None else None

    @property
    def hangs_below(self) -> float:
        """How far the held thing reaches below the palm, as seen when it was grasped."""
        return float(self.robot.held_notes.get("hangs_below", 0.0))

    # ------------------------------------------------------------------ helpers
    def distance_to(self, name: str) -> float | None:
        e = self.memory.language.find(name)
        if e is None:
            return None
        x, y, _ = self.robot.pose
        hx, hy = max(e.size[0] / 2, 0.05), max(e.size[1] / 2, 0.05)
        dx = max(abs(x - e.position[0]) - hx, 0.0)
        dy = max(abs(y - e.position[1]) - hy, 0.0)
        return math.hypot(dx, dy)

    def _at(self, name: str, skill: str) -> SkillResult | None:
        d = self.distance_to(name)
        if d is None:
            return SkillResult(skill, False, f"{name} is not in memory")
        if d > AT_DISTANCE:
            return SkillResult(skill, False, f"not at {name}: {d:.2f} m away")
        return None

    def _hand_empty(self, skill: str) -> SkillResult | None:
        if self.robot.grip is not None:
            return SkillResult(skill, False, f"hand full: holding {self.robot.grip.name}")
        return None

    def _rest(self) -> None:
        r = self.robot
        r.set_joints({n: 0.0 for n in r.joint_names if n.split("_", 1)[0] in ("left", "right")
                      or n.startswith("waist")} | r.rest_arms())

    def _arms_for(self, point) -> tuple[str, str]:
        """Both arms, the one on the point's side of the robot first."""
        x, y, yaw = self.robot.pose
        side = -math.sin(yaw) * (point[0] - x) + math.cos(yaw) * (point[1] - y)  # > 0: to the left
        return ("left", "right") if side > 0 else ("right", "left")

    def _reach(self, point, arms=None):
        """Reach `point` with the better-placed arm (or the given ones); returns (result, arm)."""
        res, arm = None, None
        for arm in arms or self._arms_for(point):
            res = self.robot.reach(point, arm=arm)
            if res.ok:
                break
        return res, arm

    def _reach_and_grasp(self, skill: str, name: str, at_top: bool = False, mode: str = "grasp",
                         retry: bool = True) -> SkillResult:
        """Grasp `name` where the head camera sees it: its centre, or near its top (a mop's handle).
        A grip that slips is tried once more from a new look (`retry`)."""
        pts, obs = locate(self.robot, self.memory, name)
        if pts is None:
            return SkillResult(skill, False, f"cannot see {name}")
        pts = self._whole_view(name, pts, obs)
        target = pts[np.argmax(pts[:, 2])] - np.array([0.0, 0.0, 0.05]) if at_top else (pts.min(axis=0) + pts.max(axis=0)) / 2
        res, arm = self._reach(target)
        if not res.ok and retry and "out of reach" in (res.reason or ""):
            # the arm does not get there from this stance: step in closer to what it sees, then try again
            self._rest()
            seen = None if self.memory.language.find(name) is not None else footprint(pts)
            if self.nav.move_to(name, reach=GRASP_REACH_M, footprint=seen).ok:
                return self._reach_and_grasp(skill, name, at_top, mode, retry=False)
        if not res.ok:
            return SkillResult(skill, False, res.reason)
        g = self.robot.grasp(name, arm=arm, mode=mode)
        if not g.ok and "slipped" in g.data and retry:  # the hand felt it go: look where it fell, grasp again
            self._rest()
            return self._reach_and_grasp(skill, name, at_top, mode, retry=False)
        if not g.ok:
            return SkillResult(skill, False, g.reason)
        lowest = float(pts[:, 2].min())
        e = self.memory.language.find(name)
        if e is not None:  # MEM holds the whole object as seen from many views (a mop's head on the floor)
            lowest = min(lowest, float(e.position[2] - e.size[2] / 2))
        palm = np.asarray(self.robot.palm_position(arm), dtype=float)
        xy = pts[:: max(1, len(pts) // 200), :2] - palm[:2]
        self.robot.held_notes.update(hangs_below=float(palm[2] - lowest), took_from=target,
                                     footprint=_turn(xy, -self.robot.pose[2]))  # in the base's frame
        return SkillResult(skill, True, "", {"grasp_point": target.tolist()})

    def _whole_view(self, name: str, pts: np.ndarray, obs) -> np.ndarray:
        """`name`'s points from a head view that shows all of it: `pts` (seen in `obs`) when its pixels stay
        off the image's border, else those of a view aimed at what was seen (the most seen when every view
        cuts it)."""
        oid = labels_in_view(self.robot, obs).get(name)
        if oid is None or not _on_border(obs, oid):
            return pts
        best = pts
        for view in self._looks_toward(pts.mean(axis=0)):
            oid = labels_in_view(self.robot, view).get(name)
            seen = None if oid is None else object_points(view, oid)
            if seen is None:
                continue
            if not _on_border(view, oid):
                return seen
            if len(seen) > len(best):
                best = seen
        return best

    def _press(self, skill: str, name: str, points: np.ndarray | None = None, part: str = "middle") -> SkillResult:
        """Push `name` where the head camera sees it (`part`: its ``upper`` or ``lower`` half, or the middle)."""
        if points is None:
            points, _ = locate(self.robot, self.memory, name)
        if points is None:
            return SkillResult(skill, False, f"cannot see {name}")
        target = np.median(points, axis=0)
        if part != "middle":  # a rocker or two-way control: its halves measured from the top edge, which is always seen
            top = float(points[:, 2].max())
            target[2] = top - (PART_FROM_TOP[name][0] if part == "upper" else PART_FROM_TOP[name][1])
        for attempt in range(PRESS_TRIES):  # a press that did not give way is pushed again
            res = self.robot.press(target)
            self._rest()
            if not res.ok:
                return SkillResult(skill, False, res.reason)
            if res.data["error_m"] > 0.03:
                return SkillResult(skill, False, f"missed {name} by {res.data['error_m']:.3f} m")
            if res.data["clicked"]:
                break
        else:
            return SkillResult(skill, False, f"pressed {name} {PRESS_TRIES} times but nothing gave way")
        return SkillResult(skill, True, "", {"pressed": name, "error_m": res.data["error_m"]})

    # ------------------------------------------------------------------ dispatch
    def run(self, skill: str, args: dict) -> SkillResult:
        """Execute one skill call through the skill registry (`meia.control.registry`)."""
        from meia.control.registry import entry  # noqa: PLC0415

        try:
            found = entry(skill)
        except Exception:  # noqa: BLE001 - an unknown skill is a failed step with its reason
            return SkillResult(skill, False, f"unknown skill {skill!r}")
        bad = _bad_arguments(found.spec, args)
        if bad:  # nothing moves on a call the skill's spec does not allow
            return SkillResult(skill, False, f"bad argument: {bad}")
        return found.run(self, **args)

    # ------------------------------------------------------------------ skills
    def _skill_move_to(self, target: str) -> SkillResult:
        if self.memory.language.find(target) is None:
            return SkillResult("move_to", False, f"{target} is not in memory")
        res = self.nav.move_to(target, look=lambda: look(self.robot, self.memory, cameras=("head", "waist")))
        if res.ok:
            head_look(self.robot, self.memory)
        return SkillResult("move_to", res.ok, res.reason, {"length_m": res.length_m, "pose": res.pose})

    def _produce(self, skill: str, station: str, item: str) -> SkillResult:
        fail = self._at(station, skill) or self._hand_empty(skill)
        if fail:
            return fail
        name = None
        for attempt in range(PRODUCE_TRIES):  # nothing came out: the station may be out for a moment
            pressed = self._press(skill, station)  # operate the machine / open the cabinet
            if not pressed.ok:
                return SkillResult(skill, False, f"cannot operate {station}: {pressed.reason}")
            name = self._new_item_at(station, item)
            if name is not None:
                break
        if name is None:
            return SkillResult(skill, False, f"no {item} seen at the {station} after operating it {PRODUCE_TRIES} times")
        got = self._reach_and_grasp(skill, name)
        if not got.ok:
            return got
        self.robot.held_notes["kind"] = item
        return SkillResult(skill, True, "", {"item": name})

    def _new_item_at(self, station: str, item: str, radius: float = 0.9) -> str | None:
        """The `item` the station just made: one labelled ``<item>_k`` seen next to the station."""
        e = self.memory.language.find(station)
        if e is None:
            return None
        best, best_d = None, radius
        for pitch, yaw in [(p, y) for y in (0.0, -0.5, 0.5) for p in HEAD_PITCHES]:
            for name, pts in seen_with_prefix(self.robot, head_look(self.robot, self.memory, pitch, yaw), (f"{item}_",)).items():
                if not name[len(item) + 1:].isdigit():  # coffee_3, not coffee_machine
                    continue
                d = math.hypot(pts[:, 0].mean() - e.position[0], pts[:, 1].mean() - e.position[1])
                if d < best_d:
                    best, best_d = name, d
            if best is not None:
                return best
        return best

    def _take_tool(self, skill: str, station: str, tool: str) -> SkillResult:
        fail = self._at(station, skill) or self._hand_empty(skill)
        if fail:
            return fail
        got = self._reach_and_grasp(skill, tool, at_top=(tool == "mop"))
        if got.ok:
            self.robot.held_notes["kind"] = tool
        return got

    def _skill_put_back(self) -> SkillResult:
        grip = self.robot.grip
        if grip is None or self.held_item not in ("towel", "mop"):
            return SkillResult("put_back", False, "not holding a tool")
        station = "towel_rack" if self.held_item == "towel" else "mop_station"
        fail = self._at(station, "put_back")
        if fail:
            return fail
        res = self.robot.reach(self.robot.held_notes["took_from"], arm=grip.arm)
        if not res.ok:
            return SkillResult("put_back", False, res.reason)
        hung = self.robot.hang_up()
        if not hung.ok:
            return SkillResult("put_back", False, hung.reason)
        self._rest()
        return SkillResult("put_back", True, "", {"tool": grip.name})

    def _skill_place(self, target: str) -> SkillResult:
        fail = self._at(target, "place")
        if fail:
            return fail
        grip = self.robot.grip
        if grip is None or self.held_item not in PRODUCERS_ITEMS:
            return SkillResult("place", False, "not holding an item to serve")
        e = self.memory.language.find(target)
        res, tried = None, []
        for stance in range(PLACE_STANCES):
            if stance:  # nothing free within reach from here: step in closer, then try another side
                tried.append((*self.robot.pose[:2], 0.7))
                self._rest()
                if not self.nav.move_to(target, reach=PLACE_REACH_M, avoid=list(tried) if stance > 1 else None).ok:
                    break
            pts, obs = locate(self.robot, self.memory, target)
            if pts is None:
                res = res or SkillResult("place", False, f"cannot see {target}")
                continue
            top = float(np.percentile(pts[:, 2], 95))
            clutter = self._clutter_on(e, top, obs)  # cups, plates, served items: do not set the item on them
            spots, foot = self._free_spots(e, clutter), self._held_footprint()
            if foot is not None:  # where all of the held item rests on free top (from the last stance: or nearly)
                spots = _by_fit(e, clutter, spots, foot, self.robot.pose[:2], everything=stance == PLACE_STANCES - 1)
            for p in spots[:40]:
                res = self.robot.reach(np.array([p[0], p[1], top + self.hangs_below + 0.03]), arm=grip.arm)
                if res.ok:
                    break
            if res is not None and res.ok:
                break
        if res is None:
            return SkillResult("place", False, f"no free spot on {target}")
        if not res.ok:
            return SkillResult("place", False, res.reason)
        name = grip.name
        self.robot.release()
        self._rest()
        where = self._seen_on_table(name, e, top)
        if where is None:
            return SkillResult("place", False, f"after letting go, {name} is not seen on {target}")
        return SkillResult("place", True, "", {"item": name, "at": where})

    def _clutter_on(self, e, top: float, obs) -> np.ndarray:
        """Floor-plane points of what stands on the table of entry `e`: seen from here with the head
        looking down in several directions, and where MEM remembers things standing on it (what was
        served there before may be out of view now)."""
        parts = [_things_on(obs, e, top)]
        for pitch in HEAD_PITCHES[1::2][:2]:
            for yaw in (0.0, 0.5, -0.5):
                parts.append(_things_on(head_look(self.robot, self.memory, pitch, yaw), e, top))
        hx, hy = e.size[0] / 2, e.size[1] / 2
        for m in self.memory.language.entries():
            if m.name == e.name or m.name == self.holding:
                continue
            x, y, z = (float(v) for v in m.position[:3])
            if abs(x - e.position[0]) <= hx and abs(y - e.position[1]) <= hy and top - 0.02 <= z <= top + 0.4:
                parts.append(np.array([[x, y]]))
        pts = np.concatenate(parts)
        return np.unique(np.round(pts / 0.01), axis=0) * 0.01 if len(pts) else pts  # one point per square cm

    def _seen_on_table(self, name: str, e, top: float):
        """Where `name` is seen resting on the table of entry `e` (its top at `top`), or None."""
        pts, _ = locate(self.robot, self.memory, name)
        if pts is None:
            return None
        c = (pts.min(axis=0) + pts.max(axis=0)) / 2
        # resting on the top: its lowest seen point near the top, or (seen only from above) its highest
        # point no higher than a served item stands (an item on another item stands higher)
        low, high = float(pts[:, 2].min()), float(pts[:, 2].max())
        on = (abs(c[0] - e.position[0]) <= e.size[0] / 2 + 0.02 and abs(c[1] - e.position[1]) <= e.size[1] / 2 + 0.02
              and (top - 0.04 <= low <= top + 0.08 or top + 0.03 <= high <= top + 0.16))
        return c.tolist() if on else None

    def _clean(self, skill: str, target: str, tool: str, prefixes: tuple, spacing: float) -> SkillResult:
        """Stroke the held tool over every mess seen at `target` until none is seen any more."""
        fail = self._at(target, skill)
        if fail:
            return fail
        grip = self.robot.grip
        if grip is None or self.held_item != tool:
            return SkillResult(skill, False, f"not holding {tool}")
        e = self.memory.language.find(target)
        near = self._mess_near(e, prefixes)
        looked = [self.robot.pose[:2]]
        apart = 0.5 * (e.size[0] + e.size[1]) + 0.4  # the next look stands this far from every earlier one
        while not near and len(looked) <= CLEAN_LOOK_STANCES:  # walk round the table (a guest or chair may hide it)
            if not self.nav.move_to(target, avoid=[(x, y, apart) for x, y in looked]).ok:
                break
            looked.append(self.robot.pose[:2])
            near = self._mess_near(e, prefixes)
        if not near:  # looked from round the table and saw no mess: it is clean already (the report was wrong)
            return SkillResult(skill, True, "", {"removed": [], "note": f"no mess seen at {target}",
                                                 "looked_from": len(looked)})
        removed, left, unsure = [], [], []
        for name, pts in near.items():
            gone, spots = False, []
            for attempt in range(CLEAN_PASSES):  # further passes from other standing spots
                if attempt or _distance(self.robot.pose, pts) > 0.6:
                    res = None
                    avoid = (*spots[-1], 0.35) if spots else None
                    for reach in (0.3, 0.45, 0.6):  # as close as the room allows
                        res = self.nav.move_to(name, reach=reach, footprint=footprint(pts), avoid=avoid)
                        if res.ok:
                            break
                    if not res.ok:
                        break
                spots.append(self.robot.pose[:2])
                self._strokes(self._mess_extent(name, pts), grip.arm, spacing)
                self._rest()
                still, gone = self._after_pass(name, pts)
                if gone:  # its place was in view and it is not there: memory forgets it
                    self.memory.language.forget(name)
                    break
                if still is None:  # its place could not be seen: nothing to tell
                    break
                pts = still
            (removed if gone else unsure if still is None else left).append(name)
        if left or unsure:
            why = ([f"still seen at {target} after cleaning: {', '.join(left)}"] if left else []) + (
                [f"cannot see whether {', '.join(unsure)} is gone (its place is out of view)"] if unsure else [])
            return SkillResult(skill, False, "; ".join(why), {"removed": removed})
        return SkillResult(skill, True, "", {"removed": removed})

    def _after_pass(self, name: str, pts: np.ndarray) -> tuple[np.ndarray | None, bool]:
        """Look where `name` was after a cleaning pass: ``(its points, False)`` while it is seen, ``(None, True)``
        when its place was in view (`GONE_SHARE` of its last points, not hidden) and it was not, ``(None, False)``
        when its place could not be seen, from here nor after stepping back (the robot may stand over it)."""
        c = pts.mean(axis=0)
        for step_back in (False, True):
            if step_back and not self.nav.move_to(name, reach=VIEW_BACK_M + 0.5, footprint=footprint(pts),
                                                  avoid=(float(c[0]), float(c[1]), VIEW_BACK_M)).ok:
                break
            share = 0.0
            for obs in self._looks_toward(c):
                found = seen_with_prefix(self.robot, obs, (name,))
                if name in found:
                    return found[name], False
                share = max(share, in_view_share(obs, pts))
            if share >= GONE_SHARE:
                return None, True
        return None, False

    def _seen_at(self, name: str, pts: np.ndarray) -> dict:
        """Look where `name` was seen (the head aimed at it, three pitches round it): ``{name: points}`` if it
        is still there, ``{}`` if not."""
        for obs in self._looks_toward(pts.mean(axis=0)):
            found = seen_with_prefix(self.robot, obs, (name,))
            if name in found:
                return {name: found[name]}
        return {}

    def _looks_toward(self, c):
        """Head views aimed at the world point `c`, at three pitches round it (made one at a time)."""
        x, y, _ = self.robot.pose
        rel = bearing(self.robot.pose, c)
        dist = max(math.hypot(c[0] - x, c[1] - y), 0.1)
        pitch = math.atan2(HEAD_HEIGHT_M - float(c[2]), dist)
        for dp in (0.0, -0.25, 0.25):
            yield head_look(self.robot, self.memory, float(np.clip(pitch + dp, -0.5, 0.8)), float(np.clip(rel, -1.4, 1.4)))

    def _mess_extent(self, name: str, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The mess's extent: what is seen now and what MEM has seen of it from other views."""
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        e = self.memory.language.find(name)
        if e is not None:
            c, h = np.asarray(e.position, dtype=float), np.asarray(e.size, dtype=float) / 2
            lo, hi = np.minimum(lo, c - h), np.maximum(hi, c + h)
        return lo, hi

    def _strokes(self, extent, arm: str, spacing: float) -> int:
        """Sweep the held tool over a mess's extent ``(lo, hi)``, row by row; returns the strokes made."""
        lo, hi = extent
        z = float(hi[2]) + self.hangs_below
        xs = np.arange(lo[0], hi[0] + spacing / 2, spacing) if hi[0] - lo[0] > spacing else np.array([(lo[0] + hi[0]) / 2])
        ys = np.arange(lo[1], hi[1] + spacing / 2, spacing) if hi[1] - lo[1] > spacing else np.array([(lo[1] + hi[1]) / 2])
        made = 0
        for k, y in enumerate(ys):
            for x in (xs if k % 2 == 0 else xs[::-1]):
                if self.robot.reach(np.array([x, y, z]), arm=arm).ok:
                    made += 1
        return made

    def _held_footprint(self) -> np.ndarray | None:
        """Floor-plane points of the held item relative to the palm now, or None: as the head camera
        saw it when the hand took it, turned with the base since (the camera filters out what the
        hand holds, as it does the robot's own body)."""
        rel = self.robot.held_notes.get("footprint")
        return None if rel is None else _turn(np.asarray(rel), self.robot.pose[2])

    def _free_spots(self, e, clutter: np.ndarray, inset: float = 0.13, edge: float = 0.07,
                    clearance: float = 0.12) -> list:
        """Points of the remembered table top where an item can go, best first.

        Points clear of what stands on it (`clearance`) and `inset` in from the edge, nearest the
        robot first; then clear points nearer the edge (down to `edge`); on a crowded table, the
        least crowded points (largest distance to anything seen on the top).
        """
        hx, hy = max(e.size[0] / 2 - edge, 0.0), max(e.size[1] / 2 - edge, 0.0)
        xs = np.linspace(e.position[0] - hx, e.position[0] + hx, max(2, int(2 * hx / 0.04) + 1))
        ys = np.linspace(e.position[1] - hy, e.position[1] + hy, max(2, int(2 * hy / 0.04) + 1))
        grid = np.array([(x, y) for x in xs for y in ys])
        rx, ry, _ = self.robot.pose
        near = np.hypot(grid[:, 0] - rx, grid[:, 1] - ry)
        inner = ((np.abs(grid[:, 0] - e.position[0]) <= e.size[0] / 2 - inset)
                 & (np.abs(grid[:, 1] - e.position[1]) <= e.size[1] / 2 - inset))
        if len(clutter):
            d = np.min(np.hypot(grid[:, None, 0] - clutter[None, :, 0], grid[:, None, 1] - clutter[None, :, 1]), axis=1)
        else:
            d = np.full(len(grid), np.inf)
        clear = d >= clearance
        out = []
        roomy = ~clear & (d >= MIN_GAP_M)
        for reach in (near <= ARM_REACH_XY_M, near > ARM_REACH_XY_M):  # what the arm can reach from here first
            for keep in (clear & inner & reach, clear & ~inner & reach):
                out += list(grid[keep][np.argsort(near[keep])])
            rest = roomy & reach
            out += list(grid[rest][np.argsort(-d[rest] + 0.25 * near[rest])])  # crowded: the least crowded spots
        rest = ~clear & ~roomy
        out += list(grid[rest][np.argsort(-d[rest] + 0.25 * near[rest])])
        return out

    def _mess_near(self, entry, prefixes) -> dict:
        """Messes (names starting with `prefixes`) seen from here within `NEAR_TABLE_M` of table `entry`: in the
        usual looks ahead, and where MEM remembers one near it (the head aimed there: it may lie behind or beside
        the robot)."""

        def near(p) -> bool:
            return math.hypot(p[:, 0].mean() - entry.position[0], p[:, 1].mean() - entry.position[1]) < NEAR_TABLE_M

        found = {n: p for n, p in visible_names(self.robot, self.memory, prefixes).items() if near(p)}
        for m in list(self.memory.language.entries()):
            at = np.asarray(m.position[:3], dtype=float)[None, :]
            if m.name.startswith(prefixes) and m.name not in found and near(at):
                found.update({n: p for n, p in self._seen_at(m.name, at).items() if near(p)})
        return found

    def _skill_wipe_table(self, target: str) -> SkillResult:
        return self._clean("wipe_table", target, "towel", ("dirt_",), TOWEL_SPACING)

    def _skill_mop_floor(self, target: str) -> SkillResult:
        return self._clean("mop_floor", target, "mop", ("spill_", "garbage_"), MOP_SPACING)

    def _skill_control_ac(self, action: str) -> SkillResult:
        fail = self._at("ac_panel", "control_ac")
        if fail:
            return fail
        obs, head = self._look_at_panel()
        if obs is None:
            return SkillResult("control_ac", False, "cannot read the AC panel's display from here")
        ids = labels_in_view(self.robot, obs)
        buttons = {n: i for n, i in ids.items() if n.startswith("ac_button_")}
        if not buttons:
            return SkillResult("control_ac", False, "cannot see the AC panel's buttons")
        before = self._ac_seen(obs)
        presses = self.ac_guide(action, obs, buttons, ids["ac_display"], ids.get("ac_panel"))
        done = []
        for button in presses:
            pts = object_points(obs, buttons[button]) if button in buttons else None
            res = self._press("control_ac", button, pts)
            if not res.ok:
                return res
            done.append(button)
            obs = head_look(self.robot, self.memory, *head)
        after = self._ac_seen(obs)
        if after is None:
            obs, _ = self._look_at_panel()
            after = self._ac_seen(obs) if obs is not None else None
        data = {"pressed": done, "before": _ac_dict(before), "after": _ac_dict(after)}
        if after is None:
            return SkillResult("control_ac", False, "cannot read the AC panel's display after pressing", data)
        if not _ac_change_seen(action, before, after, done):
            return SkillResult("control_ac", False, f"the panel reads {_ac_text(after)} after pressing "
                               f"{', '.join(done) or 'nothing'} (it read {_ac_text(before)}): not {action}", data)
        return SkillResult("control_ac", True, "", data)

    def _look_at_panel(self):
        """Turn the head until the AC display is read and the buttons are in view: (that image, (pitch, yaw)),
        else the view with the display read and the most buttons, or (None, None)."""
        best, best_n = (None, None), -1
        for yaw in (0.0, 0.3, -0.3, 0.6, -0.6):
            for pitch in (0.25, 0.45, 0.0, 0.7):
                obs = head_look(self.robot, self.memory, pitch, yaw)
                if not self.memory.devices.seen_last("ac"):
                    continue
                n = sum(1 for name in labels_in_view(self.robot, obs) if name.startswith("ac_button_"))
                if n == len(AC_BUTTON_NAMES):
                    return obs, (pitch, yaw)
                if n > best_n:
                    best, best_n = (obs, (pitch, yaw)), n
        return best

    def _ac_seen(self, obs):
        """The AC reading taken from `obs`, the latest look (None when the display could not be read in it)."""
        dev = self.memory.devices
        return dev.ac if dev.seen_last("ac") else None

    def _switch(self, skill: str, station: str, part: str, device: str, state: str) -> SkillResult:
        fail = self._at(station, skill)
        if fail:
            return fail
        res = self._press(skill, station, part=part)
        if not res.ok:
            return res
        head_look(self.robot, self.memory)  # look at the effect: the room's light, the curtains if in view
        devices = self.memory.devices
        if not devices.seen_last(device) and device == "curtains":
            self._look_at_curtains()
        seen = getattr(devices, device) if devices.seen_last(device) else None
        if seen is not None and seen != state:
            return SkillResult(skill, False, f"pressed the {station} but the {device} still look {seen}", res.data)
        return SkillResult(skill, True, "", {**res.data, "seen": seen})

    def _look_at_curtains(self) -> None:
        """Turn the head to the remembered curtain panels within its reach, nearest first, until a view
        reads the curtains (the switch's wall may face away from the windows)."""
        x, y, _ = self.robot.pose
        panels = []
        for m in self.memory.language.entries():
            if m.name.startswith("curtain_"):
                c = np.asarray(m.position[:3], dtype=float)
                if abs(bearing(self.robot.pose, c)) <= CURTAIN_TURN_RAD:
                    panels.append((math.hypot(c[0] - x, c[1] - y), m.name, c))
        for _, _, c in sorted(panels, key=lambda t: t[:2])[:CURTAIN_LOOKS]:
            for _ in self._looks_toward(c):
                if self.memory.devices.seen_last("curtains"):
                    return

    def _skill_control_curtains(self, state: str) -> SkillResult:
        return self._switch("control_curtains", "curtains", "upper" if state == "open" else "lower", "curtains", state)

    def _skill_control_lights(self, state: str) -> SkillResult:
        return self._switch("control_lights", "light_switch", "upper" if state == "on" else "lower", "lights", state)

    def _skill_straighten_chair(self, target: str) -> SkillResult:
        """Put the chairs of `target` back on the cafe's standard seats, carrying each misplaced one.

        The chairs are the remembered ones standing round the table; where each stands now
        is what the head camera sees. The seats follow from the table's remembered footprint
        (`meia.control.chairs.seat_slots`). A chair is carried (suction on its back, the base
        moving and turning) and reported straight only when it is seen on its seat afterwards.
        """
        skill = "straighten_chair"
        fail = self._at(target, skill) or self._hand_empty(skill)
        if fail:
            return fail
        table = self.memory.language.find(target)
        names = self._chairs_around(table)
        if len(names) < 2:
            return SkillResult(skill, False, f"no chairs remembered round {target}")
        center = (float(table.position[0]), float(table.position[1]))
        poses, here, views = {}, self.robot.pose, self._sweep()
        for chair in names:
            if math.dist(self.robot.pose[:2], here[:2]) > 0.05 or abs(self.robot.pose[2] - here[2]) > 0.05:
                views, here = self._sweep(), self.robot.pose  # a look from elsewhere moved the robot
            seen = self._see_chair(chair, center, views)
            if seen is None:
                return SkillResult(skill, False, f"cannot see {chair} of {target} well enough to tell where it stands")
            poses[chair] = seen
        slots = seat_slots(center, table.size[:2], len(names))
        plan = assign_slots(poses, center, slots)
        moved, errors = [], {}
        for chair in sorted(plan, key=lambda n: math.dist(poses[n][:2], self.robot.pose[:2])):
            slot = plan[chair]
            if is_straight(poses[chair], slot):
                continue
            res = self._carry_chair(chair, poses[chair], slot, center)
            self._rest()
            if not res.ok:
                return SkillResult(skill, False, f"{chair}: {res.reason}", {"moved": moved})
            moved.append(chair)
            errors[chair] = res.data["error"]
        return SkillResult(skill, True, "", {"moved": moved, "errors": errors})

    def _chairs_around(self, table) -> list[str]:
        """Remembered chairs within `CHAIR_NEAR_M` of the table's footprint and nearer it than any other table."""
        tables = [e for e in self.memory.language.entries() if e.category == "table"]

        def gap(e, p):
            return math.hypot(max(abs(p[0] - e.position[0]) - e.size[0] / 2, 0.0),
                              max(abs(p[1] - e.position[1]) - e.size[1] / 2, 0.0))

        out = []
        for e in self.memory.language.entries():
            if e.category != "chair":
                continue
            g = gap(table, e.position)
            if g <= CHAIR_NEAR_M and all(gap(t, e.position) >= g for t in tables):
                out.append(e.name)
        return out

    def _find_turning(self, name: str):
        """Look for `name` with the head, turning the base round if it is not in front."""
        x, y, yaw = self.robot.pose
        for turn in (0.0, math.pi / 2, -math.pi / 2, math.pi):
            self.robot.turn_to(yaw + turn)
            pts, _ = locate(self.robot, self.memory, name, yaws=CHAIR_YAWS)
            if pts is not None:
                return pts
        self.robot.turn_to(yaw)
        return None

    def _sweep(self) -> list:
        """Head images in every chair-finding head pose from where the robot stands (each also feeds MEM)."""
        return [head_look(self.robot, self.memory, pitch, yaw) for yaw in CHAIR_YAWS for pitch in HEAD_PITCHES[:2]]

    def _chair_points(self, chair: str, views=None):
        """The chair's points in every image of a sweep from where the robot stands, merged (the chair stands still)."""
        views = self._sweep() if views is None else views
        entry = self.memory.language.find(chair)
        found = [] if entry is None else [p for p in (object_points(o, entry.id) for o in views) if p is not None]
        return np.concatenate(found) if found else None

    def _see_chair(self, chair: str, center, views=None):
        """The chair's (x, y, yaw) from a view that shows its back whole, or None.

        First from where the robot stands (in `views`, a sweep made here, when given; else
        turning round if it is not in front); when the back is hidden or cut off, from
        viewpoints on the side of the chair away from the table, facing it.
        """
        merged = None if views is None else self._chair_points(chair, views)
        if view_shows_chair(merged):
            return chair_pose(merged, self.robot.pose[:2], center)
        pts = merged if merged is not None else self._find_turning(chair)
        if pts is None:
            return None
        if merged is None:
            merged = self._chair_points(chair)
            if view_shows_chair(merged):
                return chair_pose(merged, self.robot.pose[:2], center)
        rough = (merged if merged is not None else pts)[:, :2].mean(axis=0)
        away = rough - np.asarray(center, dtype=float)
        base = math.atan2(away[1], away[0])
        for dist in CHAIR_VIEW_M:
            for turn in CHAIR_VIEW_TURNS:
                a = base + turn
                vx, vy = rough[0] + dist * math.cos(a), rough[1] + dist * math.sin(a)
                if not self.nav.go_to(float(vx), float(vy), a + math.pi).ok:
                    continue
                self.robot.turn_to(math.atan2(rough[1] - self.robot.pose[1], rough[0] - self.robot.pose[0]))
                merged = self._chair_points(chair)
                if view_shows_chair(merged):
                    return chair_pose(merged, self.robot.pose[:2], center)
        return None

    def _carry_chair(self, chair: str, pose, slot, center, attempts: int = 4) -> SkillResult:
        """Walk behind the chair, hold its back by suction, carry it onto `slot`, let go, look again."""
        skill = "straighten_chair"
        res = SkillResult(skill, False, "not tried")
        for _ in range(attempts):
            res = self._grip_chair(chair, pose, center)
            if not res.ok:
                return res
            pose = res.data["pose"]
            start = self.robot.pose
            carried = True
            for t in (0.25, 0.5, 0.75, 1.0):
                x, y, yaw = carry_pose(start, pose, slot, t)
                step = self.robot.shift(x, y, yaw, free_near_start=0.15)
                if not step.ok:
                    carried = False
                    break
            self.robot.release()
            self.nav.mark_been(*self.robot.pose[:2])
            # step back, away from the chair, and look at it again
            x, y, yaw = self.robot.pose
            self.robot.shift(x - 0.35 * math.cos(yaw), y - 0.35 * math.sin(yaw), yaw, free_near_start=0.4)
            self.nav.mark_been(*self.robot.pose[:2])
            self._rest()
            seen = self._see_chair(chair, center)
            if seen is None:
                return SkillResult(skill, False, f"cannot see {chair} well after moving it")
            pose = seen
            dm, dr = pose_error(seen, slot)
            if is_straight(seen, slot, VERIFY_M, VERIFY_RAD):
                return SkillResult(skill, True, "", {"pose": seen, "error": (round(dm, 3), round(dr, 3))})
            res = SkillResult(skill, False, (f"{chair} still {dm:.2f} m / {dr:.2f} rad off its seat"
                                             + ("" if carried else " (the base touched something on the way)")))
        return res

    def _grip_chair(self, chair: str, pose, center) -> SkillResult:
        """Stand behind `chair` (seen at `pose`), facing its back, and hold the back by suction."""
        skill = "straighten_chair"
        reason = ""
        for attempt in range(3):
            x, y, yaw = pose
            nav = None
            if attempt == 0:  # behind the chair's back, or a little round it
                for off in (0.0, 0.5, -0.5, 0.9, -0.9):
                    f = np.array([math.cos(yaw + off), math.sin(yaw + off)])
                    near = np.array([x, y]) - f * (CHAIR_STAND_M + 0.3)
                    nav = self.nav.go_to(float(near[0]), float(near[1]), yaw + off)
                    if nav.ok:
                        break
            else:  # a spot beside the chair on the map, however it faces, as close as the map allows
                for reach in (0.3, 0.45, 0.6):
                    nav = self.nav.move_to(chair, reach=reach, footprint=(x, y, 0.25, 0.25))
                    if nav.ok:
                        break
            if not nav.ok:
                reason = nav.reason
                continue
            rx, ry, ryaw = self.robot.pose
            if attempt == 0:
                behind = np.array([x, y]) - np.array([math.cos(ryaw), math.sin(ryaw)]) * CHAIR_STAND_M
                self.robot.shift(float(behind[0]), float(behind[1]), ryaw)
            else:
                self.robot.turn_to(math.atan2(y - ry, x - rx))
            pts, _ = locate(self.robot, self.memory, chair, yaws=CHAIR_YAWS)
            if pts is None:
                reason = f"cannot see {chair} beside it"
                continue
            merged = self._chair_points(chair)
            if view_shows_chair(merged):  # close up the back may be cut off: then the last good view stands
                pose = chair_pose(merged, self.robot.pose[:2], center)
            back = pts[(pts[:, 2] > 0.75) & (pts[:, 2] < 0.93)]
            cands = []
            if len(back):
                cands.append(np.median(back, axis=0))
                rx, ry, _ = self.robot.pose
                order = np.argsort(np.hypot(back[:, 0] - rx, back[:, 1] - ry))
                cands += [back[k] for k in order[:: max(1, len(order) // 5)][:4]]
            order = np.argsort(np.hypot(pts[:, 0] - self.robot.pose[0], pts[:, 1] - self.robot.pose[1]))
            cands += [np.array([pts[k, 0], pts[k, 1], float(np.clip(pts[k, 2], 0.5, 0.9))]) for k in order[:: max(1, len(order) // 20)][:4]]
            for p in cands:
                r, arm = self._reach(p)
                if r.ok:
                    g = self.robot.grasp(chair, arm=arm, mode="suction")
                    if g.ok:
                        return SkillResult(skill, True, "", {"pose": pose, "arm": arm})
                    reason = g.reason
                else:
                    reason = r.reason
            self._rest()
        return SkillResult(skill, False, f"cannot take hold of {chair}: {reason}")

    def _skill_say(self, text: str) -> SkillResult:
        res = self.robot.say(text)
        return SkillResult("say", res.ok, res.reason)


PRODUCERS_ITEMS = tuple(item for _, item in PRODUCERS.values())


def footprint(pts: np.ndarray) -> tuple[float, float, float, float]:
    """``(cx, cy, half_x, half_y)`` of seen points on the floor plane."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, max((hi[0] - lo[0]) / 2, 0.05), max((hi[1] - lo[1]) / 2, 0.05))


def _things_on(obs, e, top: float) -> np.ndarray:
    """Floor-plane points of whatever stands on a table top (seen in `obs`), from depth alone."""
    from meia.perception.transforms import pixel_to_world, valid_depth_mask

    ok = valid_depth_mask(obs.depth, 6.0)
    jj, ii = np.nonzero(ok)
    if len(ii) == 0:
        return np.zeros((0, 2))
    p = pixel_to_world(ii.astype(float), jj.astype(float), obs.depth[jj, ii].astype(float), obs)
    inside = (np.abs(p[:, 0] - e.position[0]) <= e.size[0] / 2) & (np.abs(p[:, 1] - e.position[1]) <= e.size[1] / 2)
    above = (p[:, 2] > top + 0.01) & (p[:, 2] < top + 0.4)
    return p[inside & above, :2]


def _by_fit(e, clutter: np.ndarray, spots: list, foot: np.ndarray, base, everything: bool) -> list:
    """The palm spots (in their order) where the held item, `foot` its floor-plane points round the palm,
    rests wholly on the top of table entry `e`, `PLACE_GAP_M` clear of its edges and of `clutter`. With
    `everything`, the others follow: those clear of the edges touching something, least first, then the
    rest, least over the edge first; each kind within the arm's reach of `base` (x, y) before the rest."""
    if not spots:
        return []
    pts = np.asarray(spots, dtype=float)[:, None, :] + foot[None, :, :]
    edge = np.minimum(e.size[0] / 2 - np.abs(pts[..., 0] - e.position[0]),
                      e.size[1] / 2 - np.abs(pts[..., 1] - e.position[1])).min(axis=1)
    if len(clutter):
        from scipy.spatial import cKDTree  # noqa: PLC0415

        clear = cKDTree(clutter).query(pts.reshape(-1, 2))[0].reshape(len(spots), -1).min(axis=1)
    else:
        clear = np.full(len(spots), np.inf)
    on_top = edge >= PLACE_GAP_M
    fit = on_top & (clear >= PLACE_GAP_M)
    if not everything:
        return [spots[k] for k in np.flatnonzero(fit)]
    xy = np.asarray(spots, dtype=float)
    near = np.hypot(xy[:, 0] - base[0], xy[:, 1] - base[1]) <= ARM_REACH_XY_M
    touching, over = on_top & ~fit, ~on_top
    order = []
    for reach in (near, ~near):
        order += list(np.flatnonzero(fit & reach))
        k = np.flatnonzero(touching & reach)
        order += list(k[np.argsort(-clear[k], kind="stable")])
        k = np.flatnonzero(over & reach)
        order += list(k[np.argsort(-edge[k], kind="stable")])
    return [spots[k] for k in order]


def _turn(xy: np.ndarray, angle: float) -> np.ndarray:
    """Floor-plane points `xy` (N, 2) turned by `angle` radians about the origin."""
    c, s = math.cos(angle), math.sin(angle)
    return xy @ np.array([[c, s], [-s, c]])


def _on_border(obs, oid: int) -> bool:
    """Whether object `oid`'s pixels reach the edge of the image (the view cuts it)."""
    m = obs.segmentation == oid
    return bool(m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())


def _distance(pose, pts: np.ndarray) -> float:
    return float(np.min(np.hypot(pts[:, 0] - pose[0], pts[:, 1] - pose[1])))


def _ac_dict(r):
    return None if r is None else {"power": r.power, "temperature": r.temperature}


def _ac_text(r) -> str:
    return "off" if r.power == "off" else f"on at {r.temperature}"


def _bad_arguments(spec, args) -> str:
    """Why `args` do not fit the skill's spec (missing, unexpected, or a choice not offered), or ''."""
    names = [p.name for p in spec.params]
    if not isinstance(args, dict):
        return f"arguments must be a mapping, got {type(args).__name__}"
    extra = sorted(set(args) - set(names))
    if extra:
        return f"{spec.name} takes no argument {', '.join(map(repr, extra))}"
    for p in spec.params:
        if p.name not in args:
            return f"{spec.name} needs {p.name!r}"
        if p.kind == "choice" and args[p.name] not in p.choices:
            return f"{p.name} must be one of {'/'.join(p.choices)}, got {args[p.name]!r}"
    return ""


def _ac_change_seen(action: str, before, after, pressed=()) -> bool:
    """Does the panel, read before and after pressing, show the asked change? (A unit that was off
    shows no set point: then it must be on now and the set-point button must have been pressed.)"""
    if action in ("on", "off"):
        return after.power == action
    if after.power != "on" or after.temperature is None:
        return False
    if before.temperature is None:
        return AC_BUTTONS[action] in pressed
    return after.temperature < before.temperature if action == "cooler" else after.temperature > before.temperature


def display_is_off(obs, display_id: int, panel_id: int | None = None) -> bool:
    """Read the AC's state from the panel image: a dark display means the unit is off.

    The display's brightness is compared with the panel plate around it, so that the
    reading holds with the room lights on or off.
    """
    if obs.segmentation is None:
        return False
    mask = obs.segmentation == display_id
    if mask.sum() < 5:
        return False
    display = float(obs.rgb[mask].astype(float).mean())
    plate = obs.segmentation == panel_id if panel_id is not None else None
    if plate is not None and plate.sum() >= 5:
        return display < 0.25 * float(obs.rgb[plate].astype(float).mean())
    return display < 40.0


def default_ac_guide(action: str, obs, buttons: dict, display_id: int, panel_id: int | None = None) -> list[str]:
    """The built-in AC-panel guidance: which buttons to press for `action`, from the image."""
    off = display_is_off(obs, display_id, panel_id)
    if action == "on":
        return [AC_BUTTONS["power"]] if off else []
    if action == "off":
        return [] if off else [AC_BUTTONS["power"]]
    return ([AC_BUTTONS["power"]] if off else []) + [AC_BUTTONS[action]]


def _attach_builtins() -> None:
    """The built-in skills' executions, attached to the domain's specs in the registry."""
    from functools import partial  # noqa: PLC0415

    from meia.control.registry import register_physical  # noqa: PLC0415
    from meia.domain import SKILL_NAMES  # noqa: PLC0415

    for name in SKILL_NAMES:
        if name in PRODUCERS:
            run = partial(_run_produce, spec=PRODUCERS[name], name=name)
        elif name in TOOLS:
            run = partial(_run_tool, spec=TOOLS[name], name=name)
        else:
            run = getattr(SkillRunner, f"_skill_{name}")
        register_physical(name, run)


def _run_produce(runner: SkillRunner, *, spec, name) -> SkillResult:
    return runner._produce(name, *spec)


def _run_tool(runner: SkillRunner, *, spec, name) -> SkillResult:
    return runner._take_tool(name, *spec)


_attach_builtins()
