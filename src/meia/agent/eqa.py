"""The embodied question-answering loop (agent role ``eqa``), as the paper's EQA section describes it.

Inputs of every decision: the question, MEM (the object table as text and the floor plan) and what the
robot sees now. Each decision either answers or picks a new exploration position; the robot drives there
on its own occupancy grid (`meia.control.navigation`), looks in four directions (front, left, rear,
right: head and waist cameras, every image fed into MEM), and, when the position was chosen to look at a
table, also looks down at the table top with the head (three neck yaws x two pitches). Unreachable
positions are counted (UPC) and fed back. A step limit bounds the loop; a question that runs out of
steps is answered from what is known (``forced``).

The loop sees only the robot (`RobotIO`) and the memory, never the world (DESIGN section 1a).

Small things. The language memory keeps an object once it has enough pixels in a view; a 3 cm die seen
from across the room may have four. The loop therefore keeps its own *notes*: for every head image it
takes, each labelled object with at least `NOTE_MIN_PIXELS` valid pixels, its world points
(`meia.control.perceive.object_points`, Eqs. 1-6) merged over views weighted by pixel count. Notes live
with the loop's state (kept across the questions of a multi-round scene, emptied with the memory).

Deciders:

* the built-in reasoner (``model=None`` or a model named ``builtin``): answers from MEM geometry (an
  object's table = the perceived table whose footprint is nearest its position; closer = floor-plane
  distances between estimated positions; exists = remembered, or nothing left to explore; affordance = the
  packaged use table `meia/data/affordances.json`, domain knowledge, matched exactly or by MiniLM
  similarity); explores tables it has not looked at closely first (the question's objects stand on
  tables), then the floor plan's frontiers (`meia.control.explore.Explorer`);
* a chat model (``openai:<model>`` or any `ChatModel`): the prompt ``prompts/eqa.txt`` with the object
  table, candidate positions, feedback and two images (labelled floor plan, current head view); the reply
  is validated (`EqaRole.parse`) and a malformed one gets one repair round; a reply that still fails is
  recorded and fed back, never executed.

Ablations (DESIGN section 5): ``no_mem`` empties the whole memory and the notes before each look (each
decision sees only the current four-way look; navigation runs on that look's map); ``no_elm`` empties the
object table and the notes before each look (the floor plan remains). Both keep the loop's record of what it
did (positions visited or found unreachable, tables already looked at closely), which is feedback, not MEM; ``no_eim`` decides without the floor
plan or occupancy: table spots are placed by geometry alone, other positions on a 2 m lattice over what has
been seen, and the robot drives on a blank map that learns only from bumper contacts.
"""

from __future__ import annotations

import json
import math
import re
import unicodedata
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from importlib.resources import files

import numpy as np

from meia.agent.roles import Role, RoleError, _document
from meia.control.explore import Explorer
from meia.control.navigation import Navigator
from meia.errors import BadInput
from meia.models.base import one_line
from meia.perception.transforms import pixel_to_world, valid_depth_mask

KINDS = ("same_table_item", "same_table", "closer", "exists", "affordance")
ABLATIONS = ("full", "no_mem", "no_elm", "no_eim")
NOTE_MIN_PIXELS = 3
NOTE_SKIP = ("structure", "chair", "table")
SETTING = ("tableware", "decor")
"""Semantic-sensor categories of the cafe's own table settings (plates, cutlery, vases ...): never "an item"."""
TABLE_MAX_DIST = 0.8
"""An object belongs to the nearest perceived table whose footprint lies within this many metres."""
CLOSE_PITCHES = (0.3, 0.7)
CLOSE_YAWS = (-0.55, 0.0, 0.55)
MIN_FRONTIER = 30
MAX_STEPS = 40


# ---------------------------------------------------------------- domain knowledge: what things are for
@lru_cache(maxsize=1)
def uses() -> tuple[dict, ...]:
    """Rows ``{"use", "category", "also"}`` of the packaged ``affordances.json``."""
    data = json.loads((files("meia.data") / "affordances.json").read_text(encoding="utf-8"))
    return tuple({"use": r["use"], "category": r["category"], "also": tuple(r.get("also", ()))} for r in data["uses"])


@lru_cache(maxsize=1)
def vocabulary() -> tuple[str, ...]:
    """The table-top categories a question may name (those of the use table)."""
    return tuple(sorted({r["category"] for r in uses()}))


def words(category: str) -> str:
    return category.replace("_", " ")


def _plural(w: str) -> str:
    if w.endswith(("s", "x", "ch", "sh")):
        return w + "es"
    if w.endswith("y") and w[-2:-1] not in "aeiou":
        return w[:-1] + "ies"
    return w + "s"


@lru_cache(maxsize=1)
def _name_patterns() -> list[tuple[re.Pattern, str]]:
    pats = []
    for cat in sorted(vocabulary(), key=lambda c: -len(words(c))):
        w = words(cat)
        pats.append((re.compile(rf"\b(?:{re.escape(w)}|{re.escape(_plural(w))})\b"), cat))
    return pats


def find_categories(text: str) -> list[str]:
    """Categories named in `text`, in order of appearance (longest names win overlaps)."""
    low = " ".join(re.sub(r"[^a-z0-9 ]", " ", text.lower().replace("_", " ")).split())
    return [c for _, _, c in _scan(_name_patterns(), low)]


def _scan(patterns, text: str) -> list[tuple[int, int, str]]:
    """``(start, end, category)`` of the patterns' matches in order; earlier (longer) patterns win overlaps."""
    taken = np.zeros(len(text) + 1, dtype=bool)
    found = []
    for pat, cat in patterns:
        for m in pat.finditer(text):
            if not taken[m.start():m.end()].any():
                taken[m.start():m.end()] = True
                found.append((m.start(), m.end(), cat))
    return sorted(found)


def category_of_answer(text: str) -> str | None:
    """The category an answer names (``"A bread knife."`` -> ``bread_knife``), or None."""
    cats = find_categories(text or "")
    return cats[0] if cats else None


@dataclass
class Question:
    text: str
    kind: str
    objects: list[str] = field(default_factory=list)
    use: str | None = None

    def to_dict(self) -> dict:
        return {"kind": self.kind, "objects": self.objects, "use": self.use}


# ---------------------------------------------------------------- reading a question in natural wording
# The built-in reasoner reads a question by word classes, not by the template's exact words: the things it names
# (the category's words or an everyday alias from `meia/data/eqa_lexicon.json`, found in order), cue words of each
# kind (a comparison of distances, sharing a table, a use, existence, a wh-question) and, for `closer`, the roles of
# the three things from where they stand around the comparative, "than", "or" and "is".


@lru_cache(maxsize=1)
def lexicon() -> dict[str, tuple[str, ...]]:
    """Category -> everyday aliases (``eqa_lexicon.json``, version 1)."""
    data = json.loads((files("meia.data") / "eqa_lexicon.json").read_text(encoding="utf-8"))
    if data.get("version") != 1:
        raise BadInput(f"eqa_lexicon.json has version {data.get('version')!r}; this meia reads version 1")
    cats = set(vocabulary())
    return {c: tuple(a for a in data["aliases"].get(c, ()) if a) for c in sorted(cats)}


@lru_cache(maxsize=1)
def _object_patterns() -> list[tuple[re.Pattern, str]]:
    names = []
    for cat, aliases in lexicon().items():
        for w in {words(cat), *aliases}:
            names.append((w, cat))
    pats = []
    for w, cat in sorted(names, key=lambda x: (-len(x[0]), x[0])):
        pats.append((re.compile(rf"\b(?:{re.escape(w)}|{re.escape(_plural(w))})\b"), cat))
    return pats


_CONTRACTIONS = [(r"\b(what|where|there|here|that|it|who|which|how|this)'s\b", r"\1 is"),
                 (r"\b(what|where|there|that|who|which|they|we|you)'re\b", r"\1 are"),
                 (r"\bcan't\b", "can not"), (r"\bwon't\b", "will not"), (r"n't\b", " not"),
                 (r"\b(i|we|you|they|what|that|there|who)'ve\b", r"\1 have"),
                 (r"\b(i|we|you|they|it|that|there|who|he|she)'d\b", r"\1 would"),
                 (r"\b(i|we|you|they|it|that|there|who)'ll\b", r"\1 will"), (r"\bi'm\b", "i am")]


def _lower(text: str) -> str:
    """Lower case, plain ASCII letters and quotes, pronoun contractions spelt out, one space."""
    t = re.sub(r"[\u2018\u2019\u02bc]", "'", text)                     # curly apostrophes before the accents go
    t = unicodedata.normalize("NFKD", t).encode("ascii", "ignore").decode("ascii") if not t.isascii() else t
    t = t.lower().replace("`", "'")
    for pat, rep in _CONTRACTIONS:
        t = re.sub(pat, rep, t)
    return " ".join(t.split())


def _plain(low: str) -> str:
    """`_lower` text with possessives dropped and punctuation as spaces (for names and cue words)."""
    t = re.sub(r"(\w)'s\b", r"\1", low)
    t = re.sub(r"(\w)s'(\s|$)", r"\1s\2", t)
    t = re.sub(r"[^a-z0-9 ]", " ", t.replace("_", " "))
    return " ".join(t.split())


def find_objects(plain: str) -> list[tuple[int, int, str]]:
    """``(start, end, category)`` of every thing named in `plain` text, in order (aliases too; longest first)."""
    return _scan(_object_patterns(), plain)


def _distinct(spans) -> list[str]:
    out = []
    for _, _, c in spans:
        if c not in out:
            out.append(c)
    return out


_NEAR = r"closer|nearer|closest|nearest|less far|shorter distance|smaller distance|less distance|shorter way"
_FAR = (r"farther|further|furthest|farthest|more distant|more far|longer distance|greater distance|bigger distance"
        r"|larger distance|longer way|less close|less near")
_COMPARE = re.compile(rf"\b(?:{_NEAR}|{_FAR}|(?:shorter|smaller|less|lower|longer|greater|bigger|larger|more)\b(?= than))\b")
_FAR_RE = re.compile(rf"\b(?:{_FAR}|(?:longer|greater|bigger|larger|more)\b(?= than))\b")
_SAME = re.compile(r"\b(?:same table|one table|single table|a table|its table|their table|the table|shares?|sharing|shared"
                   r"|together|next to|beside|besides|alongside|by|near|close to|nearby|neighbou?r\w*|adjacent"
                   r"|at (?:the )?same|on (?:the )?same|tables?|sit(?:s|ting)? with|stands? with|lies with|with it|accompan\w*|paired"
                   r"|company)\b")
_WH = re.compile(r"\b(?:what|which|whats|name|identify|tell me)\b")
_EXIST = re.compile(r"\b(?:is there|are there|there is|there are|is there any|any|anywhere|somewhere|exists?|existing"
                    r"|present|contains?|have|has|got|find|found|see|seen|spot|spotted|stocks?|keep|kept|own|available|equipped"
                    r"|offers?|provides?|sells?|appears?"
                    r"|located|lying around|here|in (?:the|this) (?:cafe|room|place|restaurant|coffee shop)|around)\b")
_INDEF = (r"(?:anything|something|any thing|some thing|any item|an item|an object|any object|a thing|a tool|any tool"
          r"|a device|any device|an implement|stuff|whatever)")
_LOC = (r"(?:\s+(?:here|there|around|about|nearby|available|at hand|in here|around here|lying around|to hand"
        r"|(?:in|inside|at) (?:the|this|our) (?:cafe|room|place|restaurant|coffee shop)|on (?:the|any|a|these) tables?"
        r"|in the building))*")
_SUBJECT = r"(?:(?:i|we|you|one|someone|somebody|they|he|she|a guest|the kids|the children|my kids|my friends?)\s+)"
_MODAL = r"(?:can|could|might|may|would|will|shall|should|am able to|be able to)"
_USE_AFTER = [
    re.compile(rf"\b{_INDEF}{_LOC}\s+(?:(?:that|which)\s+)?(?:{_MODAL}\s+)?(?:let|lets|help|helps|allow|allows|enable"
               rf"|enables|do|does)\s+(?:me|us|you|one|someone|them)\s+(?:to\s+)?(.+)$"),
    re.compile(rf"\b{_INDEF}{_LOC}\s+(?:(?:that|which|(?:with|in|on|by) which)\s+)?{_SUBJECT}{_MODAL}\s+(?:use\s+|make use of\s+|employ\s+)?"
               rf"(?:(?:to|for|in order to)\s+)?(.+)$"),
    re.compile(rf"\b{_INDEF}{_LOC}\s+(?:(?:that|which)\s+)?(?:(?:{_MODAL}\s+)?(?:be|is|are)\s+)?(?:good|useful|suitable"
               rf"|meant|made|used|usable|useable|handy|helpful|fit|intended|designed)?\s*(?:to|for|in order to)\s+"
               rf"(?:(?:me|us|you|someone|them) to\s+)?(?:help(?:ing)?\s+(?:me|us|you)\s+)?(?:to\s+)?(.+)$"),
    re.compile(rf"\b{_INDEF}{_LOC}\s+(?:(?:that|which)\s+)?(?:serves?|works?|does)\s+(?:to|for)\s+(.+)$"),
]
_USE_BEFORE = [
    re.compile(rf"\bwhat(?:\s+(?:thing|item|object|tool))?{_LOC}\s+(?:can|could|should|would|might|may)\s+"
               rf"(?:i|we|one|you|someone)\s+(?:use|take|grab){_LOC}\s+(?:to|for|in order to)\s+(.+)$"),
    re.compile(rf"\bwhat(?:\s+(?:thing|item|object|tool))?{_LOC}\s+(?:can|could|would|might|will)\s+(?:help|let|allow)"
               r"\s+(?:me|us|someone|one)\s+(?:to\s+)?(.+)$"),
    re.compile(r"\b(?:can|could|may|might|would|will)\s+(?:i|we|one|you|someone)\s+(?:be able to\s+)?(.+?)\s+"
               rf"(?:with|using|by means of)\s+{_INDEF}\b"),
    re.compile(r"\bis there (?:any|a|some) (?:way|means) (?:to|for|that i can|i can|i could|we can|we could)\s+(.+)$"),
    re.compile(rf"\b(?:use|used|using)\b(?: it| them| something| anything)?{_LOC}\s+(?:to|for)\s+(.+)$"),
]
_NEED = re.compile(r"\b(?:i|we) (?:need|want|wanted|needed|would like|wish|am trying|are trying|have|hope|am going|are going"
                   r"|plan|were) to\s+"
                   r"(.+?)(?:\s*[.;,!?]|$)")
_USE_TAIL = re.compile(r"(?:\s+(?:with|in|into|on|onto|from|by|using|for|through|it|them|one|please|here|there|now|today"
                       r"|around|nearby|in here|in the cafe|in this cafe|at all|by any chance|if possible))+$")


def _use_clause(low: str) -> tuple[str, int] | None:
    """The use a question asks about and where it starts in `low` ("Is there anything I could weigh the flour
    with?" -> ("weigh the flour", 26))."""
    body = low.strip()
    need = _NEED.search(body)
    if need and re.search(rf"\b{_INDEF}\b|\bwhat (?:can|could|should) (?:i|we) use\b", body[need.end():]):
        use = _USE_TAIL.sub("", " " + need.group(1).strip(" ,.")).strip()
        if use:
            return use, need.start(1)
    for pat in _USE_AFTER + _USE_BEFORE:
        m = pat.search(body)
        if m:
            use = m.group(1)
            use = re.split(r"\s*[?!;]|\.(?:\s|$)", use)[0]
            use = re.split(r",\s*(?:please|thanks|thank you|if\b|or\b|anywhere|here|in the)", use)[0]
            use = _USE_TAIL.sub("", " " + use.strip(" ,.")).strip()
            use = re.sub(r"^(?:to|for|in order to)\s+", "", use)
            if use and use not in ("use", "use it", "use them") and \
                    not re.match(r"^(?:like|such as|similar to|else|on|in|at|by|next|beside|near)\b", use):
                if re.search(r"\b(?:it|them|this|that|these|those)\b", use):   # "food in my teeth; ... pick it out"
                    cut = max(body.rfind(c, 0, m.start()) for c in ";.?!:")
                    context = body[:cut].strip(" ;.?!:,") if cut > 0 else ""
                    if context:
                        use = f"{context}; {use}"
                return use, m.start(1)
    return None


def _closer_roles(plain: str, spans) -> list[str] | None:
    """``[reference, compared, other]`` (the template's order: is `reference` closer to `compared` than to `other`)
    from where the three things stand around the comparative; None when the question does not settle it."""
    cats = _distinct(spans)[:3]
    comp = _COMPARE.search(plain)
    far = bool(_FAR_RE.search(plain))
    counts = Counter(c for _, _, c in spans if c in cats)
    twice = [c for c in cats if counts[c] >= 2]
    if len(twice) == 1:                       # "is the distance from X to Y shorter than from X to Z"
        ref = twice[0]
        rest = [c for c in cats if c != ref]
        roles = [ref, *rest]
    else:
        first = {}
        for s, e, c in spans:
            first.setdefault(c, (s, e))
        order = sorted(cats, key=lambda c: first[c][0])
        cpos = comp.start()
        before = [c for c in order if first[c][0] < cpos]
        after = [c for c in order if first[c][0] > cpos]
        than = re.search(r"\bthan\b", plain[cpos:])
        than_at = cpos + than.start() if than else None
        compared = re.search(r"\b(?:compared (?:with|to)|as opposed to|in comparison (?:with|to)|relative to|versus|vs)\s",
                             plain)
        if compared is not None and compared.start() > cpos and than_at is None:
            than_at = compared.start()
            compared = None
        if compared is not None:
            cpos2 = compared.end()
            other = next((c for c in order if first[c][0] >= cpos2), None)
            rest = [c for c in order if c != other]
            if other is None or len(rest) != 2:
                return None
            if rest[0] in after:              # "... compared with Z, closer to X: Y?"
                roles = [rest[0], rest[1], other]
            else:                             # "compared with Z, is Y closer to X?": Y against Z, seen from X
                roles = [rest[1], rest[0], other]
        elif than_at is not None:
            post = [c for c in order if first[c][0] > than_at]
            pre = [c for c in order if first[c][0] < than_at]
            if len(pre) == 1 and len(post) == 2 and re.search(r"\b(?:to|from)\s+(?:the\s+)?$",
                                                              plain[:first[post[1]][0]]):
                return _far([post[1], pre[0], post[0]], far)   # "is Y closer than Z to X"
            if len(post) != 1 or len(pre) != 2:
                return None
            z = post[0]
            z_end = first[z][1]
            subject_is = re.match(r"\s+(?:is|are|does|do|was|were|stands?|sits?|lies)\b", plain[z_end:])
            if subject_is and len(before) == 1:   # "is Y closer to X than Z is": Y and Z compared, seen from X
                roles = [pre[1], pre[0], z]
            else:                                  # "is X closer to Y than (to) Z", "distance from X to Y ... than to Z"
                roles = [pre[0], pre[1], z]
        elif len(before) == 2 and len(after) == 1:   # "is Y or Z closer to X", "of Y and Z, which is nearer to X"
            roles = [after[0], before[0], before[1]]
        elif len(before) == 1 and len(after) == 2:
            if re.search(r"\bor\s+(?:is|are|does|do|would|will)\s+(?:the\s+)?$", plain[:first[after[1]][0]]):
                roles = [after[0], before[0], after[1]]     # "is Y closer to X, or is the Z"
            else:                                           # "is X closer to Y or to Z"
                roles = [before[0], after[0], after[1]]
        elif len(before) == 0 and len(after) == 3:   # "which is closer to X: Y or Z"
            roles = [after[0], after[1], after[2]]
        else:
            return None
    return _far(roles, far)


def _far(roles: list[str], far: bool) -> list[str]:
    """A "farther" question asks the template's question with the two compared things swapped."""
    return [roles[0], roles[2], roles[1]] if far else roles


def _not_understood(text: str, why: str = "") -> BadInput:
    return BadInput(f"cannot understand the question {one_line(text, 120)!r}{why}: the built-in reasoner answers the "
                    "five eqa templates (same table item, same table, closer, exists, affordance)")


def parse_question(text: str) -> Question:
    """The kind, the named things (categories, in the template's order) and the use of a question in any wording.

    Raises `BadInput` (one line) when the question is none of the five kinds, or a comparison of distances whose
    roles the wording does not settle."""
    if not isinstance(text, str) or not text.strip():
        raise BadInput("the question is empty")
    low = _lower(text)
    plain = _plain(low)
    spans = find_objects(plain)
    cats = _distinct(spans)
    if _COMPARE.search(plain) and len(cats) >= 3:
        roles = _closer_roles(plain, spans)
        if roles is None:
            raise _not_understood(text, " (which of the three things is compared with which is ambiguous)")
        return Question(text, "closer", roles)
    found = _use_clause(low)
    if found is not None:
        use, at = found
        outside = [c for s, e, c in find_objects(_plain(low[:at]))]
        if not outside or re.search(rf"\b{_INDEF}\b", low[:at]):
            return Question(text, "affordance", [], " ".join(use.split()))
    if re.search(r"\b(?:different|separate|other|two) tables\b|\bapart\b", plain) and len(cats) >= 2 and \
            not re.search(r"\bsame\b", plain):
        raise _not_understood(text, " (whether things stand on different tables is the same-table question turned "
                                    "round, which this reasoner does not answer)")
    if cats and (_WH.search(plain) or re.search(rf"\b{_INDEF}\b", plain[:spans[0][0]])) and _SAME.search(plain) \
            and not _COMPARE.search(plain):
        return Question(text, "same_table_item", cats[:1])
    if len(cats) >= 2 and _SAME.search(plain):
        return Question(text, "same_table", cats[:2])
    if cats and _EXIST.search(plain) and not _WH.search(plain) and not re.search(r"\b(?:who|whose|why|when|how)\b", plain):
        return Question(text, "exists", cats[:1])
    raise _not_understood(text)


_USE_VECTORS: dict = {}


def use_row(use: str) -> dict | None:
    """The use-table row of the asked use: exact words, else the MiniLM-nearest row (cosine >= 0.55)."""
    key = " ".join(use.lower().split())
    for r in uses():
        if r["use"].lower() == key:
            return r
    from meia.agent.nlu import _encode, load_model

    model = load_model()
    if "bank" not in _USE_VECTORS:
        _USE_VECTORS["bank"] = _encode(model, [r["use"] for r in uses()])
    v = _encode(model, [key])[0]
    sims = _USE_VECTORS["bank"] @ v
    k = int(np.argmax(sims))
    return uses()[k] if sims[k] >= 0.55 else None


# ---------------------------------------------------------------- what the robot knows
@dataclass
class Seen:
    name: str
    category: str
    xyz: np.ndarray
    weight: float
    source: str

    @property
    def thing(self) -> str:
        """The category when it is a table-top category, else the name's stem (``knife_18`` -> ``knife``)."""
        if self.category in vocabulary():
            return self.category
        return re.sub(r"_\d+$", "", self.name)


@dataclass
class Decision:
    kind: str                       # "answer" | "explore" | "invalid"
    answer: str | None = None
    x: float | None = None
    y: float | None = None
    yaw: float | None = None
    look_at: str | None = None      # a table to look at closely from there
    reason: str = ""
    frontier: int | None = None

    def to_dict(self) -> dict:
        d = {"kind": self.kind, "reason": self.reason}
        if self.answer is not None:
            d["answer"] = self.answer
        if self.x is not None:
            d["position"] = [round(self.x, 3), round(self.y, 3)]
        if self.look_at:
            d["look_at"] = self.look_at
        return d


class EqaAgent:
    """Answers questions by exploring; keeps MEM, notes and what it learnt of the map between questions.

    Args:
        robot: the `RobotIO`.
        memory: the `MultimodalMemory` (filled and consulted; emptied by `reset`).
        model: ``None`` for the built-in reasoner, or a `ChatModel`.
        ablation: one of `ABLATIONS`.
        max_steps: decisions per question (answers included).
        send_images: attach the floor plan and the current view to model calls.
    """

    def __init__(self, robot, memory, model=None, ablation: str = "full", max_steps: int = MAX_STEPS,
                 send_images: bool = True):
        if ablation not in ABLATIONS:
            raise BadInput(f"unknown ablation {ablation!r}; choose one of {', '.join(ABLATIONS)}")
        self.robot, self.memory, self.ablation = robot, memory, ablation
        self.model = None if model is None or getattr(model, "name", "") == "builtin" else model
        self.model_name = "builtin" if self.model is None else getattr(model, "name", "model")
        self.max_steps = int(max_steps)
        self.send_images = send_images
        self.role = EqaRole()
        self.reset(clear_memory=False)

    # ------------------------------------------------------------------ state
    def reset(self, clear_memory: bool = True) -> None:
        """Forget everything (single-round: before each question)."""
        if clear_memory:
            self._clear_memory()
        self.notes: dict[str, dict] = {}
        self.close_looked: Counter = Counter()
        self.stood_at: dict[str, list] = {}
        self.failed_tables: set = set()
        self.unreachable: list[tuple[float, float]] = []
        self.visited: list[tuple[float, float]] = [tuple(self.robot.pose[:2])]
        self.explorer = Explorer(self.robot, self.memory, min_frontier=MIN_FRONTIER)
        self.explorer._tried = np.zeros(self.memory.image.shape, dtype=bool)
        if self.ablation == "no_eim":
            from meia.perception.memory import MultimodalMemory

            self.blind = Navigator(self.robot, MultimodalMemory(), unknown_is_free=True, max_replans=3)
        self.last_view = None

    def _clear_memory(self) -> None:
        self._cleared_ms = getattr(self, "_cleared_ms", 0.0) + float(sum(self.memory.update_ms))
        self.memory.clear()

    def update_seconds(self) -> float:
        """Seconds spent in memory updates since this agent was made (across memory clears)."""
        return (getattr(self, "_cleared_ms", 0.0) + float(sum(self.memory.update_ms))) / 1000.0

    def _forget_for_look(self) -> None:
        if self.ablation == "no_mem":
            self._clear_memory()
            self.explorer._tried[:] = False
        if self.ablation in ("no_mem", "no_elm"):
            self.memory.language.clear()
            self.notes.clear()

    def knowledge(self) -> list[Seen]:
        """Everything remembered: MEM's object table, then notes of things it does not hold."""
        out, names = [], set()
        for e in self.memory.language.entries():
            if e.category in NOTE_SKIP and e.category != "table":
                continue
            out.append(Seen(e.name, e.category, np.asarray(e.position, float), float(e.observations), "memory"))
            names.add(e.name)
        for name, n in self.notes.items():
            if name not in names:
                out.append(Seen(name, n["category"], n["sum"] / n["w"], n["w"], "note"))
        return out

    def tables(self) -> dict[str, tuple]:
        """Perceived table footprints ``(cx, cy, half_x, half_y)``."""
        out = {}
        for e in self.memory.language.entries():
            if e.category == "table":
                out[e.name] = (float(e.position[0]), float(e.position[1]), max(float(e.size[0]) / 2, 0.1),
                               max(float(e.size[1]) / 2, 0.1))
        return out

    def table_of(self, s: Seen, tables: dict) -> str | None:
        best, best_d = None, TABLE_MAX_DIST
        for name, (cx, cy, hx, hy) in tables.items():
            d = math.hypot(max(abs(s.xyz[0] - cx) - hx, 0.0), max(abs(s.xyz[1] - cy) - hy, 0.0))
            if d < best_d:
                best, best_d = name, d
        return best

    # ------------------------------------------------------------------ looking
    def _note(self, obs) -> None:
        """Add the head image's objects to the notes: each one's mean world point, weighted by its pixels.

        One projection of every valid pixel of the kept objects, grouped by id in image order (the same
        points, in the same order, as `object_points` gives one object at a time)."""
        if obs.segmentation is None:
            return
        seg = np.asarray(obs.segmentation)
        j, i = np.nonzero(valid_depth_mask(obs.depth, 8.0))
        ids, inverse, counts = np.unique(seg[j, i], return_inverse=True, return_counts=True)
        kept = {}
        for k, (oid, cnt) in enumerate(zip(ids.tolist(), counts.tolist())):
            if cnt < NOTE_MIN_PIXELS:
                continue
            lab = self.robot.label(int(oid))
            if lab is not None and lab[1] not in NOTE_SKIP:
                kept[k] = (lab, cnt)
        if not kept:
            return
        sel = np.isin(inverse, list(kept))
        order = np.argsort(inverse[sel], kind="stable")
        js, is_ = j[sel][order], i[sel][order]
        pts = pixel_to_world(is_.astype(float), js.astype(float), obs.depth[js, is_].astype(float), obs)
        start = 0
        for k in sorted(kept):
            lab, cnt = kept[k]
            own, start = pts[start:start + cnt], start + cnt
            if not np.all(np.isfinite(own)):
                continue
            n = self.notes.setdefault(lab[0], {"category": lab[1], "sum": np.zeros(3), "w": 0.0, "best_px": 0})
            n["sum"] += own.mean(axis=0) * cnt
            n["w"] += cnt
            n["best_px"] = max(n["best_px"], cnt)

    def look_around(self) -> int:
        """Four headings, head and waist cameras, all into MEM; head images into the notes."""
        self._forget_for_look()
        _, _, yaw = self.robot.pose
        frames = 0
        for k in range(4):
            self.robot.turn_to(yaw + 2 * math.pi * k / 4)
            obs = [self.robot.observe(cam) for cam in ("head", "waist")]
            self.memory.update(obs, self.robot.label)
            self._note(obs[0])
            if k == 0:
                self.last_view = obs[0]
            frames += 2
        self.robot.turn_to(yaw)
        return frames

    def close_look(self, table: str, footprint) -> int:
        """Face the table and look down at its top with the head (yaws x pitches)."""
        x, y, _ = self.robot.pose
        self.robot.turn_to(math.atan2(footprint[1] - y, footprint[0] - x))
        before = self.robot.joint_positions()
        frames = 0
        for yaw in CLOSE_YAWS:
            for pitch in CLOSE_PITCHES:
                self.robot.set_joints({"neck_pitch": pitch, "neck_yaw": yaw})
                obs = self.robot.observe("head")
                self.memory.update(obs, self.robot.label)
                self._note(obs)
                frames += 1
        self.robot.set_joints({"neck_pitch": before["neck_pitch"], "neck_yaw": before["neck_yaw"]})
        self.close_looked[table] += 1
        self.stood_at.setdefault(table, []).append(tuple(self.robot.pose[:2]))
        return frames

    # ------------------------------------------------------------------ the loop
    def ask(self, question: str) -> dict:
        """Explore until the question can be answered; returns the answer, EC, UPC, PL and the trace."""
        try:
            parsed = parse_question(question)
        except BadInput:
            if self.model is None:
                raise
            parsed = None
        start_len = self.robot.path_length_m
        trace: list[dict] = [{"event": "look_around", "pose": _pose(self.robot.pose), "counted": False}]
        self.look_around()
        ec = upc = 0
        answer, forced = None, False
        feedback: list[str] = []
        for step in range(self.max_steps):
            d = self.decide(question, parsed, feedback, step)
            trace.append({"event": "decision", "step": step, **d.to_dict()})
            if d.kind == "answer":
                answer = d.answer
                break
            if d.kind == "invalid":
                feedback.append(f"step {step}: your reply could not be used: {d.reason}")
                continue
            ec += 1
            ok, why, length = self.go(d)
            trace.append({"event": "move", "ok": ok, "reason": why, "length_m": round(length, 3),
                          "pose": _pose(self.robot.pose)})
            if not ok:
                upc += 1
                self.unreachable.append((d.x, d.y))
                feedback.append(f"position ({d.x:.2f}, {d.y:.2f}) is unreachable: {why}")
                if d.look_at:
                    self.failed_tables.add(d.look_at)
                continue
            self.visited.append((d.x, d.y))
            self.look_around()
            trace.append({"event": "look_around", "pose": _pose(self.robot.pose), "counted": True})
            if d.look_at:
                fp = self.tables().get(d.look_at)
                if fp is not None:
                    self.close_look(d.look_at, fp)
                    trace.append({"event": "close_look", "table": d.look_at})
        if answer is None:
            forced = True
            answer = self.builtin_answer(parsed, exhausted=True) if parsed is not None else "unknown"
            trace.append({"event": "decision", "step": self.max_steps, "kind": "answer", "answer": answer,
                          "reason": "step limit reached: answered from what is known"})
        notes_only = sorted(n for n, v in self.notes.items() if v["category"] in vocabulary()
                            and self.memory.language.find(n) is None)
        return {"question": question, "answer": answer, "ec": ec, "upc": upc, "notes_only": notes_only,
                "pl_cm": round((self.robot.path_length_m - start_len) * 100.0, 1), "forced": forced,
                "parsed": parsed.to_dict() if parsed else None, "model": self.model_name,
                "positions": [t["pose"] for t in trace if t["event"] == "look_around"], "trace": trace}

    def go(self, d: Decision) -> tuple[bool, str, float]:
        """Drive to the decision's position; (reached, reason, metres driven)."""
        yaw = self.robot.pose[2] if d.yaw is None else d.yaw
        if self.ablation == "no_eim":
            res = self.blind.go_to(d.x, d.y, yaw)
        else:
            nav = self.explorer.nav
            res = nav.go_to(d.x, d.y, yaw, look=self._bump_look)
        if d.frontier is not None and self.ablation != "no_eim":
            labels, _ = self.explorer.frontiers()
            self.explorer._tried |= labels == d.frontier
        return res.ok, res.reason, res.length_m

    def _bump_look(self) -> None:
        obs = self.robot.observe("head")
        self.memory.update(obs, self.robot.label)

    def decide(self, question: str, parsed: Question | None, feedback: list[str], step: int) -> Decision:
        if self.model is None:
            return self.builtin_decide(parsed)
        return self.model_decide(question, feedback, step)

    # ------------------------------------------------------------------ the built-in reasoner
    def find(self, category: str, known: list[Seen]) -> Seen | None:
        hits = [s for s in known if s.thing == category]
        return max(hits, key=lambda s: s.weight) if hits else None

    def builtin_answer(self, q: Question, exhausted: bool = False) -> str | None:
        """The answer MEM supports, or None while more must be seen (`exhausted`: answer anyway)."""
        known = self.knowledge()
        tables = self.tables()
        if q.kind == "same_table_item":
            a = self.find(q.objects[0], known)
            t = self.table_of(a, tables) if a is not None else None
            if t is not None and self.close_looked[t] >= 1:
                others = [s for s in known if s.category in vocabulary() and s.name != a.name
                          and self.table_of(s, tables) == t]
                if others:
                    return words(max(others, key=lambda s: s.weight).thing)
                if self.close_looked[t] >= 2 or t in self.failed_tables:
                    return "nothing"
            return "nothing" if exhausted else None
        if q.kind == "same_table":
            a, b = (self.find(c, known) for c in q.objects)
            if a is not None and b is not None:
                ta, tb = self.table_of(a, tables), self.table_of(b, tables)
                if ta is not None and tb is not None:
                    return "yes" if ta == tb else "no"
                if math.dist(a.xyz[:2], b.xyz[:2]) > 3.0:
                    return "no"
            return "no" if exhausted else None
        if q.kind == "closer":
            a, b, c = (self.find(x, known) for x in q.objects)
            if a is not None and b is not None and c is not None:
                return "yes" if math.dist(a.xyz[:2], b.xyz[:2]) < math.dist(a.xyz[:2], c.xyz[:2]) else "no"
            return "no" if exhausted else None
        if q.kind == "exists":
            return "yes" if self.find(q.objects[0], known) is not None else ("no" if exhausted else None)
        if q.kind == "affordance":
            row = use_row(q.use or "")
            if row is None:
                return "no" if exhausted else None
            serving = {row["category"], *row["also"]}
            if any(s.thing in serving for s in known):
                return "yes"
            return "no" if exhausted else None
        raise BadInput(f"unknown question kind {q.kind!r}")

    def builtin_decide(self, q: Question) -> Decision:
        ans = self.builtin_answer(q)
        if ans is not None:
            return Decision("answer", answer=ans, reason="MEM holds what the answer needs")
        target = self.next_target(q)
        if target is None:
            return Decision("answer", answer=self.builtin_answer(q, exhausted=True),
                            reason="nothing left to explore: answered from what is known")
        return target

    def table_spot(self, name: str, fp) -> Decision | None:
        avoid = None
        if self.stood_at.get(name):
            sx, sy = self.stood_at[name][-1]
            avoid = (sx, sy, 0.9)
        if self.ablation == "no_eim":
            rx, ry, _ = self.robot.pose
            cx, cy, hx, hy = fp
            dx, dy = rx - cx, ry - cy
            if avoid is not None:
                dx, dy = cx - avoid[0], cy - avoid[1]
            n = math.hypot(dx, dy) or 1.0
            off = max(hx, hy) + 0.55
            x, y = cx + dx / n * off, cy + dy / n * off
            return Decision("explore", x=x, y=y, yaw=math.atan2(cy - y, cx - x), look_at=name,
                            reason=f"look closely at {name} (placed by geometry, no floor plan)")
        pose = self.explorer.nav.standing_pose_at(fp, name, reach=0.45, avoid=avoid)
        if isinstance(pose, str):
            self.failed_tables.add(name)
            return None
        x, y, yaw, _ = pose
        return Decision("explore", x=x, y=y, yaw=yaw, look_at=name, reason=f"look closely at the top of {name}")

    def next_target(self, q: Question) -> Decision | None:
        known = self.knowledge()
        tables = self.tables()
        rx, ry, _ = self.robot.pose
        if q.kind == "same_table_item":
            a = self.find(q.objects[0], known)
            t = self.table_of(a, tables) if a is not None else None
            if t is not None and t not in self.failed_tables and self.close_looked[t] < 2:
                spot = self.table_spot(t, tables[t])
                if spot is not None:
                    return spot
        todo = [(math.hypot(fp[0] - rx, fp[1] - ry), n) for n, fp in tables.items()
                if self.close_looked[n] == 0 and n not in self.failed_tables]
        for _, name in sorted(todo):
            spot = self.table_spot(name, tables[name])
            if spot is not None:
                return spot
        if self.ablation == "no_eim":
            return self.lattice_target(known)
        vp = self.explorer.next_viewpoint()
        if vp is None:
            return None
        x, y, yaw, label = vp
        return Decision("explore", x=x, y=y, yaw=yaw, frontier=label, reason="reveal the largest frontier nearby")

    def lattice_target(self, known: list[Seen]) -> Decision | None:
        """Without a floor plan: the nearest point of a 2 m lattice over what has been seen, not yet visited
        or found unreachable."""
        if not known:
            return None
        xy = np.array([s.xyz[:2] for s in known])
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        rx, ry, _ = self.robot.pose
        tried = self.visited + self.unreachable
        best = None
        for x in np.arange(lo[0], hi[0] + 1e-6, 2.0):
            for y in np.arange(lo[1], hi[1] + 1e-6, 2.0):
                if any(math.hypot(x - u, y - v) < 1.5 for u, v in tried):
                    continue
                d = math.hypot(x - rx, y - ry)
                if best is None or d < best[0]:
                    best = (d, float(x), float(y))
        if best is None:
            return None
        return Decision("explore", x=best[1], y=best[2], reason="next lattice point (no floor plan)")

    # ------------------------------------------------------------------ a chat model decides
    def candidates(self) -> list[dict]:
        """Positions offered to a model: table spots not looked at yet, and the best frontier."""
        out = []
        tables = self.tables()
        rx, ry, _ = self.robot.pose
        for _, name in sorted((math.hypot(fp[0] - rx, fp[1] - ry), n) for n, fp in tables.items()
                              if self.close_looked[n] == 0 and n not in self.failed_tables)[:6]:
            d = self.table_spot(name, tables[name])
            if d is not None:
                out.append({"position": [round(d.x, 2), round(d.y, 2)], "look_at": name,
                            "what": f"beside {name}, to look at its top"})
        if self.ablation != "no_eim":
            vp = self.explorer.next_viewpoint()
            if vp is not None:
                out.append({"position": [round(vp[0], 2), round(vp[1], 2)], "look_at": None,
                            "what": "a free cell at the edge of the unexplored floor (frontier)"})
        return out

    def model_decide(self, question: str, feedback: list[str], step: int) -> Decision:
        from meia.models.base import to_png

        cands = self.candidates()
        inputs = {"question": question, "step": step, "max_steps": self.max_steps, "pose": self.robot.pose,
                  "object_table": self.object_table_text(), "candidates": cands,
                  "visited": self.visited, "unreachable": self.unreachable, "feedback": feedback,
                  "tables": sorted(self.tables()), "floor_plan": self.ablation != "no_eim"}
        images = []
        if self.send_images:
            if self.ablation != "no_eim":
                from meia.agent.instruct import floor_plan_png

                png = floor_plan_png(self.memory)
                if png:
                    images.append(png)
            if self.last_view is not None:
                images.append(to_png(self.last_view.rgb))
        messages = self.role.messages(inputs)[0]
        reply = self.model.chat(messages, images=images or None, schema=self.role.schema())
        try:
            return self.role.parse(reply.text, inputs)
        except RoleError as exc:
            first = str(exc)
        fixed = self.role.repair_messages(messages, reply.text, [first])
        reply = self.model.chat(fixed, schema=self.role.schema())
        try:
            d = self.role.parse(reply.text, inputs)
            d.reason = (d.reason + f" (repaired after: {first})").strip()
            return d
        except RoleError as exc:
            return Decision("invalid", reason=f"{first}; after one repair round: {exc}")

    def object_table_text(self) -> str:
        rows = ["name  category  x  y  z  table"]
        tables = self.tables()
        for s in sorted(self.knowledge(), key=lambda s: s.name):
            if s.category in SETTING or s.category == "table" or s.category in vocabulary():
                t = self.table_of(s, tables) if s.category != "table" else "-"
                rows.append(f"{s.name}  {s.category}  {s.xyz[0]:.2f}  {s.xyz[1]:.2f}  {s.xyz[2]:.2f}  {t or '-'}")
        return "\n".join(rows) if len(rows) > 1 else "(empty: nothing seen yet)"


def _pose(p) -> list[float]:
    return [round(float(v), 3) for v in p]


class EqaRole(Role):
    """The ``eqa`` role: question + MEM + candidates + feedback -> an answer or the next position."""

    name = "eqa"
    template = "eqa"
    what = "decision"

    def __init__(self):
        super().__init__(None)

    def fields(self, inputs):
        cands = "\n".join(f"- {json.dumps(c)}" for c in inputs["candidates"]) or "- (none left)"
        x, y, yaw = inputs["pose"]
        return {"question": str(inputs["question"]).replace('"', "'"),
                "object_table": inputs["object_table"],
                "floor_plan": ("attached (first image: the labelled floor plan; white free, black occupied, grey unknown)"
                               if inputs.get("floor_plan") else "not available"),
                "pose": f"({x:.2f}, {y:.2f}), heading {yaw:.2f} rad", "candidates": cands,
                "tables": ", ".join(inputs["tables"]) or "(none seen)",
                "visited": ", ".join(f"({a:.2f}, {b:.2f})" for a, b in inputs["visited"]) or "(none)",
                "unreachable": ", ".join(f"({a:.2f}, {b:.2f})" for a, b in inputs["unreachable"]) or "(none)",
                "feedback": "\n".join(f"- {one_line(f, 300)}" for f in inputs["feedback"][-10:]) or "(none)",
                "step": inputs["step"] + 1, "max_steps": inputs["max_steps"]}

    def schema(self) -> dict:
        return {"title": "eqa_decision", "type": "object",
                "properties": {"thoughts": {"type": "string"}, "sufficient": {"type": "boolean"},
                               "answer": {"type": ["string", "null"]},
                               "position": {"type": ["array", "null"], "items": {"type": "number"}},
                               "look_at": {"type": ["string", "null"]}},
                "required": ["thoughts", "sufficient", "answer", "position", "look_at"]}

    def parse(self, text: str, inputs: dict | None = None) -> Decision:
        """A validated decision; `RoleError` says what is wrong (not JSON, no answer, a bad position ...)."""
        doc = _document(text, self.name)
        if not isinstance(doc, dict):
            raise RoleError(self.name, f"expected one JSON object, got {type(doc).__name__}")
        suff = doc.get("sufficient")
        if not isinstance(suff, bool):
            raise RoleError(self.name, "'sufficient' must be true or false")
        thoughts = doc.get("thoughts") if isinstance(doc.get("thoughts"), str) else ""
        if suff:
            ans = doc.get("answer")
            if not isinstance(ans, str) or not ans.strip() or len(ans) > 80:
                raise RoleError(self.name, "'sufficient' is true but 'answer' is not a short non-empty string")
            return Decision("answer", answer=" ".join(ans.split()), reason=one_line(thoughts, 300))
        pos = doc.get("position")
        if (not isinstance(pos, list) or len(pos) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                                  and math.isfinite(v) for v in pos)):
            raise RoleError(self.name, "'sufficient' is false, so 'position' must be [x, y] in metres")
        x, y = float(pos[0]), float(pos[1])
        if not (-1.0 <= x <= 25.0 and -1.0 <= y <= 20.0):
            raise RoleError(self.name, f"position ({x:.2f}, {y:.2f}) lies outside the cafe's map")
        look = doc.get("look_at")
        if look is not None:
            if not isinstance(look, str):
                raise RoleError(self.name, "'look_at' must be a table name or null")
            known = (inputs or {}).get("tables") or []
            if look not in known:
                raise RoleError(self.name, f"'look_at' names {look!r}, not a table in memory ({', '.join(known) or 'none'})")
        return Decision("explore", x=x, y=y, look_at=look, reason=one_line(thoughts, 300))


__all__ = ["ABLATIONS", "Decision", "EqaAgent", "EqaRole", "KINDS", "Question", "category_of_answer",
           "find_categories", "parse_question", "use_row", "uses", "vocabulary"]
