"""The EQA dataset ``eqa-v1``: scenes, template questions with answers from the scene's truth, and its checks.

Format: DESIGN section 6, with a few extra fields a question carries so that its answer can be re-derived
and its objects checked (``objects``: the objects the question names; ``evidence``: the added objects the
answer rests on; ``category`` for the existence templates; ``use`` for the affordance template)::

    {"version": 1, "name": "eqa-v1", "seed": 0,
     "scenes": [{"id": "scene_000", "seed": 0, "objects": [{"name": ..., "category": ..., "table": ...,
                 "position": [x, y, z], "yaw": ...}]}],
     "questions": [{"id": "q_00000", "scene": "scene_000", "type": "location", "template": "same_table_item",
                    "question": "What is the item on the same table as the teapot?", "answer": "vase",
                    "objects": ["teapot_1"], "evidence": ["vase_1"]}],
     "visibility": {...}}

Generation (`generate_dataset`) is seeded and fast (no physics): scene ``i`` has seed ``1000 * seed + i`` and
its objects come from `meia.sim.scenes.generate_objects`; each of the five templates gets three questions a
scene. The four yes/no templates answer yes twice in every other scene and once in the others (so 50 % over an
even number of scenes). The ``visibility`` section is recorded by `meia.eqa.visibility` (rendering; slow), once.

What an answer means:

* ``same_table_item``: the category of the one *other added object* on the named object's table (the table's
  own setting - plates, cups, cutlery, napkins and its decoration - is the cafe's, not "an item").
* ``same_table``: yes when both named objects stand on one table.
* ``closer``: yes when the floor-plane distance from the first object to the second is smaller than to the
  third; asked only when the two distances differ by at least `CLOSER_MARGIN_M`.
* ``exists``: yes when anything of that category is physically in the scene, base cafe included; asked only
  about categories the generator may add (never about the base cafe's books, candles, salt shakers, sugar bowls,
  vases: those are always there).
* ``affordance``: yes when something in the scene serves the use (`meia.eqa.affordances`); asked only when
  exactly one added thing or nothing does.
"""

from __future__ import annotations

import itertools
import json
import math
import random
from collections import Counter, defaultdict
from pathlib import Path

from meia.errors import BadInput

VERSION = 1
NAME = "eqa-v1"
QUESTIONS_PER_TEMPLATE = 3
CLOSER_MARGIN_M = 0.5
BALANCE = (0.45, 0.55)
MAX_SCENES = 1000

TEMPLATES = {
    "same_table_item": ("location", "What is the item on the same table as the {0}?"),
    "same_table": ("location", "Are the {0} and the {1} on the same table?"),
    "closer": ("comparing", "Is the {0} closer to the {1} than to the {2}?"),
    "exists": ("existence", "Is there any {0} in the cafe?"),
    "affordance": ("existence", "Is there anything in the cafe that I can use to {0}?"),
}
"""Template id -> (question type, wording): the paper's Table 1."""

YES_NO = ("same_table", "closer", "exists", "affordance")


def words(category: str) -> str:
    """How a question names a category (``bread_knife`` -> ``bread knife``)."""
    return category.replace("_", " ")


def render(template: str, *slots: str) -> str:
    return TEMPLATES[template][1].format(*slots)


# ---------------------------------------------------------------- what a scene holds
class SceneFacts:
    """The truth of one scene, for answers and checks: added objects, what the base cafe holds."""

    def __init__(self, scene: dict):
        from meia.sim.scenes import base_things  # noqa: PLC0415

        self.scene = scene
        self.objects = {o["name"]: o for o in scene["objects"]}
        self.base = base_things()
        self.added = Counter(o["category"] for o in scene["objects"])
        self.by_table = defaultdict(list)
        for o in scene["objects"]:
            self.by_table[o["table"]].append(o["name"])

    def present(self) -> set:
        return set(self.added) | set(self.base)

    def nameable(self, name: str) -> bool:
        """`name` is the one thing of its category in the scene, so "the <category>" names it."""
        cat = self.objects[name]["category"]
        return self.added[cat] == 1 and cat not in self.base

    def distance(self, a: str, b: str) -> float:
        pa, pb = self.objects[a]["position"], self.objects[b]["position"]
        return math.hypot(pa[0] - pb[0], pa[1] - pb[1])

    def others_on_table(self, name: str) -> list[str]:
        return [n for n in self.by_table[self.objects[name]["table"]] if n != name]

    def serving_present(self, use) -> set:
        return set(use.serving) & self.present()


def derive(facts: SceneFacts, q: dict) -> str:
    """The answer to question `q` in the scene, from the scene's truth and the question's fields.

    Raises:
        ValueError: the question is not answerable unambiguously in this scene (the message says why).
    """
    from meia.eqa.affordances import use_row  # noqa: PLC0415

    t = q.get("template")
    if t not in TEMPLATES:
        raise ValueError(f"unknown template {t!r}")
    objs = list(q.get("objects") or [])
    for n in objs:
        if n not in facts.objects:
            raise ValueError(f"names {n!r}, which is not an added object of the scene")
        if not facts.nameable(n):
            raise ValueError(f"'the {words(facts.objects[n]['category'])}' is not unique in the scene")
    cat = lambda n: facts.objects[n]["category"]  # noqa: E731
    need = {"same_table_item": 1, "same_table": 2, "closer": 3, "exists": 0, "affordance": 0}[t]
    if len(objs) != need or len(set(objs)) != need:
        raise ValueError(f"{t} names {need} distinct objects, got {objs}")
    if t == "same_table_item":
        others = facts.others_on_table(objs[0])
        if len(others) != 1:
            raise ValueError(f"{len(others)} other added objects share the table of {objs[0]}")
        return cat(others[0])
    if t == "same_table":
        return "yes" if facts.objects[objs[0]]["table"] == facts.objects[objs[1]]["table"] else "no"
    if t == "closer":
        d1, d2 = facts.distance(objs[0], objs[1]), facts.distance(objs[0], objs[2])
        if abs(d1 - d2) < CLOSER_MARGIN_M:
            raise ValueError(f"distances {d1:.2f} and {d2:.2f} m differ by less than {CLOSER_MARGIN_M} m")
        return "yes" if d1 < d2 else "no"
    if t == "exists":
        c = q.get("category")
        if not isinstance(c, str):
            raise ValueError("exists question without a category")
        if c in facts.base:
            raise ValueError(f"the base cafe holds {c} in every scene")
        return "yes" if facts.added[c] else "no"
    use = use_row(q.get("use", ""))
    here = facts.serving_present(use)
    if not here:
        return "no"
    if len(here) == 1 and next(iter(here)) in facts.added and next(iter(here)) not in facts.base \
            and facts.added[next(iter(here))] == 1:
        return "yes"
    raise ValueError(f"the use {use.use!r} is served by {sorted(here)} in the scene (not exactly one added object)")


def expected_text(facts: SceneFacts, q: dict) -> str:
    t = q["template"]
    if t in ("exists",):
        return render(t, words(q["category"]))
    if t == "affordance":
        return render(t, q["use"])
    return render(t, *(words(facts.objects[n]["category"]) for n in q["objects"]))


def evidence(facts: SceneFacts, q: dict) -> list[str]:
    """The added objects an answer rests on (beyond those the question names)."""
    from meia.eqa.affordances import use_row  # noqa: PLC0415

    t = q["template"]
    if t == "same_table_item":
        return facts.others_on_table(q["objects"][0])
    if t == "exists":
        return [n for n, o in facts.objects.items() if o["category"] == q["category"]]
    if t == "affordance":
        here = facts.serving_present(use_row(q["use"]))
        return [n for n, o in facts.objects.items() if o["category"] in here]
    return []


# ---------------------------------------------------------------- generation
def yes_count(scene_index: int, template: str) -> int:
    """How many of a scene's three questions of a yes/no `template` answer yes (2 or 1, alternating)."""
    return 2 if (scene_index + YES_NO.index(template)) % 2 == 0 else 1


def _spread(rng: random.Random, candidates: list, n: int, key) -> list:
    """`n` candidates, shuffled, preferring ones whose `key`s were not used yet."""
    pool = list(candidates)
    rng.shuffle(pool)
    chosen, used = [], set()
    for strict in (True, False):
        for c in pool:
            if len(chosen) == n:
                return chosen
            if c in chosen or (strict and key(c) & used):
                continue
            chosen.append(c)
            used |= key(c)
    return chosen


def scene_questions(scene: dict, scene_index: int) -> list[dict]:
    """The 15 questions (3 a template) of one scene, without ids; deterministic from the scene's seed."""
    from meia.eqa.affordances import affordances  # noqa: PLC0415
    from meia.sim.scenes import addable_on_tables  # noqa: PLC0415

    facts = SceneFacts(scene)
    rng = random.Random(f"{NAME}/questions/{scene['seed']}")
    names = [n for n in facts.objects if facts.nameable(n)]
    cat = lambda n: facts.objects[n]["category"]  # noqa: E731
    out: list[dict] = []

    def add(template, objs=(), **extra):
        q = {"template": template, "objects": list(objs), **extra}
        q["answer"] = derive(facts, q)
        q["question"] = expected_text(facts, q)
        out.append(q)

    def need(template, got, n):
        if len(got) < n:
            raise RuntimeError(f"scene {scene['id']}: only {len(got)} candidates for {template}")

    # location: what is on the same table
    anchors = [n for n in names if len(facts.others_on_table(n)) == 1 and facts.nameable(facts.others_on_table(n)[0])]
    picked = _spread(rng, anchors, QUESTIONS_PER_TEMPLATE, lambda n: {facts.objects[n]["table"]})
    need("same_table_item", picked, QUESTIONS_PER_TEMPLATE)
    for n in picked:
        add("same_table_item", [n])
    # location: same table or not
    pairs = [p for p in itertools.combinations(names, 2)]
    same = [p for p in pairs if facts.objects[p[0]]["table"] == facts.objects[p[1]]["table"]]
    diff = [p for p in pairs if p not in same]
    k = yes_count(scene_index, "same_table")
    yes = _spread(rng, same, k, set)
    no = _spread(rng, diff, QUESTIONS_PER_TEMPLATE - k, set)
    need("same_table", yes + no, QUESTIONS_PER_TEMPLATE)
    for p in _ordered(rng, yes + no):
        add("same_table", list(p) if rng.random() < 0.5 else list(p[::-1]))
    # comparing: closer
    triples = [(a, b, c) for a in names for b, c in itertools.permutations([n for n in names if n != a], 2)
               if abs(facts.distance(a, b) - facts.distance(a, c)) >= CLOSER_MARGIN_M]
    k = yes_count(scene_index, "closer")
    yes = _spread(rng, [t for t in triples if facts.distance(t[0], t[1]) < facts.distance(t[0], t[2])], k, lambda t: {t[0]})
    no = _spread(rng, [t for t in triples if facts.distance(t[0], t[1]) > facts.distance(t[0], t[2])], QUESTIONS_PER_TEMPLATE - k,
                 lambda t: {t[0]} | {x[0] for x in yes})
    need("closer", yes + no, QUESTIONS_PER_TEMPLATE)
    for t in _ordered(rng, yes + no):
        add("closer", list(t))
    # existence: is there any
    k = yes_count(scene_index, "exists")
    present = sorted({cat(n) for n in names})
    absent = [c for c in addable_on_tables() if c not in facts.added and c not in facts.base]
    chosen = rng.sample(present, k) + rng.sample(absent, QUESTIONS_PER_TEMPLATE - k)
    for c in _ordered(rng, chosen):
        add("exists", category=c)
    # existence: anything I can use to
    k = yes_count(scene_index, "affordance")
    rows = affordances()
    tables_ok = set(addable_on_tables())
    yes_rows = [u for u in rows if u.category in present and facts.serving_present(u) == {u.category}]
    no_rows = [u for u in rows if u.category in tables_ok and not facts.serving_present(u)]
    yes = _spread(rng, yes_rows, k, lambda u: {u.category})
    no = _spread(rng, no_rows, QUESTIONS_PER_TEMPLATE - k, lambda u: {u.category})
    need("affordance", yes + no, QUESTIONS_PER_TEMPLATE)
    for u in _ordered(rng, yes + no):
        add("affordance", use=u.use, category=u.category)
    for q in out:
        q["evidence"] = evidence(facts, q)
    return out


def _ordered(rng: random.Random, items: list) -> list:
    items = list(items)
    rng.shuffle(items)
    return items


def scene_seed(dataset_seed: int, index: int) -> int:
    return MAX_SCENES * dataset_seed + index


def generate_dataset(n_scenes: int = 70, seed: int = 0) -> dict:
    """The dataset: `n_scenes` generated scenes and 15 questions each (no visibility record)."""
    from meia.sim.scenes import generate_objects  # noqa: PLC0415

    if isinstance(n_scenes, bool) or not isinstance(n_scenes, int) or not 1 <= n_scenes <= MAX_SCENES:
        raise BadInput(f"bad number of scenes {n_scenes!r}: expected 1 ... {MAX_SCENES}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < (2 ** 32) // MAX_SCENES:
        raise BadInput(f"bad dataset seed {seed!r}: expected an integer in [0, {(2 ** 32) // MAX_SCENES})")
    scenes, questions = [], []
    for i in range(n_scenes):
        s = scene_seed(seed, i)
        scene = {"id": f"scene_{i:03d}", "seed": s, "objects": generate_objects(s)}
        scenes.append(scene)
        for q in scene_questions(scene, i):
            t = q["template"]
            row = {"id": f"q_{len(questions):05d}", "scene": scene["id"], "type": TEMPLATES[t][0], "template": t,
                   "question": q["question"], "answer": q["answer"], "objects": q["objects"], "evidence": q["evidence"]}
            for extra in ("category", "use"):
                if extra in q:
                    row[extra] = q[extra]
            questions.append(row)
    return {"version": VERSION, "name": NAME, "seed": seed, "scenes": scenes, "questions": questions}


# ---------------------------------------------------------------- checks
def balance(data: dict) -> dict:
    """Per yes/no template: yes, no and the yes share."""
    out = {}
    for t in YES_NO:
        answers = [q["answer"] for q in data["questions"] if q["template"] == t]
        y = answers.count("yes")
        out[t] = {"yes": y, "no": len(answers) - y, "share_yes": round(y / len(answers), 4) if answers else None}
    return out


def check_dataset(data: dict, require_visibility: bool = False) -> dict:
    """Check a dataset as the paper's manual inspection did; returns ``{"ok", "problems", "balance", "counts"}``.

    * every scene is valid (objects on existing tables, on the top, not overlapping anything);
    * every question's scene exists, its type matches its template, its wording is the template's with the
      named things, and its answer is the one `derive` finds in the scene (which also proves it unique:
      named objects are the only ones of their category, ``same_table_item`` has exactly one other added object
      on that table, ``closer`` distances differ by >= `CLOSER_MARGIN_M`, a use is served by one added object or
      by nothing);
    * ids are unique, no scene asks the same question twice, each scene has 3 questions a template;
    * yes/no share per template in 45-55 % (or yes and no differ by at most one, for tiny sets);
    * with a ``visibility`` section (or `require_visibility`): every object a question names or rests on was seen
      by the head camera from a reachable pose with at least ``min_pixels`` segmentation pixels, and rests within
      1 cm of where it was placed.
    """
    from meia.sim.scenes import validate_scene  # noqa: PLC0415

    problems: list[str] = []
    facts = {}
    for sc in data.get("scenes", []):
        try:
            norm = validate_scene(sc)
        except BadInput as exc:
            problems.append(str(exc))
            continue
        if sc.get("id") in facts:
            problems.append(f"scene id {sc.get('id')} appears twice")
        facts[sc["id"]] = SceneFacts(norm)
    ids = Counter(q.get("id") for q in data.get("questions", []))
    problems += [f"question id {i} appears {n} times" for i, n in ids.items() if n > 1]
    per_scene = defaultdict(Counter)
    texts = defaultdict(Counter)
    for q in data.get("questions", []):
        qid = q.get("id")
        f = facts.get(q.get("scene"))
        if f is None:
            problems.append(f"{qid}: no scene {q.get('scene')!r}")
            continue
        t = q.get("template")
        if t not in TEMPLATES:
            problems.append(f"{qid}: unknown template {t!r}")
            continue
        if q.get("type") != TEMPLATES[t][0]:
            problems.append(f"{qid}: type {q.get('type')!r} but template {t} is {TEMPLATES[t][0]}")
        per_scene[q["scene"]][t] += 1
        texts[q["scene"]][q.get("question")] += 1
        try:
            ans = derive(f, q)
        except (ValueError, BadInput) as exc:
            problems.append(f"{qid}: {exc}")
            continue
        if ans != q.get("answer"):
            problems.append(f"{qid}: answer {q.get('answer')!r} but the scene says {ans!r}")
        if q.get("question") != expected_text(f, q):
            problems.append(f"{qid}: wording {q.get('question')!r} is not the template's {expected_text(f, q)!r}")
        if "evidence" in q and sorted(q["evidence"]) != sorted(evidence(f, q)):
            problems.append(f"{qid}: evidence {q['evidence']} but the scene says {evidence(f, q)}")
    for sid in facts:
        for t in TEMPLATES:
            if per_scene[sid][t] != QUESTIONS_PER_TEMPLATE:
                problems.append(f"{sid}: {per_scene[sid][t]} {t} questions, expected {QUESTIONS_PER_TEMPLATE}")
        problems += [f"{sid}: asks {text!r} {n} times" for text, n in texts[sid].items() if n > 1]
    bal = balance(data)
    for t, b in bal.items():
        if b["share_yes"] is None:
            continue
        if not (BALANCE[0] <= b["share_yes"] <= BALANCE[1] or abs(b["yes"] - b["no"]) <= 1):
            problems.append(f"{t}: {b['yes']} yes / {b['no']} no is outside {BALANCE[0]:.0%}-{BALANCE[1]:.0%}")
    vis = data.get("visibility")
    if vis is None and require_visibility:
        problems.append("no visibility record")
    if vis is not None:
        problems += _check_visibility(data, vis)
    counts = {"scenes": len(data.get("scenes", [])), "questions": len(data.get("questions", [])),
              "by_type": dict(Counter(q.get("type") for q in data.get("questions", []))),
              "by_template": dict(Counter(q.get("template") for q in data.get("questions", [])))}
    return {"ok": not problems, "problems": problems, "balance": bal, "counts": counts}


def _check_visibility(data: dict, vis: dict) -> list[str]:
    problems = []
    min_px = vis.get("min_pixels", 0)
    scenes = vis.get("scenes", {})
    for q in data.get("questions", []):
        rec = scenes.get(q.get("scene"))
        if rec is None:
            problems.append(f"{q.get('id')}: scene {q.get('scene')} has no visibility record")
            continue
        for n in list(q.get("objects", [])) + list(q.get("evidence", [])):
            r = rec.get(n)
            if r is None:
                problems.append(f"{q.get('id')}: no visibility record of {n}")
            elif r.get("pixels", 0) < min_px:
                problems.append(f"{q.get('id')}: {n} shows {r.get('pixels', 0)} px at best (< {min_px}) from where the robot can stand")
            elif r.get("settle_mm", 0) > 10:
                problems.append(f"{q.get('id')}: {n} moved {r['settle_mm']} mm when let fall")
    return sorted(set(problems))


# ---------------------------------------------------------------- files
def dumps(data: dict) -> str:
    """The canonical text of a dataset: one scene, question or visibility record a line (stable bytes)."""
    def one(v):
        return json.dumps(v, ensure_ascii=True, separators=(", ", ": "))

    lines = ["{"]
    keys = list(data)
    for k, key in enumerate(keys):
        comma = "," if k < len(keys) - 1 else ""
        v = data[key]
        if key in ("scenes", "questions") and isinstance(v, list):
            body = ",\n".join("  " + one(x) for x in v)
            lines.append(f" {one(key)}: [\n{body}\n ]{comma}")
        elif key == "visibility" and isinstance(v, dict):
            inner = []
            for j, (vk, vv) in enumerate(v.items()):
                c2 = "," if j < len(v) - 1 else ""
                if vk == "scenes" and isinstance(vv, dict):
                    body = ",\n".join(f"   {one(sid)}: {one(rec)}" for sid, rec in vv.items())
                    inner.append(f"  {one(vk)}: {{\n{body}\n  }}{c2}")
                else:
                    inner.append(f"  {one(vk)}: {one(vv)}{c2}")
            lines.append(f" {one(key)}: {{\n" + "\n".join(inner) + f"\n }}{comma}")
        else:
            lines.append(f" {one(key)}: {one(v)}{comma}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_dataset(data: dict, path) -> Path:
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(data), encoding="utf-8")
    return path


def packaged_path():
    """Where the packaged ``eqa-v1.json`` is (a Traversable)."""
    from importlib.resources import files  # noqa: PLC0415

    return files("meia.data") / "eqa-v1.json"


def load_dataset(path=None) -> dict:
    """A dataset file in the DESIGN format, checked for what a runner needs (default: the packaged eqa-v1).

    Raises:
        BadInput: the file is missing or not JSON, has another version, has a scene with an unknown category or
            a table that does not exist (see `meia.sim.scenes.validate_scene`), or a question whose scene is not
            in the file or whose template is unknown.
    """
    from meia.sim.scenes import validate_scene  # noqa: PLC0415

    if path is None:
        text = packaged_path().read_text(encoding="utf-8")
        where = "the packaged eqa-v1.json"
    else:
        from meia.common.inputs import read_text  # noqa: PLC0415 - the one checked path for input files

        p = Path(path)
        where = str(p)
        if not p.exists():
            raise BadInput(f"no dataset file {where}")
        text = read_text(p, "dataset")
    from meia.common.inputs import parse_json  # noqa: PLC0415

    data = parse_json(text, f"dataset {where}")
    if not isinstance(data, dict):
        raise BadInput(f"dataset {where}: expected an object with version, scenes and questions")
    if data.get("version") != VERSION:
        raise BadInput(f"dataset {where} has version {data.get('version')!r}; this meia reads version {VERSION}")
    scenes, questions = data.get("scenes"), data.get("questions")
    if not isinstance(scenes, list) or not isinstance(questions, list):
        raise BadInput(f"dataset {where}: 'scenes' and 'questions' must be lists")
    norm, ids = [], set()
    for sc in scenes:
        s = validate_scene(sc)
        if s["id"] in ids:
            raise BadInput(f"dataset {where}: scene id {s['id']} appears twice")
        ids.add(s["id"])
        norm.append(s)
    for k, q in enumerate(questions):
        if not isinstance(q, dict):
            raise BadInput(f"dataset {where}: question {k} is not an object")
        qid = q.get("id", f"#{k}")
        for f in ("scene", "question", "answer"):
            if not isinstance(q.get(f), str):
                raise BadInput(f"dataset {where}: question {qid} has no {f}")
        if q["scene"] not in ids:
            raise BadInput(f"dataset {where}: question {qid} is about scene {q['scene']!r}, which the file does not have")
        if q.get("template") is not None and q["template"] not in TEMPLATES:
            raise BadInput(f"dataset {where}: question {qid} has unknown template {q['template']!r}; "
                           f"templates are {', '.join(TEMPLATES)}")
    return {**data, "scenes": norm}
