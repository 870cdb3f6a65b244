"""Rounds of the pipeline benchmark (issue 12): who comes in, what they want, what they ask, what goes wrong.

A round spec is a JSON-able dict, deterministic from ``(seed, index)``::

    {"id": "r003", "seed": 7, "index": 3, "split": "train",
     "group": {"size": 3, "profiles": ["student", "family", "tourist"], "wish": "window", "wish_text": "..."},
     "occupied": {"table_3": 2},          # other guests already seated when the round starts
     "setup": {"lights": "off", "curtains": "open", "ac": {"power": "on", "temperature": 24},
               "dirty_tables": ["{table}"]},
     "needs": [{"guest": 0, "need": "too_dark", "kind": "lights", "text": "...", "goals": [...], "vague": null}],
     "questions": [{"guest": 1, "id": "where_charger", "kind": "where", "target": "phone_charger", "text": "..."}],
     "anomalies": [{"kind": "spill", "when": "after_needs", "where": "floor",
                    "mention": {"own_table": "...", "other_table": "... by {table}."}}]}

``"{table}"`` stands for the table the group ends up at (chosen by the robot). A need's ``text`` is what the
guest says first; when ``vague`` is set, ``text`` is the vague wording (``vague["text"]``) and
``vague["answer"]`` is what the guest replies when the robot asks. ``setup`` (case setup keys) makes the needs
real: `apply_round` applies its device part (lights, curtains, AC) before the group arrives, `after_seating`
its table part (``dirty_tables``, ``spills_near``, ``garbage_near`` with ``{table}``) once the group sits.

The structure of a round (group, needs, questions, anomalies, occupied tables) depends only on ``(seed,
index)``; the wording on the split too: the train and held-out rounds of one seed are the same situations said
in different words. Guarantees (tests/sim/test_scenario.py): group sizes 1-6; a free table that fits the group
and its wish exists given the occupied ones (two free window tables when someone asks for one); no two needs
act on the same device or contradict; every question's target exists in `pipeline_scene`.

Anomalies: ``garbage`` or ``spill`` on the floor by the group's table (``own_table``) or by the nearest other
table (``floor``), or a ``chair`` of the group's table knocked out of place (a free chair; when the group fills
the table, the nearest table with a free chair). `inject_anomaly` makes one happen and returns the goal that
handling it means. Grading reads the world (``meia.eval``).
"""

from __future__ import annotations

import hashlib
import math
import random

from meia.data.guests import TABLE_SLOT, fill_table, load_profiles
from meia.domain import SETUP_KEYS, MESS_SETUP_KEYS
from meia.errors import BadInput
from meia.sim import guests as G
from meia.sim import layout as L

GROUP_SIZES = (1, 2, 3, 4, 5, 6)
SIZE_WEIGHTS = (15, 30, 20, 20, 8, 7)
WISH_SHARE = 0.6
"""Share of groups that ask for a kind of table."""
VAGUE_SHARE = 0.25
"""Share of needs (that have a vague wording) said vaguely first."""
DEVICE_KINDS = ("temperature", "lights", "curtains")
ANOMALY_KINDS = ("garbage", "spill", "chair")
ANOMALY_WHEN = ("after_seating", "after_needs")
DEVICE_SETUP_KEYS = tuple(k for k in SETUP_KEYS if k not in MESS_SETUP_KEYS)
BASE_SETUP = {"lights": "on", "curtains": "open"}
BACKGROUND_PROFILE = "regular"
SCENE_DISTRACTORS = 3
"""Addable objects besides the question targets that `pipeline_scene` puts on tables."""


def _rng(*parts) -> random.Random:
    digest = hashlib.sha256(":".join(str(p) for p in ("meia-round",) + parts).encode()).digest()
    return random.Random(int.from_bytes(digest[:8], "big"))


def _check_split(split: str) -> str:
    if split not in ("train", "heldout"):
        raise BadInput(f"unknown split {split!r}: use train or heldout")
    return split


def _check_index(index) -> int:
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise BadInput(f"bad round index {index!r}: expected a whole number >= 0")
    return index


def _tables() -> dict:
    return {t.name: t for t in L.table_specs()}


def suitable_free(size: int, wish: str | None, taken: dict) -> list[str]:
    """Free tables (nobody in `taken`) with at least `size` seats and the `wish` tag, in the default cafe."""
    feats = G.table_features()
    return [n for n, t in _tables().items()
            if not taken.get(n) and t.seats >= size and (wish is None or wish in feats[n])]


def _free_window_tables(taken: dict) -> list[str]:
    feats = G.table_features()
    return [n for n in _tables() if not taken.get(n) and "window" in feats[n]]


# ---------------------------------------------------------------- rounds
def make_round(seed: int, index: int, split: str = "train", profiles=None) -> dict:
    """Round `index` of the benchmark with `seed` in `split` (see the module docstring)."""
    seed = L.check_seed(seed)
    index = _check_index(index)
    split = _check_split(split)
    prof = load_profiles() if profiles is None else profiles
    rng, say = _rng(seed, index), _rng(seed, index, split)
    size = rng.choices(GROUP_SIZES, SIZE_WEIGHTS)[0]
    ids = sorted(p.id for p in prof.profiles)
    members = [rng.choice(ids) for _ in range(size)]
    lead = prof.profile(members[0])
    wish = rng.choice(lead.wishes) if lead.wishes and rng.random() < WISH_SHARE else None
    wish_text = say.choice(prof.wishes[wish].of(split)) if wish else None

    needs, setup = _needs(prof, members, rng, say, split)
    questions = _questions(prof, members, rng, say, split)
    wants_window = any(q["kind"] == "free_window_table" for q in questions)
    occupied = _occupied(rng, size, wish, wants_window)
    anomalies = _anomalies(rng, needs)
    for a in anomalies:
        m = prof.mentions[a["kind"]]
        a["mention"] = {"own_table": say.choice(m.own_table.of(split)), "other_table": say.choice(m.other_table.of(split))}
    return {"id": f"r{index:03d}", "seed": seed, "index": index, "split": split,
            "group": {"size": size, "profiles": members, "wish": wish, "wish_text": wish_text},
            "occupied": occupied, "setup": setup, "needs": needs, "questions": questions, "anomalies": anomalies}


def make_rounds(seed: int, n: int, split: str = "train", profiles=None) -> list[dict]:
    """Rounds ``0 .. n-1`` of `seed`."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise BadInput(f"bad number of rounds {n!r}: expected a whole number >= 1")
    prof = load_profiles() if profiles is None else profiles
    return [make_round(seed, i, split, prof) for i in range(n)]


def _needs(prof, members, rng, say, split):
    size = len(members)
    n = rng.choice((1, 2)) if size == 1 else rng.choice((2, 2, 3))
    out, kinds_used, setup = [], set(), {**BASE_SETUP, "ac": {"power": "on", "temperature": rng.randint(22, 26)}}
    for k in range(n):
        guest = k % size
        options = list(prof.profile(members[guest]).needs)
        rng.shuffle(options)
        chosen = None
        for nid in options:
            need = prof.need(nid)
            exclusive = need.kind in DEVICE_KINDS or need.kind in ("dirty_table", "spill")
            if exclusive and need.kind in kinds_used:
                continue
            if need.kind == "order" and any(o["need"] == nid for o in out):
                continue
            chosen = need
            break
        if chosen is None:  # every option clashes: an order nobody made yet, else a second one
            chosen = prof.need("water")
        kinds_used.add(chosen.kind)
        for key, value in chosen.setup.items():
            setup[key] = dict(value) if isinstance(value, dict) else (list(value) if isinstance(value, list) else value)
        text = say.choice(chosen.phrasings.of(split))
        vague = None
        if chosen.vague is not None and rng.random() < VAGUE_SHARE:
            c = say.choice(chosen.vague.of(split))
            vague = {"text": c.text, "answer": c.answer}
            text = c.text
        out.append({"guest": guest, "need": chosen.id, "kind": chosen.kind, "text": text,
                    "goals": [dict(g) for g in chosen.goals], "vague": vague})
    return out, setup


def _questions(prof, members, rng, say, split):
    size = len(members)
    n = rng.choice((0, 1, 1, 2))
    out, used = [], set()
    for k in range(n):
        guest = (size - 1 - k) % size
        options = [q for q in prof.profile(members[guest]).questions if q not in used]
        if not options:
            continue
        q = prof.question(rng.choice(options))
        used.add(q.id)
        out.append({"guest": guest, "id": q.id, "kind": q.kind, "target": q.target, "text": say.choice(q.phrasings.of(split))})
    return out


def _occupied(rng, size, wish, wants_window) -> dict:
    tables = _tables()
    names = sorted(tables, key=lambda n: int(n.split("_")[1]))
    for _ in range(100):
        k = rng.choice((0, 1, 2, 2, 3, 4))
        taken = {}
        for t in rng.sample(names, k):
            taken[t] = rng.randint(1, tables[t].seats)
        if not suitable_free(size, wish, taken):
            continue
        if wants_window and len(_free_window_tables(taken)) < 2:
            continue
        return {t: taken[t] for t in names if t in taken}
    return {}


def _anomalies(rng, needs) -> list[dict]:
    n = rng.choice((0, 1, 1, 2))
    own_floor_taken = any(nd["kind"] == "spill" for nd in needs)
    out, kinds = [], set()
    for _ in range(n):
        kind = rng.choice([k for k in ANOMALY_KINDS if k not in kinds])
        kinds.add(kind)
        when = rng.choice(ANOMALY_WHEN)
        if kind == "chair":
            where = "own_table"
        else:
            floor_used = any(a["where"] == "floor" for a in out)
            options = [w for w in ("own_table", "floor") if not (w == "own_table" and own_floor_taken)
                       and not (w == "floor" and floor_used)]
            if not options:
                continue
            where = rng.choice(options)
            own_floor_taken = own_floor_taken or where == "own_table"
        out.append({"kind": kind, "when": when, "where": where})
    return out


# ---------------------------------------------------------------- goals and setup of a round
def round_goals(spec: dict, table: str) -> list[dict]:
    """Every goal of the round's needs with ``{table}`` filled (anomalies' goals come from `inject_anomaly`)."""
    return [g for need in spec["needs"] for g in fill_table(need["goals"], table)]


def device_setup(spec: dict) -> dict:
    """The part of the round's setup that does not depend on the group's table."""
    return {k: v for k, v in spec.get("setup", {}).items() if k in DEVICE_SETUP_KEYS}


def apply_round(world, spec: dict) -> list:
    """Start round `spec` in `world`: a clean cafe, the round's device states, the other guests seated.

    Removes every guest, mess (dirt, spill, garbage) and served item left from before, puts every chair back
    home, applies the device part of ``setup`` (so ``ac`` goals count from the round's set-point), and seats
    the ``occupied`` groups (profile `BACKGROUND_PROFILE`). Returns those groups (`GuestGroup`).
    """
    G.remove_all(world)
    for name in [n for n, o in world.objects.items() if o.kind in ("dirt", "spill", "garbage")
                 or (o.kind == "item" and n != world.held)]:
        world.remove_object(name)
    for t in world.tables:
        for chair in world.chairs_of(t):
            world.straighten_chair(chair)
    world.set_up(device_setup(spec))
    groups = []
    for table, count in spec.get("occupied", {}).items():
        groups.append(G.seated_group(world, table, int(count), BACKGROUND_PROFILE))
    return groups


def after_seating(world, spec: dict, table: str) -> list[str]:
    """Make the table part of the round's setup real at the group's `table` (a dirty top, the guest's spill)."""
    world.check_table(table)
    made = []
    setup = fill_table(spec.get("setup", {}), table)
    for t in setup.get("dirty_tables", []):
        made.append(world.make_dirty(t))
    for t in setup.get("spills_near", []):
        made.append(world.make_spill(t))
    for t in setup.get("garbage_near", []):
        made.append(world.make_spill(t, kind="garbage"))
    return made


def _nearest_tables(world, table: str) -> list[str]:
    cx, cy = world.tables[table].center
    others = [t for t in world.tables if t != table]
    return sorted(others, key=lambda t: (round(math.dist(world.tables[t].center, (cx, cy)), 6), int(t.split("_")[1])))


def _at_home(world, chair: str) -> bool:
    hx, hy, _ = world.objects[chair].attrs["home"]
    p = world.position(chair)
    return math.hypot(p[0] - hx, p[1] - hy) < 0.05


def knock_chair(world, chair: str) -> None:
    """Push `chair` out of place the way `CafeWorld.misplace_chairs` does (away from its table, turned)."""
    obj = world.object(chair)
    t = world.tables[obj.table]
    hx, hy, hyaw = obj.attrs["home"]
    away = 1.0 if hy > t.center[1] else -1.0
    yaw = hyaw + 0.7
    world.client.resetBasePositionAndOrientation(obj.body, [hx + 0.25, hy + away * 0.4, 0],
                                                 [0, 0, math.sin(yaw / 2), math.cos(yaw / 2)])
    world.version += 1


def inject_anomaly(world, anomaly: dict, table: str) -> dict:
    """Make `anomaly` (one of a round's ``anomalies``) happen; `table` is the group's table.

    Returns ``{"kind", "table", "objects", "text", "goal"}``: the table it is at, the objects made or moved,
    what a guest says to point it out (from the spec's ``mention``: the own-table wording, or the other-table
    one with ``"table 7"`` filled in; None when the spec has no mention), and the goal that handling it means
    (``floor_clean`` or ``chairs_straight`` of that table).
    """
    world.check_table(table)
    kind, where = anomaly.get("kind"), anomaly.get("where", "own_table")
    if kind not in ANOMALY_KINDS:
        raise BadInput(f"unknown anomaly kind {kind!r} (kinds: {', '.join(ANOMALY_KINDS)})")
    if where not in ("own_table", "floor"):
        raise BadInput(f"unknown anomaly place {where!r}: use own_table or floor")
    if kind == "chair":
        for t in [table] + _nearest_tables(world, table):
            free = [c for c in G.free_chairs(world, t) if _at_home(world, c)]
            if free:
                knock_chair(world, free[0])
                return {"kind": kind, "table": t, "objects": [free[0]], "text": _mention(anomaly, t, table),
                        "goal": {"predicate": "chairs_straight", "target": t}}
        raise BadInput("no free chair to knock over anywhere")  # pragma: no cover - the cafe has 48 chairs
    t = table if where == "own_table" else _nearest_tables(world, table)[0]
    name = world.make_spill(t, kind=kind)
    return {"kind": kind, "table": t, "objects": [name], "text": _mention(anomaly, t, table),
            "goal": {"predicate": "floor_clean", "target": t}}


def _mention(anomaly: dict, where: str, table: str) -> str | None:
    """What a guest at `table` says about the anomaly at `where` (the spec's ``mention``), None without one."""
    m = anomaly.get("mention")
    if not m:
        return None
    if where == table:
        return m["own_table"]
    text = m["other_table"].replace(TABLE_SLOT, where.replace("_", " "))
    return text[:1].upper() + text[1:]


# ---------------------------------------------------------------- the scene
def question_targets(profiles=None) -> list[str]:
    """Every question target of the profiles (stations and addable categories), sorted."""
    prof = load_profiles() if profiles is None else profiles
    return sorted({q.target for q in prof.questions if q.target is not None})


def pipeline_scene(seed: int, profiles=None) -> dict:
    """The scene of a pipeline run: the default cafe plus one object of each addable category the questions
    ask about, and `SCENE_DISTRACTORS` others, each on a table top (the `meia.sim.scenes` format; build it with
    ``meia.sim.scenes.build_scene``). Deterministic from `seed`."""
    from meia.sim.catalogue import ADDABLE  # noqa: PLC0415
    from meia.sim.scenes import TableTop, addable_on_tables, tables  # noqa: PLC0415

    seed = L.check_seed(seed)
    rng = _rng("scene", seed)
    wanted = [c for c in question_targets(profiles) if c in ADDABLE]
    pool = sorted(c for c in addable_on_tables() if c not in wanted)
    rng.shuffle(pool)
    names = sorted(tables(), key=lambda n: int(n.split("_")[1]))
    tops = {}
    objects = []

    def put(cat) -> bool:
        for tname in rng.sample(names, len(names)):
            top = tops.setdefault(tname, TableTop(tables()[tname]))
            spot = top.place(cat, rng, tries=80)
            if spot is None:
                continue
            x, y, yaw = spot
            top.take(cat, x, y, yaw)
            objects.append({"name": f"{cat}_1", "category": cat, "table": tname,
                            "position": [x, y, round(top.table.height, 3)], "yaw": yaw})
            return True
        return False

    for cat in wanted:
        if not put(cat):  # pragma: no cover - the targets are small things that fit on every table
            raise RuntimeError(f"pipeline scene {seed}: no table has room for a {cat}")
    extra = 0
    for cat in pool:
        if extra == SCENE_DISTRACTORS:
            break
        extra += put(cat)
    return {"id": f"pipeline_{seed:03d}", "seed": seed, "objects": objects}


def scene_has(scene: dict, target: str) -> bool:
    """Whether `target` (a station name or an addable category) is in the cafe of `scene`."""
    from meia.domain import STATIONS  # noqa: PLC0415

    return target in STATIONS or any(o["category"] == target for o in scene["objects"])


__all__ = ["ANOMALY_KINDS", "ANOMALY_WHEN", "TABLE_SLOT", "after_seating", "apply_round", "device_setup",
           "inject_anomaly", "knock_chair", "make_round", "make_rounds", "pipeline_scene", "question_targets",
           "round_goals", "scene_has", "suitable_free"]
