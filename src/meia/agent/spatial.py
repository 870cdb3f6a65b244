"""Spatial dialogue: answer a guest's question about the cafe from MEM (what is where, how far, which way).

`answer_question(model, memory, text, guest_xy, sightings=None, guest_yaw=None)` returns a `SpatialAnswer`:
``text`` (what the robot says on its chest display), ``kind`` (one of `KINDS`), ``target`` (the MEM object or
table the answer is about, or None: "there is none that I have seen"), ``position`` (its MEM x, y),
``distance_m`` (straight-line floor distance from the guest) and ``direction`` (words, see below).

Question kinds: ``where`` ("where can I charge my phone?"), ``how_far`` ("is the bin far?"), ``direction``
("which way is the bar?") and ``free_window_table`` ("is there a free table by the window?").

Direction convention. With the guest's heading ``guest_yaw`` (radians, world frame, counter-clockwise from +x;
a seated guest faces their table) the bearing to the target relative to it gives "ahead" (within 45 degrees),
"to your left" (45-135 degrees counter-clockwise), "to your right" (45-135 clockwise) or "behind" (the rest).
Without a heading (people turn) the answer is compass-free: "towards the door", "towards the bar" or
"towards the windows", whichever of those landmarks of MEM (the door, the nearest point of the bar counter,
a window pane) lies closest in bearing to the target as seen from the guest, if within `TOWARDS_DEG`;
else "away from" the landmark nearest the opposite bearing (the bar seen from the door is "away from the
door"); a landmark is not used for its own direction; a target within `HERE_M` of the guest is "right here".

The built-in reasoner (the ``builtin`` model's ``spatial`` role): the kind from regular expressions, else MiniLM
prototypes of our own (`KIND_PROTOTYPES`); the target from the names of the things in MEM (categories and name
stems, plural forms, a few synonyms: `SYNONYMS`), else from what the guest wants to do, matched against the use
table ``meia/data/affordances.json`` (as `meia.agent.eqa.use_row`); the nearest such object to the guest wins.
A free window table is the nearest table seen free whose centre is within the seating role's window distance
(`meia.agent.seating.WINDOW_NEAR`), else one not looked at yet (said so).

The model path (`SpatialRole`, prompt ``prompts/spatial.txt``) gets the question, the guest's position, MEM's
object table, the table listing with what was seen of the guests, and the labelled floor plan; its reply
``{"thoughts", "kind", "target", "answer"}`` is validated (a known kind; the target a MEM name or null; a free
table answer must name a MEM table not seen occupied) with one repair round, then `RoleError`. Position,
distance and direction are then computed from MEM for the target it named.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from meia.agent.builtin import BuiltinModel
from meia.agent.roles import RoleError, _document, _text, accepts_payload
from meia.agent.eqa import _plural
from meia.agent.seating import (
    WINDOW_NEAR, FloorPlanRole, ask_checked, floor_plan_with_guests, landmarks, satisfies, table_listing,
)
from meia.common.geometry import wrap_angle
from meia.errors import BadInput
from meia.models.base import one_line

KINDS = ("where", "how_far", "direction", "free_window_table")
HERE_M = 1.0
FAR_M = 8.0
"""Beyond this many metres the robot says the place is a fair walk."""
TABLE_NEAR_M = 0.8
"""An object stands on (or at) the nearest MEM table whose footprint is within this distance."""
KIND_THRESHOLD = 0.45
TOWARDS_DEG = 60
"""Compass-free directions: "towards X" when landmark X lies within this many degrees of the target's bearing,
else "away from Y" when landmark Y lies within it of the opposite bearing."""

SYNONYMS = {
    "trash_bin": ("bin", "rubbish bin", "trash", "garbage can", "waste bin", "rubbish"),
    "door": ("entrance", "exit", "way out", "front door"),
    "bar": ("counter", "bar counter"),
    "toilet": ("toilets", "restroom", "restrooms", "bathroom", "loo", "wc", "lavatory", "washroom"),
    "coffee_machine": ("espresso machine", "coffee maker"),
    "window": ("windows",),
    "sofa": ("couch", "sofas", "settee"),
    "light_switch": ("light switch", "switch for the lights"),
    "ac_panel": ("air conditioning controls", "thermostat", "aircon panel"),
    "bread_cabinet": ("bread", "pastries"),
    "phone_charger": ("charger", "chargers", "charging cable", "usb charger"),
    "board_game": ("game", "games", "board games"),
    "newspaper": ("paper", "papers", "today's paper"),
    "tissue_box": ("tissue", "tissues", "box of tissues", "paper hankies"),
    "hand_sanitizer": ("sanitiser", "hand sanitiser", "hand gel", "sanitizing gel"),
    "playing_cards": ("deck of cards", "pack of cards"),
}
"""Words for things of the cafe that are not their name (ours, not the guests' phrasings)."""
_NOT_TARGETS = {"floor", "ceiling", "wall_north", "wall_east", "wall_west", "wall_south", "table", "chair", "guest"}

_FREE = r"(?:free|empty|available|open|vacant|unoccupied|untaken|not taken|nobody|no one|spare)"
_WINDOW = r"(?:windows?|view|glass)"
_KIND_PATTERNS = (
    ("free_window_table", re.compile(rf"\b{_FREE}\b.*\b(?:tables?|seats?|spots?|places?)\b.*\b{_WINDOW}\b"
                                     rf"|\b(?:tables?|seats?|spots?|places?)\b.*\b{_WINDOW}\b.*\b{_FREE}\b"
                                     rf"|\b{_WINDOW} (?:tables?|seats?|spots?)\b.*\b{_FREE}\b"
                                     rf"|\b{_FREE}\b.*\b{_WINDOW} (?:tables?|seats?|spots?)\b")),
    ("how_far", re.compile(r"\bhow far\b|\bfar\b|\bdistance\b|\blong way\b|\bhow long\b|\b(?:long|short) walk\b"
                           r"|\bmetres?\b|\bmeters?\b|\bsteps? away\b|\bis (?:it|the \w+(?: \w+)?) (?:close|near)\b")),
    ("direction", re.compile(r"\bwhich way\b|\bwhat way\b|\bdirection\b|\bhow (?:do|can|would|should) (?:i|we) get\b"
                             r"|\bhow to get\b|\bget to\b|\bway to\b|\bpoint me\b|\bwhich side\b|\bleft or right\b"
                             r"|\bhead (?:to|for)\b|\bgo (?:to|for)\b")),
    ("where", re.compile(r"\bwhere\b|\bis there\b|\bare there\b|\bfind\b|\bdo you have\b|\bhave you got\b"
                         r"|\bany\b|\blooking for\b|\bneed\b|\bgot\b|\bborrow\b")),
)
"""Tried in order; the first that matches decides (a "how far" cue beats "which way": "is it a long way to ...")."""
KIND_PROTOTYPES = {
    "where": ["in what spot would I find the thing I need", "tell me the place where it is kept",
              "I am looking for something in here", "can you show me the spot", "is it somewhere in the room",
              "I would like to use one if you have it"],
    "how_far": ["will I need to cross the whole room for it", "will it take me long to get there", "is it close to my seat",
                "how many steps is it"],
    "direction": ["should I go left or right to get there", "which side of the room should I head to",
                  "tell me the way to go", "can you show me the route"],
    "free_window_table": ["could we move to an unoccupied seat next to the glass",
                          "is any spot by the glass not taken", "can we change to a table with a view that nobody uses"],
}
_KIND_BANK: dict = {}
_USE = re.compile(r"\b(?:can i|could i|may i|to|i need to|i want to|i'd like to|somewhere to|a place to|where i can)\s+"
                  r"((?:[a-z']+\s*){1,8}?)\s*(?:\?|$|\bhere\b|\bin here\b|\bplease\b)")


# ------------------------------------------------------------------ reading the question
def _words(low: str) -> str:
    return " ".join(re.sub(r"[^a-z0-9' ]", " ", low.replace("_", " ")).split())


def _stem(name: str) -> str:
    return re.sub(r"_\d+$", "", name)


def things_in(memory) -> dict[str, list]:
    """``{thing: [entries]}``: the MEM entries by name stem (``phone_charger_1`` -> ``phone_charger``)."""
    out: dict[str, list] = {}
    for e in memory.language.entries():
        stem = _stem(e.name)
        if stem.startswith("wall_"):
            stem = "wall"
        out.setdefault(stem, []).append(e)
    return out


GENERIC_HEADS = {"box", "machine", "station", "cabinet", "switch", "panel", "rack", "unit", "button", "display",
                 "shaker", "bowl", "set", "cord", "control", "glass", "bottle", "cup", "plate"}
"""Last words of two-word names that say too little alone ("the box"); others name the thing ("the cards")."""


def find_target(text: str, things: Sequence[str]) -> str | None:
    """The thing a question names: the longest name (or plural, or synonym, or the last word of a two-word name,
    "cards" for playing cards) found in it, earliest first."""
    low = f" {_words(text.lower())} "
    names: list[tuple[str, str]] = []
    for thing in set(things) | set(SYNONYMS):
        if thing in _NOT_TARGETS:
            continue
        w = thing.replace("_", " ")
        names += [(w, thing), (_plural(w), thing)]
        names += [(s, thing) for s in SYNONYMS.get(thing, ())]
        head = w.split()[-1]
        if " " in w and head not in GENERIC_HEADS and len(head) > 2:
            names += [(head, thing), (_plural(head), thing)]
    hits = []
    for phrase, thing in names:
        k = low.find(f" {phrase} ")
        if k >= 0:
            hits.append((-len(phrase), k, thing))
    return min(hits)[2] if hits else None


STATION_USES = ((re.compile(r"\bthrow\b.*\baway\b|\bdispose\b|\bget rid of\b|\blitter\b"), "trash_bin"),
                (re.compile(r"\b(?:order|pay|pick up)\b.*\b(?:drink|coffee|bill)\b"), "bar"),
                (re.compile(r"\b(?:leave|go out|get out)\b"), "door"))
"""What the base cafe's own places are for (the use table covers the addable things)."""


def target_by_use(text: str, things: Sequence[str]) -> tuple[str | None, str]:
    """A thing for what the guest wants to do ("where can I charge my phone?"): the cafe's own places
    (`STATION_USES`), else the use table."""
    low = _words(text.lower())
    for pat, thing in STATION_USES:
        m = pat.search(low)
        if m:
            return thing, f"'{m.group(0)}' is done at the {thing.replace('_', ' ')}"
    m = _USE.search(_words(text.lower()) + " ?")
    if not m:
        return None, "no use named"
    from meia.agent.eqa import use_row  # noqa: PLC0415 - the sentence model, on first use

    use = " ".join(m.group(1).split())
    row = use_row(use)
    if row is None:
        return None, f"no thing in the use table is for '{use}'"
    for cat in (row["category"], *row["also"]):
        if cat in things:
            return cat, f"'{use}' is what a {cat.replace('_', ' ')} is for"
    return row["category"], f"'{use}' is what a {row['category'].replace('_', ' ')} is for"


def question_kind(text: str) -> tuple[str, str]:
    low = _words(str(text).lower())
    for kind, pat in _KIND_PATTERNS:
        m = pat.search(low)
        if m:
            return kind, f"'{m.group(0)}' -> {kind}"
    try:
        from meia.agent.nlu import _encode, load_model  # noqa: PLC0415

        model = load_model()
        if "bank" not in _KIND_BANK:
            rows = [(k, s) for k, protos in KIND_PROTOTYPES.items() for s in protos]
            _KIND_BANK.update(bank=_encode(model, [s for _, s in rows]), kinds=[k for k, _ in rows])
        sims = (_KIND_BANK["bank"] @ _encode(model, [low])[0]).tolist()
    except (ImportError, OSError):
        return "where", "taken as a 'where' question (sentence model unavailable)"
    k = max(range(len(sims)), key=lambda i: sims[i])
    if sims[k] >= KIND_THRESHOLD:
        return _KIND_BANK["kinds"][k], f"closest to the {_KIND_BANK['kinds'][k]} prototypes (cosine {sims[k]:.2f})"
    return "where", f"taken as a 'where' question (best cosine {sims[k]:.2f})"


# ------------------------------------------------------------------ geometry


def _nearest_point(x: float, y: float, e) -> tuple[float, float]:
    ex, ey = float(e.position[0]), float(e.position[1])
    hx, hy = float(e.size[0]) / 2, float(e.size[1]) / 2
    return min(max(x, ex - hx), ex + hx), min(max(y, ey - hy), ey + hy)


def direction_words(guest_xy, target_xy, guest_yaw: float | None = None, marks: Mapping[str, list] | None = None,
                    target_kind: str | None = None) -> str:
    """The direction of `target_xy` from the guest (see the module docstring for the convention).

    `target_kind`: ``door``, ``bar`` or ``window`` when the target is that landmark itself (it is not used
    to describe its own direction)."""
    gx, gy = float(guest_xy[0]), float(guest_xy[1])
    tx, ty = float(target_xy[0]), float(target_xy[1])
    if math.hypot(tx - gx, ty - gy) < HERE_M:
        return "right here"
    bearing = math.atan2(ty - gy, tx - gx)
    if guest_yaw is not None:
        rel = math.degrees(wrap_angle(bearing - float(guest_yaw)))
        if abs(rel) <= 45:
            return "ahead"
        if abs(rel) >= 135:
            return "behind"
        return "to your left" if rel > 0 else "to your right"
    diffs = []
    for kind, label in (("door", "the door"), ("bar", "the bar"), ("window", "the windows")):
        if kind == target_kind:
            continue
        for e in (marks or {}).get(kind, []):
            px, py = _nearest_point(gx, gy, e)
            diffs.append((abs(wrap_angle(math.atan2(py - gy, px - gx) - bearing)), label))
    if not diffs:
        return "over there"
    near, far = min(diffs), max(diffs)
    if near[0] <= math.radians(TOWARDS_DEG):
        return f"towards {near[1]}"
    if far[0] >= math.radians(180 - TOWARDS_DEG):
        return f"away from {far[1]}"
    return f"towards {near[1]}"


def table_of(memory, xy) -> str | None:
    """The MEM table an object at `xy` stands on or beside (footprint within `TABLE_NEAR_M`), or None."""
    best, name = TABLE_NEAR_M, None
    for t in memory.language.by_category("table"):
        ex, ey = _nearest_point(float(xy[0]), float(xy[1]), t)
        d = math.hypot(ex - xy[0], ey - xy[1])
        if d <= best:
            best, name = d, t.name
    return name


def _say_distance(d: float) -> str:
    return f"about {d:.0f} m" if d >= 2 else f"about {d:.1f} m"


# ------------------------------------------------------------------ the built-in reasoner
def spatial_from_payload(payload: Mapping[str, Any]) -> dict:
    """The built-in reply to the ``spatial`` role: kind and target from the words, the rest from MEM geometry."""
    if not isinstance(payload, Mapping) or not isinstance(payload.get("question"), str):
        raise BadInput("spatial payload needs the guest's 'question'")
    text = payload["question"]
    gx, gy = (float(v) for v in payload.get("guest") or (0.0, 0.0))
    objects = payload.get("objects") or []
    kind, how = question_kind(text)
    if kind == "free_window_table":
        rows = [r for r in payload.get("tables") or [] if satisfies(r, "window")]
        free = sorted((r for r in rows if r.get("occupied") == 0), key=lambda r: math.hypot(r["x"] - gx, r["y"] - gy))
        unseen = sorted((r for r in rows if r.get("occupied") is None), key=lambda r: math.hypot(r["x"] - gx, r["y"] - gy))
        if free:
            r = free[0]
            return {"thoughts": f"{how}. Window tables seen free: {', '.join(x['table'] for x in free)}; nearest {r['table']}.",
                    "kind": kind, "target": r["table"], "answer": f"{r['table']} by the window is free."}
        if unseen:
            r = unseen[0]
            return {"thoughts": f"{how}. No window table seen free; {r['table']} was not looked at yet.", "kind": kind,
                    "target": r["table"], "answer": f"{r['table']} by the window may be free; I have not checked it yet."}
        return {"thoughts": f"{how}. Every window table was seen taken.", "kind": kind, "target": None,
                "answer": "Sorry, every table by the window is taken right now."}
    by_thing: dict[str, list] = {}
    for o in objects:
        by_thing.setdefault(o["thing"], []).append(o)
    thing = find_target(text, list(by_thing))
    why = f"the question names the {thing.replace('_', ' ')}" if thing else ""
    if thing is None:
        thing, why = target_by_use(text, list(by_thing))
    if thing is None:
        return {"thoughts": f"{how}; {why}.", "kind": kind, "target": None,
                "answer": "Sorry, I do not know what you are looking for."}
    cands = by_thing.get(thing, [])
    words = thing.replace("_", " ")
    if not cands:
        return {"thoughts": f"{how}; {why}; no {words} in the memory.", "kind": kind, "target": None,
                "answer": f"Sorry, I have not seen a {words} in the cafe."}
    best = min(cands, key=lambda o: (math.hypot(o["x"] - gx, o["y"] - gy), o["name"]))
    return {"thoughts": f"{how}; {why}; {len(cands)} in the memory, nearest to the guest: {best['name']}.",
            "kind": kind, "target": best["name"], "answer": None}


BuiltinModel.register_role("spatial", spatial_from_payload)


# ------------------------------------------------------------------ the role
@dataclass
class SpatialAnswer:
    """What the robot says and what it is about (see the module docstring)."""

    text: str
    kind: str
    target: str | None
    position: tuple[float, float] | None = None
    distance_m: float | None = None
    direction: str | None = None
    table: str | None = None
    thoughts: str = ""
    model: str = "builtin"
    replies: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"text": self.text, "kind": self.kind, "target": self.target,
                "position": None if self.position is None else [round(v, 3) for v in self.position],
                "distance_m": None if self.distance_m is None else round(self.distance_m, 2),
                "direction": self.direction, "table": self.table, "thoughts": self.thoughts, "model": self.model,
                "replies": len(self.replies), "problems": self.problems}


class SpatialRole(FloorPlanRole):
    """Question + guest position + MEM (+ floor plan) -> kind, target, answer text (validated by `problems`).

    Inputs: ``question``, ``guest`` ((x, y)), ``guest_yaw`` (or None), ``objects`` (rows ``{"name", "thing",
    "category", "x", "y"}``), ``tables`` (seating `table_listing` rows), ``object_table`` (text),
    ``floor_plan`` (PNG bytes or None).
    """

    name = "spatial"
    template = "spatial"
    what = "answer to the guest's question"

    def fields(self, inputs):
        from meia.agent.seating import _listing_text  # noqa: PLC0415

        g = inputs.get("guest") or (0.0, 0.0)
        yaw = inputs.get("guest_yaw")
        return {"question": str(inputs.get("question", "")).replace('"', "'")[:1000],
                "guest": f"({g[0]:.2f}, {g[1]:.2f})" + ("" if yaw is None else f", facing {math.degrees(yaw):.0f} degrees "
                                                          "counter-clockwise from +x"),
                "kinds": ", ".join(KINDS), "object_table": inputs.get("object_table") or "(empty)",
                "tables": _listing_text(inputs.get("tables") or []), "window_near": WINDOW_NEAR,
                "floor_plan": "the attached image (labelled floor plan of the memory)" if inputs.get("floor_plan")
                else "not available in this call"}

    def payload(self, inputs):
        return {"question": inputs.get("question"), "guest": list(inputs.get("guest") or (0.0, 0.0)),
                "guest_yaw": inputs.get("guest_yaw"), "objects": list(inputs.get("objects") or []),
                "tables": list(inputs.get("tables") or [])}

    def schema(self) -> dict:
        return {"title": "spatial", "type": "object",
                "properties": {"thoughts": {"type": "string"}, "kind": {"type": "string", "enum": list(KINDS)},
                               "target": {"type": ["string", "null"]}, "answer": {"type": ["string", "null"]}},
                "required": ["thoughts", "kind", "target", "answer"]}

    def parse(self, text: str) -> SpatialAnswer:
        doc = _document(text, self.name)
        if not isinstance(doc, dict):
            raise RoleError(self.name, f"expected an object with 'kind' and 'target', got {type(doc).__name__}")
        kind, target = doc.get("kind"), doc.get("target")
        if kind not in KINDS:
            raise RoleError(self.name, f"'kind' must be one of {', '.join(KINDS)}, got {one_line(repr(kind), 60)}")
        if target is not None and not isinstance(target, str):
            raise RoleError(self.name, "'target' must be an object name from the memory, or null")
        return SpatialAnswer(_text(doc.get("answer"), self.name, "'answer'"), kind,
                             target.strip() if isinstance(target, str) else None,
                             thoughts=_text(doc.get("thoughts"), self.name, "'thoughts'"))

    @staticmethod
    def problems(answer: SpatialAnswer, memory, tables: Sequence[Mapping[str, Any]]) -> list[str]:
        if answer.target is None:
            return []
        if memory.language.find(answer.target) is None:
            return [f"{one_line(answer.target, 60)!r} is not an object in the memory; name an object of the object "
                    "table (or null when there is none)"]
        if answer.kind == "free_window_table":
            row = {r["table"]: r for r in tables}.get(answer.target)
            if row is None:
                return [f"{answer.target} is not a table; the question asks for a free table by the window"]
            if row.get("occupied"):
                return [f"{answer.target} is occupied: {row['occupied']} guest(s) were seen seated there"]
        return []


def object_rows(memory) -> list[dict]:
    """MEM objects as ``{"name", "thing", "category", "x", "y"}`` (what the built-in reasoner looks through)."""
    rows = []
    for e in memory.language.entries():
        thing = _stem(e.name)
        if thing in _NOT_TARGETS or thing.startswith("wall_"):
            continue
        rows.append({"name": e.name, "thing": thing, "category": e.category,
                     "x": round(float(e.position[0]), 3), "y": round(float(e.position[1]), 3)})
    return rows


def _compose(answer: SpatialAnswer) -> str:
    words = (answer.target or "").replace("_", " ")
    if answer.kind == "free_window_table" or answer.target is None:
        return answer.text
    words = re.sub(r"\s\d+$", "", words) if not answer.target.startswith("table_") else answer.target
    where = f"on {answer.table}" if answer.table and answer.table != answer.target else ""
    d = answer.distance_m
    if answer.kind == "how_far":
        judgement = "not far" if d < FAR_M else "a bit of a walk"
        return f"The {words} is {_say_distance(d)} from you, {judgement}" + (f", {answer.direction}" if answer.direction else "") + "."
    if answer.kind == "direction":
        return f"The {words} is {answer.direction or 'over there'}" + (f", {where}" if where else "") + f", {_say_distance(d)} away."
    return f"The {words} is " + ", ".join(p for p in (where, answer.direction) if p) + (
        ", " if where or answer.direction else "") + f"{_say_distance(d)} from you."


def answer_question(model, memory, text: str, guest_xy, sightings=None, guest_yaw: float | None = None,
                    send_image: bool = True) -> SpatialAnswer:
    """Answer a guest's question about the space (see the module docstring).

    Raises:
        BadInput: an empty question or a bad guest position.
        RoleError: the model's reply is still unusable after one repair round.
        ModelError: the model cannot be reached.
    """
    if not isinstance(text, str) or not text.strip():
        raise BadInput("the guest's question is empty")
    try:
        gx, gy = (float(v) for v in guest_xy)
    except (TypeError, ValueError):
        raise BadInput(f"guest position must be (x, y), got {guest_xy!r}") from None
    if not (math.isfinite(gx) and math.isfinite(gy)):
        raise BadInput(f"guest position must be finite, got {guest_xy!r}")
    if model is None:
        model = BuiltinModel()
    builtin = accepts_payload(model)
    tables = table_listing(memory, sightings, (gx, gy))
    inputs = {"question": text, "guest": (gx, gy), "guest_yaw": guest_yaw, "objects": object_rows(memory),
              "tables": tables, "object_table": None if builtin else memory.object_table(),
              "floor_plan": floor_plan_with_guests(memory, sightings) if send_image and not builtin else None}
    role = SpatialRole()
    answer = ask_checked(role, model, inputs, lambda a: role.problems(a, memory, tables))
    if answer.target is not None:
        e = memory.language.find(answer.target)
        answer.position = (float(e.position[0]), float(e.position[1]))
        answer.distance_m = math.hypot(answer.position[0] - gx, answer.position[1] - gy)
        stem = _stem(answer.target)
        answer.direction = direction_words((gx, gy), answer.position, guest_yaw, landmarks(memory),
                                           stem if stem in ("door", "bar", "window") else None)
        answer.table = answer.target if e.category == "table" else table_of(memory, answer.position)
    if not answer.text:
        answer.text = _compose(answer)
    return answer


__all__ = ["KINDS", "SYNONYMS", "SpatialAnswer", "SpatialRole", "answer_question", "direction_words", "find_target",
           "object_rows", "question_kind", "spatial_from_payload", "table_of", "things_in"]
