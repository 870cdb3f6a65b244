"""The eqa-v1 benchmark: episodes, grading, metrics and the paper's two EQA tables.

Metrics (DESIGN section 5), averaged per question and reported per question type:

* ACC: answers equal to the dataset's after normalisation (`normalise`: yes/no words; a category named
  with or without article, plural, underscores);
* EC: moves to a new exploration position planned by the model (every planned move the robot set off on,
  reachable or not; the first look-around at the start is not counted);
* UPC: planned positions that turned out unreachable (a subset of EC);
* PL: centimetres driven from receiving the question to answering (odometry).

Protocols: ``single`` (memory emptied before each question, the robot starts at the door: one episode per
question) and ``multi`` (memory, notes and map knowledge kept across a scene's questions, the robot goes on
from where it answered the last one: one episode per scene, its questions in dataset order). Ablations
(``no_mem``, ``no_elm``, ``no_eim``, defined in `meia.agent.eqa`) run single-round, one episode per question;
the ``full`` row of the ablation table is the single-round run.

Scenes: the first `scenes` scenes of the file (the paper protocol: ``scenes=6``, 90 questions; scene_000 to
scene_005 of eqa-v1). The simulator is read here only to build the scene and to put the robot at the door.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

from meia.errors import BadInput

MODES = ("single", "multi")
TYPES = ("location", "comparing", "existence")
ABLATION_ROWS = ("no_mem", "no_elm", "no_eim")
_YES = {"yes", "y", "true", "yeah", "yep", "correct", "indeed", "sure"}
_NO = {"no", "n", "false", "nope", "not", "none", "nothing"}


def normalise(answer) -> str:
    """``"Yes, it is."`` -> ``yes``; ``"A bread knife"`` / ``"bread_knife"`` -> ``bread_knife``; else lower words."""
    from meia.agent.eqa import category_of_answer

    text = " ".join(re.sub(r"[^a-z0-9_ ]", " ", str(answer or "").lower()).split())
    first = text.split(" ", 1)[0] if text else ""
    if first in _YES:
        return "yes"
    if first in _NO or text in ("there is not", "there isn t"):
        return "no"
    cat = category_of_answer(text)
    return cat if cat is not None else text


def correct(predicted, gold) -> bool:
    return normalise(predicted) == normalise(gold)


# ---------------------------------------------------------------- episodes
_DATA: dict = {}


def _dataset(path):
    from meia.eqa.dataset import load_dataset

    key = str(path) if path else "<packaged>"
    if key not in _DATA:
        _DATA[key] = load_dataset(Path(path) if path else None)
    return _DATA[key]


def _modes(mode) -> list[str]:
    items = mode if isinstance(mode, (list, tuple)) else str(mode).split(",")
    out = [m.strip() for m in items if str(m).strip()]
    bad = [m for m in out if m not in MODES]
    if bad or not out:
        raise BadInput(f"bad mode {mode!r}: give single, multi or single,multi")
    return list(dict.fromkeys(out))


def episodes(dataset=None, scenes=6, mode="single,multi", ablations=False, model="builtin", max_steps=40,
             base_url=None) -> list[dict]:
    """Episodes of a run: single-round questions, multi-round scenes, ablation questions."""
    if isinstance(scenes, bool) or not isinstance(scenes, int) or scenes < 1:
        raise BadInput(f"option scenes must be an integer >= 1, got {scenes!r}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise BadInput(f"option max_steps must be an integer >= 1, got {max_steps!r}")
    from meia.models.registry import parse_spec

    parse_spec(model)
    data = _dataset(dataset)
    if scenes > len(data["scenes"]):
        raise BadInput(f"--scenes {scenes} is larger than the dataset ({len(data['scenes'])} scenes in "
                       f"{dataset or 'the packaged eqa-v1'})")
    chosen = [s["id"] for s in data["scenes"][:scenes]]
    qs = {sid: [q["id"] for q in data["questions"] if q["scene"] == sid] for sid in chosen}
    modes = _modes(mode)
    out = []
    rows = ("full", *ABLATION_ROWS) if ablations else ("full",)
    if "single" in modes or ablations:  # a question's ablation rows beside it: a partial run stays comparable
        out += [{"id": f"single/{q}" if a == "full" else f"{a}/{q}", "mode": "single", "ablation": a, "scene": s,
                 "questions": [q]} for s in chosen for q in qs[s] for a in rows]
    if "multi" in modes:
        out += [{"id": f"multi/{s}", "mode": "multi", "ablation": "full", "scene": s, "questions": qs[s]}
                for s in chosen if qs[s]]
    return out


_WORLD: dict = {}


def _scene_world(scene: dict):
    """This process's cafe with `scene`'s objects (one world reused: clear, add, robot to the door)."""
    from meia.sim.layout import START_POSE
    from meia.sim.scenes import build_scene, clear_scene

    world = _WORLD.get("world")
    if world is None:
        world = _WORLD["world"] = build_scene(scene)
    else:
        clear_scene(world)
        build_scene(scene, world=world)
    world.robot.set_base_pose(*START_POSE)
    world.robot.path_length_m = 0.0
    return world


def _to_door(world) -> None:
    from meia.sim.layout import START_POSE

    world.robot.set_base_pose(*START_POSE)


def decisions(trace: list[dict], forced: bool = False, reason_chars: int = 100) -> list[dict]:
    """The loop's decisions from its trace, compact, one dict each: ``step``, ``skill`` (``answer``, ``explore``
    or ``invalid``), ``args`` (the answer, or the position and the table to look at closely), ``reason`` (cut to
    `reason_chars`); an explore decision also gets its move's outcome: ``reached``, ``m`` (metres driven) and,
    when not reached, ``why``. With `forced` (the loop ran out of steps) the last answer is marked ``forced``."""
    from meia.models.base import one_line

    out: list[dict] = []
    for t in trace:
        if t["event"] == "decision":
            args = {k: t[k] for k in ("answer", "position", "look_at") if t.get(k) is not None}
            out.append({"step": t["step"], "skill": t["kind"], "args": args,
                        "reason": one_line(t.get("reason") or "", reason_chars)})
        elif t["event"] == "move" and out and out[-1]["skill"] == "explore":
            out[-1].update({"reached": bool(t["ok"]), "m": t["length_m"]})
            if not t["ok"]:
                out[-1]["why"] = one_line(t.get("reason") or "", reason_chars)
    if forced and out and out[-1]["skill"] == "answer":
        out[-1]["forced"] = True
    return out


def run_questions(world, questions: list[dict], mode: str = "single", ablation: str = "full", model=None,
                  max_steps: int = 40) -> list[dict]:
    """Ask `questions` of one scene in `world` with the answer loop; one graded row each."""
    from meia.agent.eqa import EqaAgent
    from meia.perception.memory import MultimodalMemory

    memory = MultimodalMemory()
    agent = EqaAgent(world.robot_io(), memory, model=model, ablation=ablation, max_steps=max_steps)
    rows = []
    for k, q in enumerate(questions):
        if mode == "single" and k > 0:
            _to_door(world)
            agent.reset()
        t0 = time.perf_counter()
        before = agent.update_seconds()
        row = {"qid": q["id"], "type": q["type"], "template": q["template"], "question": q["question"],
               "gold": q["answer"]}
        try:
            res = agent.ask(q["question"])
        except BadInput as exc:  # a question the reasoner cannot read: answered wrong, the scene goes on
            rows.append({**row, "answer": None, "correct": False, "understood": False, "error": str(exc),
                         "ec": 0, "upc": 0, "pl_cm": 0.0, "forced": False,
                         "seconds": round(time.perf_counter() - t0, 2), "update_seconds": 0.0, "notes_only": 0,
                         "positions": [], "parsed": None, "decisions": []})
            continue
        secs = time.perf_counter() - t0
        upd = agent.update_seconds() - before
        rows.append({**row, "answer": res["answer"], "correct": correct(res["answer"], q["answer"]), "understood": True,
                     "ec": res["ec"], "upc": res["upc"], "pl_cm": res["pl_cm"], "forced": res["forced"],
                     "seconds": round(secs, 2), "update_seconds": round(upd, 2),
                     "notes_only": res["notes_only"],
                     "positions": res["positions"], "parsed": res.get("parsed"),
                     "decisions": decisions(res["trace"], bool(res["forced"]))})
    return rows


def episode(ep: dict, config: dict) -> dict:
    """One episode of eqa-v1 (see `episodes`)."""
    from meia.eval.planning import model_from_config

    data = _dataset(config.get("dataset"))
    scene = next(s for s in data["scenes"] if s["id"] == ep["scene"])
    by_id = {q["id"]: q for q in data["questions"]}
    model = model_from_config(config)  # builtin, or openai:<model> (with --base-url for any compatible server)
    world = _scene_world(scene)
    rows = run_questions(world, [by_id[q] for q in ep["questions"]], ep["mode"], ep["ablation"], model,
                         int(config.get("max_steps", 40)))
    return {"mode": ep["mode"], "ablation": ep["ablation"], "scene": ep["scene"], "model": model.name,
            "dataset": config.get("dataset") or "eqa-v1 (packaged)", "questions": rows}


# ---------------------------------------------------------------- metrics and tables
def metrics(rows: list[dict]) -> dict:
    """ACC over every question asked (one the reasoner could not read counts as wrong); EC, UPC, PL and
    seconds over the questions it read and explored for; `not_understood` counts the others."""
    n = len(rows)
    read = [r for r in rows if r.get("understood", True)]
    m = len(read)

    def mean(key):
        return round(sum(float(r[key]) for r in read) / m, 4) if m else 0.0

    return {"acc": round(sum(r["correct"] for r in rows) / n, 4) if n else 0.0, "ec": mean("ec"), "upc": mean("upc"),
            "pl_cm": round(sum(r["pl_cm"] for r in read) / m, 1) if m else 0.0, "n": n, "not_understood": n - m,
            "seconds": mean("seconds"), "update_share": round(sum(r["update_seconds"] for r in read)
                                                               / max(sum(r["seconds"] for r in read), 1e-9), 3)}


def _with_types(rows: list[dict]) -> dict:
    out = metrics(rows)
    out["by_type"] = {t: metrics([r for r in rows if r["type"] == t]) for t in TYPES}
    return out


def summary(records) -> dict:
    done = [r["result"] for r in records if r.get("result")]
    errors = [{"id": r["id"], "error": r.get("error")} for r in records if r.get("error")]
    out = {"benchmark": "eqa-v1", "model": done[0]["model"] if done else None,
           "dataset": done[0].get("dataset") if done else None, "episodes": len(records),
           "errors": errors, "results": {}, "ablations": {}}
    for mode in MODES:
        rows = [q for r in done if r["mode"] == mode and r["ablation"] == "full" for q in r["questions"]]
        if rows:
            out["results"][mode] = _with_types(rows)
    ab = {a: [q for r in done if r["ablation"] == a for q in r["questions"]] for a in ABLATION_ROWS}
    if any(ab.values()):
        single = [q for r in done if r["mode"] == "single" and r["ablation"] == "full" for q in r["questions"]]
        present = [rows for rows in (single, *ab.values()) if rows]
        common = set.intersection(*({q["qid"] for q in rows} for rows in present))  # like with like (a partial run)
        for a, rows in (("full", single), *ab.items()):
            rows = [q for q in rows if q["qid"] in common]
            if rows:
                m = _with_types(rows)
                out["ablations"][a] = {"acc": m["acc"], "ec": m["ec"], "upc": m["upc"], "pl_cm": m["pl_cm"],
                                       "n": m["n"], "by_type": {t: {"acc": v["acc"], "n": v["n"]}
                                                                for t, v in m["by_type"].items()}}
    if not out["ablations"]:
        del out["ablations"]
    return out


def table(s: dict) -> str:
    """The paper's two EQA tables (single/multi round; ablation accuracy per type)."""
    lines = [f"eqa-v1, model: {s.get('model')}", "",
             "| | ACC | EC | UPC | PL (cm) | n | not understood | s/question |", "|---|---|---|---|---|---|---|---|"]
    for mode, m in s["results"].items():
        lines.append(f"| {mode}-round | {100 * m['acc']:.1f}% | {m['ec']:.2f} | {m['upc']:.2f} | {m['pl_cm']:.1f} | "
                     f"{m['n']} | {m.get('not_understood', 0)} | {m['seconds']:.1f} |")
    for mode, m in s["results"].items():
        lines += ["", f"{mode}-round by type:", "| type | ACC | EC | UPC | PL (cm) | n |", "|---|---|---|---|---|---|"]
        for t, v in m["by_type"].items():
            if not v["n"]:
                continue
            lines.append(f"| {t} | {100 * v['acc']:.1f}% | {v['ec']:.2f} | {v['upc']:.2f} | {v['pl_cm']:.1f} | {v['n']} |")
    if s.get("ablations"):
        names = {"full": "MEIA", "no_mem": "MEIA w/o MEM", "no_elm": "MEIA w/o ELM", "no_eim": "MEIA w/o EIM"}
        lines += ["", "| | location | comparing | existence | total | EC | PL (cm) |", "|---|---|---|---|---|---|---|"]
        for a in ("no_mem", "no_elm", "no_eim", "full"):
            if a in s["ablations"]:
                v = s["ablations"][a]
                cells = " | ".join(f"{100 * v['by_type'][t]['acc']:.1f}%" if v["by_type"][t]["n"] else "-" for t in TYPES)
                lines.append(f"| {names[a]} | {cells} | {100 * v['acc']:.1f}% | {v['ec']:.2f} | {v['pl_cm']:.1f} |")
    if s.get("errors"):
        lines += ["", f"{len(s['errors'])} episode(s) failed: " + "; ".join(f"{e['id']}: {e['error']}" for e in s["errors"][:5])]
    return "\n".join(lines)


__all__ = ["ABLATION_ROWS", "MODES", "TYPES", "correct", "decisions", "episode", "episodes", "metrics",
           "normalise", "run_questions", "summary", "table"]
