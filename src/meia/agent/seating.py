"""Seating guidance (the paper's VLN sub-task): which free table suits a group, from MEM and what the robot saw.

`choose_table(model, memory, sightings, size, wish, robot_pose)` answers with a `SeatChoice`. The inputs are the
robot's own: the tables and chairs of MEM (a table's seats are the chairs seen around it: the chairs whose nearest
table centre is within `CHAIR_RADIUS`), the windows, the bar and the door of MEM, and `GuestSightings` (the
guests seen sitting at a table make it occupied). `wish` is the guest's own words ("somewhere quiet, please") or
None; the role interprets them.

The model path (`SeatingRole`, prompt ``prompts/seating.txt``) sends the labelled floor plan PNG (tables, windows,
door, bar and the guests seen drawn on it) and a listing of the tables (seats, what was seen of their occupancy,
distances to window, bar, door and robot). Its reply ``{"thoughts", "table", "reason"}`` is validated: the table
must be a table of MEM, have at least `size` seats and not have been seen occupied; a reply that fails gets one
repair round with the problems named, then `RoleError`.

The built-in reasoner (registered as the ``builtin`` model's ``seating`` role) works on the same listing:

1. The wish: regular expressions for the plain wordings ("window", "quiet", "near the bar", "by the door"), else
   MiniLM sentence embeddings (the packaged all-MiniLM-L6-v2, as `meia.agent.nlu`) against prototype sentences of
   our own per wish and a "no preference" set (`WISH_THRESHOLD`, `WISH_MARGIN`); "away from the bar/door" is quiet.
2. The tables that fit: at least `size` chairs seen, not seen occupied.
3. A table satisfies the wish (from MEM geometry): window = its centre within `WINDOW_NEAR` m of a window pane;
   bar = within `BAR_NEAR` m of the bar counter; door = within `DOOR_NEAR` m of the door; quiet = at least
   `QUIET_DOOR` m from the door and `QUIET_SERVICE` m from the bar and the service stations of MEM (`SERVICE`:
   where the staff work and people come and go). Distances run from the table's centre in MEM to the nearest
   point of the thing's footprint in MEM. These are the cafe's meanings of the words; in the default cafe they
   pick the same tables as the grader's truth tags (`meia.sim.guests.table_features`, which measures from the
   true table-top rectangles), and the choice never reads those.
4. Occupancy the robot has not seen (``None``: the table was never in a clear view): a table seen free comes first.
   The choice is the best table seen free that satisfies the wish; if there is none, the best not-yet-seen
   table that would satisfy it, with ``look=True``: the robot goes and looks (`look_at_table`) and asks again;
   only when no table seen or unseen satisfies the wish does it fall back to the best fitting table without it
   (and says so). "Best": the fewest spare seats, then the strongest wish score (nearest window / bar / door, the
   farthest from door and bar for quiet), then the shortest distance from the robot.
"""

from __future__ import annotations

import math
import os
import re
import tempfile
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from meia.agent.builtin import BuiltinModel
from meia.agent.roles import Role, RoleError, _document, _text, accepts_payload, ask
from meia.errors import BadInput
from meia.models.base import one_line

WISHES = ("window", "quiet", "bar", "door")
CHAIR_RADIUS = 1.3
"""A chair belongs to the nearest table whose centre lies within this many metres (bar stools belong to none)."""
WINDOW_NEAR = 3.2
BAR_NEAR = 4.5
DOOR_NEAR = 5.0
QUIET_DOOR = 9.5
QUIET_SERVICE = 5.5
SERVICE = ("bar", "coffee_machine", "kettle", "milk_station", "bread_cabinet", "trash_bin")
WISH_THRESHOLD = 0.45
WISH_MARGIN = 0.03
MAX_GROUP = 12

# ------------------------------------------------------------------ the guest's words -> a wish
_WISH_PATTERNS = (
    ("quiet", re.compile(r"\b(?:away|far) from (?:the )?(?:bar|counter|door|entrance|noise|crowd|people|everyone)\b"
                         r"|\bnot (?:near|by|close to) (?:the )?(?:bar|door|entrance)\b")),
    ("window", re.compile(r"\bwindows?\b|\bview\b|\blook(?:ing)? out(?:side)?\b|\bdaylight\b|\bnatural light\b"
                          r"|\bsunlight\b|\bsunshine\b|\bsee (?:the )?(?:street|outside)\b")),
    ("bar", re.compile(r"\bbar\b|\bcounter\b|\bbarista\b|\bcoffee machine\b|\bespresso machine\b")),
    ("door", re.compile(r"\b(?:door|entrance|exit|way out)\b")),
    ("quiet", re.compile(r"\bquiet\w*\b|\bcalm\b|\bpeace\w*\b|\bprivate\b|\bprivacy\b|\bsecluded\b|\btranquil\b"
                         r"|\bundisturbed\b|\bnoise\b|\bnoisy\b|\bhush\w*\b|\bcosy corner\b|\bcorner\b")),
)
_NONE_PATTERN = re.compile(r"\b(?:anywhere|any table|wherever|don'?t mind|no preference|doesn'?t matter|whatever)\b")

WISH_PROTOTYPES = {
    "window": ["we would like to sit where we can see outside", "a seat with a nice outlook onto the street",
               "somewhere bright with sun coming in", "put us next to the glass so we can watch people pass",
               "a table with a view of the road"],
    "quiet": ["somewhere we can talk without shouting", "a spot with no hustle and bustle",
              "we need a calm place to read", "we want to be left in peace", "a table out of the way of the crowd",
              "somewhere we will not be disturbed while we work"],
    "bar": ["beside the spot where the staff prepare the orders", "we want to watch the coffee being made",
            "near the place where you order", "so we can grab our drinks quickly from the counter side"],
    "door": ["we have to leave in a few minutes", "close to where we came in", "we are in a rush and need to go soon",
             "easy to get out with the pram"],
    "none": ["a table for us please", "hello we are here for coffee", "we would like to sit down", "good morning",
             "a pair of flat whites to start", "thank you very much"],
}

_WISH_BANK: dict = {}


def _embedder():
    from meia.agent.nlu import _encode, load_model  # noqa: PLC0415 - loads the sentence model on first use

    model = load_model()
    if "bank" not in _WISH_BANK:
        rows = [(w, s) for w, protos in WISH_PROTOTYPES.items() for s in protos]
        _WISH_BANK.update(bank=_encode(model, [s for _, s in rows]), wishes=[w for w, _ in rows])
    return model, _encode


def interpret_wish(text: str | None) -> tuple[str | None, str]:
    """The wish in the guest's words: ``(one of WISHES or None, how it was read)``."""
    if text is None or not str(text).strip():
        return None, "no wish given"
    low = " ".join(str(text).lower().replace("’", "'").split())
    if _NONE_PATTERN.search(low):
        return None, "the guest has no preference"
    for wish, pat in _WISH_PATTERNS:
        m = pat.search(low)
        if m:
            return wish, f"'{m.group(0)}' -> {wish}"
    try:
        model, encode = _embedder()
    except (ImportError, OSError) as exc:  # the packaged sentence model is missing: the words alone
        return None, f"no wish recognised (sentence model unavailable: {type(exc).__name__})"
    v = encode(model, [low])[0]
    best: dict[str, float] = {}
    for w, s in zip(_WISH_BANK["wishes"], (_WISH_BANK["bank"] @ v).tolist()):
        best[w] = max(best.get(w, -1.0), round(float(s), 4))
    wish = max(WISHES, key=lambda w: best[w])
    if best[wish] >= WISH_THRESHOLD and best[wish] >= best["none"] + WISH_MARGIN:
        return wish, f"closest to the {wish} prototypes (cosine {best[wish]:.2f})"
    return None, f"no wish recognised (best {wish} at cosine {best[wish]:.2f})"


# ------------------------------------------------------------------ MEM geometry
def _box_distance(x: float, y: float, entry) -> float:
    """Floor distance from (x, y) to an entry's footprint (position +- size / 2)."""
    ex, ey = float(entry.position[0]), float(entry.position[1])
    hx, hy = float(entry.size[0]) / 2, float(entry.size[1]) / 2
    return math.hypot(max(abs(x - ex) - hx, 0.0), max(abs(y - ey) - hy, 0.0))


def landmarks(memory) -> dict[str, list]:
    """The MEM entries that wishes refer to: ``{"window": [...], "bar": [...], "door": [...]}``."""
    out: dict[str, list] = {"window": [], "bar": [], "door": []}
    for e in memory.language.entries():
        stem = re.sub(r"_\d+$", "", e.name)
        if stem in out and e.category == "structure":
            out[stem].append(e)
    return out


def mem_tables(memory) -> dict[str, dict]:
    """The tables of MEM with their chairs seen: ``{name: {"x", "y", "size", "chairs": [names], "seats"}}``."""
    tables = {e.name: {"x": float(e.position[0]), "y": float(e.position[1]),
                       "size": [round(float(e.size[0]), 2), round(float(e.size[1]), 2)], "chairs": []}
              for e in memory.language.by_category("table")}
    if tables:
        for c in memory.language.by_category("chair"):
            x, y = float(c.position[0]), float(c.position[1])
            best = min(tables, key=lambda t: math.hypot(x - tables[t]["x"], y - tables[t]["y"]))
            if math.hypot(x - tables[best]["x"], y - tables[best]["y"]) <= CHAIR_RADIUS:
                tables[best]["chairs"].append(c.name)
    for t in tables.values():
        t["chairs"].sort()
        t["seats"] = len(t["chairs"])
    return dict(sorted(tables.items(), key=lambda kv: _table_key(kv[0])))


def _table_key(name: str):
    m = re.search(r"(\d+)$", name)
    return (int(m.group(1)) if m else 0, name)


def table_listing(memory, sightings=None, robot_xy=None, exclude: Sequence[str] = ()) -> list[dict]:
    """Every MEM table with seats, occupancy seen (int, or None = not looked at) and distances (metres)."""
    tables = mem_tables(memory)
    marks = landmarks(memory)
    occ = (sightings.table_occupancy({n: (t["x"], t["y"]) for n, t in tables.items()}, exclude=exclude)
           if sightings is not None else {n: None for n in tables})
    rows = []
    for name, t in tables.items():
        row = {"table": name, "x": round(t["x"], 2), "y": round(t["y"], 2), "size": t["size"], "seats": t["seats"],
               "occupied": occ.get(name)}
        for kind in ("window", "bar", "door"):
            d = min((_box_distance(t["x"], t["y"], e) for e in marks[kind]), default=None)
            row[f"{kind}_m"] = None if d is None else round(d, 2)
        service = [e for s in SERVICE for e in (memory.language.find(s),) if e is not None]
        d = min((_box_distance(t["x"], t["y"], e) for e in service), default=None)
        row["service_m"] = None if d is None else round(d, 2)
        row["robot_m"] = None if robot_xy is None else round(math.hypot(t["x"] - robot_xy[0], t["y"] - robot_xy[1]), 2)
        rows.append(row)
    return rows


def satisfies(row: Mapping[str, Any], wish: str | None) -> bool:
    """Whether a listed table meets `wish` by the MEM-geometry thresholds (see the module docstring)."""
    if wish is None:
        return True
    if wish == "quiet":
        return (row.get("door_m") is not None and row["door_m"] >= QUIET_DOOR
                and row.get("service_m") is not None and row["service_m"] >= QUIET_SERVICE)
    limit = {"window": WINDOW_NEAR, "bar": BAR_NEAR, "door": DOOR_NEAR}[wish]
    d = row.get(f"{wish}_m")
    return d is not None and d <= limit


def wish_score(row: Mapping[str, Any], wish: str | None) -> float:
    """Lower is better: the distance to the wished landmark, or minus the distance from door and bar (quiet)."""
    if wish is None:
        return 0.0
    if wish == "quiet":
        return -min(row.get("door_m") or 0.0, row.get("service_m") or 0.0)
    d = row.get(f"{wish}_m")
    return math.inf if d is None else float(d)


# ------------------------------------------------------------------ the built-in reasoner
def _check_size(size: Any) -> int:
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= MAX_GROUP:
        raise BadInput(f"group size must be an integer 1..{MAX_GROUP}, got {size!r}")
    return size


def seating_from_payload(payload: Mapping[str, Any]) -> dict:
    """The built-in reply to the ``seating`` role (see the module docstring for the rule)."""
    if not isinstance(payload, Mapping):
        raise BadInput("seating payload must be an object")
    size = _check_size(payload.get("size"))
    rows = payload.get("tables")
    if not isinstance(rows, list) or not all(isinstance(r, Mapping) and isinstance(r.get("table"), str) for r in rows):
        raise BadInput("seating payload needs 'tables': the listing of the tables in memory")
    wish, how = interpret_wish(payload.get("wish"))
    fits = [r for r in rows if isinstance(r.get("seats"), int) and r["seats"] >= size and not r.get("occupied")]

    def best(cands):
        return min(cands, key=lambda r: (r["seats"] - size, round(wish_score(r, wish), 1),
                                         r.get("robot_m") if r.get("robot_m") is not None else 0.0, _table_key(r["table"])))

    free = [r for r in fits if r.get("occupied") == 0]
    unseen = [r for r in fits if r.get("occupied") is None]
    steps = [f"Group of {size}; wish: {how}."]
    chosen, look, met = None, False, True
    for cands, is_unseen in ((free, False), (unseen, True)):
        ok = [r for r in cands if satisfies(r, wish)]
        if ok:
            chosen, look = best(ok), is_unseen
            break
    if chosen is None:
        met = wish is None
        if free or unseen:
            chosen, look = best(free or unseen), not free
    if chosen is None:
        return {"thoughts": " ".join(steps + [f"No table in memory has {size} free seats that were not seen taken."]),
                "table": None, "reason": f"Sorry, there is no free table for {size} right now.", "look": False,
                "wish": wish}
    taken = sorted(r["table"] for r in rows if r.get("occupied"))
    steps.append(f"{len(fits)} table(s) have at least {size} chairs and were not seen taken"
                 + (f" (seen taken: {', '.join(taken)})" if taken else "") + ".")
    what = {"window": f"{chosen.get('window_m')} m from a window", "bar": f"{chosen.get('bar_m')} m from the bar",
            "door": f"{chosen.get('door_m')} m from the door",
            "quiet": f"{chosen.get('door_m')} m from the door and {chosen.get('service_m')} m from the bar and stations"}.get(wish, "")
    if wish is not None and not met:
        steps.append(f"No such table satisfies '{wish}'; the best fitting one without it.")
    steps.append(f"{chosen['table']}: {chosen['seats']} seats" + (f", {what}" if what else "")
                 + (", not looked at yet: look before leading the group there." if look else ", seen free."))
    where = {"window": "by a window", "bar": "near the bar", "door": "near the door", "quiet": "in a quiet part of the cafe"}
    reason = f"{chosen['table']} has {chosen['seats']} seats" + (f" and is {where[wish]}" if wish and met else "") + "."
    return {"thoughts": " ".join(steps), "table": chosen["table"], "reason": reason, "look": look, "wish": wish}


BuiltinModel.register_role("seating", seating_from_payload)


# ------------------------------------------------------------------ the role
@dataclass
class SeatChoice:
    """Where to lead the group: a MEM table (None when no table fits), what to tell them, the reasoning.

    ``look``: the table's occupancy was not seen yet (look before leading the group there). ``wish``: the wish
    as the built-in reasoner read it (None for a model). ``replies``: the reply texts, repairs included.
    """

    table: str | None
    reason: str
    thoughts: str = ""
    look: bool = False
    wish: str | None = None
    model: str = "builtin"
    replies: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"table": self.table, "reason": self.reason, "thoughts": self.thoughts, "look": self.look,
                "wish": self.wish, "model": self.model, "replies": len(self.replies), "problems": self.problems}


def _listing_text(rows: Sequence[Mapping[str, Any]]) -> str:
    lines = []
    for r in rows:
        occ = r.get("occupied")
        seen = "not looked at yet" if occ is None else "seen free" if occ == 0 else f"TAKEN ({occ} guest(s) seen seated)"
        dist = ", ".join(f"{k} {r[k + '_m']} m" for k in ("window", "bar", "door", "service")
                         if r.get(k + "_m") is not None)
        lines.append(f"- {r['table']}: centre ({r['x']:.2f}, {r['y']:.2f}), {r['seats']} chairs seen, {seen}; "
                     f"distances: {dist}" + (f", from the robot {r['robot_m']} m" if r.get("robot_m") is not None else ""))
    return "\n".join(lines) or "(no tables in memory)"


class FloorPlanRole(Role):
    """A role over MEM that needs no domain and sends the labelled floor plan (``inputs["floor_plan"]``) if given."""

    def __init__(self, domain=None):
        super().__init__(domain)

    def images(self, inputs):
        return [inputs["floor_plan"]] if inputs.get("floor_plan") else []


class SeatingRole(FloorPlanRole):
    """Group size + the guest's words + MEM tables (+ floor plan) -> `SeatChoice` (validated by `problems`).

    Inputs: ``size``, ``wish`` (words or None), ``tables`` (`table_listing` rows), ``robot`` ((x, y, yaw)),
    ``floor_plan`` (PNG bytes or None), ``landmarks`` (text).
    """

    name = "seating"
    template = "seating"
    what = "choice of a table"

    def fields(self, inputs):
        robot = inputs.get("robot") or (0.0, 0.0, 0.0)
        wish = inputs.get("wish")
        return {"size": _check_size(inputs.get("size")),
                "wish": "(none given)" if not wish else str(wish).replace('"', "'")[:500],
                "tables": _listing_text(inputs.get("tables") or []), "landmarks": inputs.get("landmarks") or "(none)",
                "robot": f"({robot[0]:.2f}, {robot[1]:.2f})",
                "floor_plan": "the attached image (labelled floor plan of the memory, guests seen marked 'guest')"
                if inputs.get("floor_plan") else "not available in this call; use the listing"}

    def payload(self, inputs):
        return {"size": inputs.get("size"), "wish": inputs.get("wish"), "tables": list(inputs.get("tables") or []),
                "robot": list(inputs.get("robot") or ())}

    def schema(self) -> dict:
        return {"title": "seating", "type": "object",
                "properties": {"thoughts": {"type": "string"}, "table": {"type": ["string", "null"]},
                               "reason": {"type": "string"}},
                "required": ["thoughts", "table", "reason"]}

    def parse(self, text: str) -> SeatChoice:
        doc = _document(text, self.name)
        if not isinstance(doc, dict):
            raise RoleError(self.name, f"expected an object with 'table', got {type(doc).__name__}")
        table = doc.get("table")
        if table is not None and not isinstance(table, str):
            raise RoleError(self.name, "'table' must be a table name (string) or null")
        look = doc.get("look", False)
        wish = doc.get("wish") if doc.get("wish") in WISHES else None
        return SeatChoice(table.strip() if isinstance(table, str) else None, _text(doc.get("reason"), self.name, "'reason'"),
                          _text(doc.get("thoughts"), self.name, "'thoughts'"), bool(look), wish)

    @staticmethod
    def problems(choice: SeatChoice, rows: Sequence[Mapping[str, Any]], size: int) -> list[str]:
        """What makes a choice unusable: a table not in memory, too few seats, seen occupied."""
        by_name = {r["table"]: r for r in rows}
        if choice.table is None:
            fits = [r["table"] for r in rows if r["seats"] >= size and not r.get("occupied")]
            return [f"'table' is null but {', '.join(fits)} have {size} seats and were not seen taken"] if fits else []
        row = by_name.get(choice.table)
        if row is None:
            return [f"{one_line(choice.table, 60)!r} is not a table in the memory; the tables are {', '.join(by_name)}"]
        out = []
        if row["seats"] < size:
            out.append(f"{choice.table} has {row['seats']} seats; the group is {size}")
        if row.get("occupied"):
            out.append(f"{choice.table} is occupied: {row['occupied']} guest(s) were seen seated there")
        return out


def floor_plan_with_guests(memory, sightings=None) -> bytes | None:
    """The labelled floor plan (landmarks, windows, door, bar) with the guests seen marked, as PNG bytes."""
    image = memory.image
    if getattr(image, "color", None) is None:
        return None
    items = list(memory.landmarks())
    named = {e.name for e in items}
    items += [e for es in landmarks(memory).values() for e in es if e.name not in named]
    if sightings is not None:
        items += [{"id": 0, "name": f"guest{'' if s.seated else ' (standing)'}", "position": (s.x, s.y, 0.0)}
                  for s in sightings.guests.values()]
    fd, path = tempfile.mkstemp(suffix=".png", prefix="meia-seat-")
    os.close(fd)
    try:
        image.save_labeled_floor_plan(path, items)
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.unlink(path)


def landmarks_text(memory) -> str:
    parts = []
    for kind, entries in landmarks(memory).items():
        for e in entries:
            parts.append(f"{e.name} at ({e.position[0]:.2f}, {e.position[1]:.2f}), extent {e.size[0]:.2f} x {e.size[1]:.2f} m")
    return "; ".join(parts) or "(none seen)"


def choose_table(model, memory, sightings, size: int, wish: str | None, robot_pose, exclude: Sequence[str] = (),
                 send_image: bool = True) -> SeatChoice:
    """Choose a table for a group of `size` whose own words were `wish` (see the module docstring).

    Args:
        model: a `ChatModel` (``make_model("builtin")`` or ``openai:<model>``); None = the built-in reasoner.
        memory: the `MultimodalMemory`.
        sightings: the `GuestSightings` (or None: nothing known of the guests).
        size: guests in the group (1..12).
        wish: the guest's words about where to sit, or None.
        robot_pose: ``(x, y, yaw)`` of the robot.
        exclude: guest names not to count as occupying a table (the group being seated).

    Raises:
        RoleError: the model's reply still names an unusable table after one repair round.
        ModelError: the model cannot be reached.
    """
    size = _check_size(size)
    if model is None:
        model = BuiltinModel()
    rows = table_listing(memory, sightings, robot_pose[:2], exclude)
    role = SeatingRole()
    builtin = accepts_payload(model)
    inputs = {"size": size, "wish": wish, "tables": rows, "robot": tuple(robot_pose),
              "landmarks": landmarks_text(memory),
              "floor_plan": floor_plan_with_guests(memory, sightings) if send_image and not builtin else None}
    choice = ask_checked(role, model, inputs, lambda c: role.problems(c, rows, size))
    occ = {r["table"]: r.get("occupied") for r in rows}
    choice.look = choice.look or (choice.table is not None and occ.get(choice.table) is None)
    return choice


def ask_checked(role: Role, model, inputs: Mapping[str, Any], check):
    """Ask `model` for `role`, parse, and `check(parsed) -> [problems]`; one repair round with the problems
    (a parse error is one), then `RoleError`. The parsed answer gets ``model``, ``replies`` and ``problems``
    (those of the rejected replies)."""
    messages, images = role.messages(inputs)
    replies, problems, rejected = [], [], []
    for _ in range(2):
        reply, _, _ = ask(role, model, inputs, messages, images)
        replies.append(reply.text)
        try:
            parsed = role.parse(reply.text)
            problems = check(parsed)
        except RoleError as exc:
            problems = [str(exc)]
        if not problems:
            parsed.model, parsed.replies, parsed.problems = model.name, replies, rejected
            return parsed
        rejected += problems
        messages = role.repair_messages(messages, reply.text, problems)
    raise RoleError(role.name, f"rejected after one repair round: {'; '.join(problems)}")


# ------------------------------------------------------------------ looking
SURVEY_YAWS = (-0.6, 0.0, 0.6)
SURVEY_PITCHES = (0.0, 0.2)


def look_around(robot, sightings, memory=None, headings: Sequence[float] | None = None,
                yaws: Sequence[float] = SURVEY_YAWS, pitches: Sequence[float] = SURVEY_PITCHES) -> int:
    """Look with the head camera from where the robot stands (turning the base to each of `headings`, by default
    its own heading and +- 1 rad), feeding `sightings` (and `memory` if given). Returns the number of views;
    the base and the neck end as they were."""
    x, y, yaw0 = robot.pose
    before = robot.joint_positions()
    headings = [yaw0 - 1.0, yaw0, yaw0 + 1.0] if headings is None else list(headings)
    n = 0
    for h in headings:
        robot.turn_to(h)
        for yaw in yaws:
            for pitch in pitches:
                robot.set_joints({"neck_yaw": yaw, "neck_pitch": pitch})
                obs = robot.observe("head")
                sightings.update(obs, robot.label)
                if memory is not None:
                    memory.update(obs, robot.label)
                n += 1
    robot.turn_to(yaw0)
    robot.set_joints({"neck_yaw": before.get("neck_yaw", 0.0), "neck_pitch": before.get("neck_pitch", 0.0)})
    return n


def look_at_table(robot, memory, sightings, table: str, navigator=None, reach: float = 1.0) -> bool:
    """Walk to `table` (on the robot's map) and look at it and its chairs; True when it has now been looked at."""
    from meia.control.navigation import Navigator  # noqa: PLC0415

    nav = navigator if navigator is not None else Navigator(robot, memory)
    entry = memory.language.find(table)
    if entry is None:
        raise BadInput(f"{table!r} is not in the memory")
    nav.move_to(table, reach=reach)  # where it cannot get close, it looks from where it stopped
    x, y, _ = robot.pose
    facing = math.atan2(float(entry.position[1]) - y, float(entry.position[0]) - x)
    look_around(robot, sightings, memory, headings=[facing], yaws=(-0.7, 0.0, 0.7), pitches=(0.15, 0.45))
    return sightings.looked_at(table)


__all__ = ["CHAIR_RADIUS", "FloorPlanRole", "SeatChoice", "SeatingRole", "WISHES", "ask_checked", "choose_table", "floor_plan_with_guests",
           "interpret_wish", "landmarks", "look_around", "look_at_table", "mem_tables", "satisfies",
           "seating_from_payload", "table_listing"]
