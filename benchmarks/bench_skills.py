"""Every skill at every table or station it applies to: success rate, failure reasons, honesty.

Each case runs in a fresh `CafeWorld` of its seed with the case's setup, through `Executor` /
`SkillRunner` on ``world.robot_io()`` and a copy of an explored memory (one exploration per
seed, ~35 s, kept in the exploration cache). Only the case's last skill is judged; the skills before it bring the robot
there (a failure there is counted as ``setup failed``). Whether the judged skill really had
its effect is read off the simulator with `meia.eval.scoring.grade` / `world_state`, and
compared with what the skill reported (``honest``: reported success == the world's truth).
``place`` runs up to four times at a table, the k-th with k coffees already served there.

Cases run as episodes of `meia.eval.runner.run_episodes`: ``--workers N`` runs them in N processes
and ``--results FILE`` keeps one JSON line per finished case, so a rerun of the same command resumes.

    python benchmarks/bench_skills.py --seeds 0 --tables table_10 --skills straighten_chair
    python benchmarks/bench_skills.py --seeds 0 1 2 --workers 2 --results out/bench/skills.jsonl
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

from meia.control.executor import Executor
from meia.control.skills import AT_DISTANCE, PRODUCERS, TOOLS
from meia.eval.planning import explored_memory
from meia.eval.gym_env import ensure_cached
from meia.eval.runner import run_episodes
from meia.eval.scoring import grade, world_state
from meia.sim.world import CafeWorld

STATIONS = {"coffee_machine", "kettle", "bread_cabinet", "milk_station", "towel_rack", "mop_station", "ac_panel",
            "light_switch", "curtains"}


def _near(world, name, tol=AT_DISTANCE) -> bool:
    lo, hi = world.aabb(name)
    x, y, _ = world.robot.pose
    return math.hypot(max(lo[0] - x, 0, x - hi[0]), max(lo[1] - y, 0, y - hi[1])) <= tol


def _coffees_on(world, table: str) -> int:
    return sum(n for item, t, n in world_state(world, table).served if item == "coffee" and t == table)


def cases(tables, skills):
    """(skill, label, setup, steps: [(skill, args)], judge(world, k) -> bool, repeats)."""
    out = []
    for t in tables:
        out.append(("move_to", t, {}, [("move_to", {"target": t})], lambda w, k, t=t: _near(w, t), 1))
        served = ([("move_to", {"target": "coffee_machine"}), ("make_coffee", {}), ("move_to", {"target": t}),
                   ("place", {"target": t})])
        out.append(("place", t, {}, served,
                    lambda w, k, t=t: all(g["met"] for g in grade(w, [{"predicate": "served", "item": "coffee",
                                                                        "target": t}] * (k + 1))), 4))
        # (for place, k is the number of coffees the world has on the table before the judged step)
        out.append(("wipe_table", t, {"dirty_tables": [t]},
                    [("move_to", {"target": "towel_rack"}), ("take_towel", {}), ("move_to", {"target": t}),
                     ("wipe_table", {"target": t})],
                    lambda w, k, t=t: grade(w, [{"predicate": "table_clean", "target": t}])[0]["met"], 1))
        out.append(("mop_floor", t, {"spills_near": [t]},
                    [("move_to", {"target": "mop_station"}), ("take_mop", {}), ("move_to", {"target": t}),
                     ("mop_floor", {"target": t})],
                    lambda w, k, t=t: grade(w, [{"predicate": "floor_clean", "target": t}])[0]["met"], 1))
        out.append(("straighten_chair", t, {"misplaced_chairs_at": [t]},
                    [("move_to", {"target": t}), ("straighten_chair", {"target": t})],
                    lambda w, k, t=t: grade(w, [{"predicate": "chairs_straight", "target": t}])[0]["met"], 1))
    for skill, (station, item) in PRODUCERS.items():
        out.append((skill, station, {}, [("move_to", {"target": station}), (skill, {})],
                    lambda w, k, item=item: world_state(w, station).held == item, 1))
    for skill, (station, tool) in TOOLS.items():
        out.append((skill, station, {}, [("move_to", {"target": station}), (skill, {})],
                    lambda w, k, tool=tool: world_state(w, station).held == tool, 1))
        out.append(("put_back", station, {}, [("move_to", {"target": station}), (skill, {}), ("put_back", {})],
                    lambda w, k: w.held is None, 1))
    for state, setup in (("on", "off"), ("off", "on")):
        out.append(("control_lights", state, {"lights": setup},
                    [("move_to", {"target": "light_switch"}), ("control_lights", {"state": state})],
                    lambda w, k, s=state: grade(w, [{"predicate": "lights", "state": s}])[0]["met"], 1))
    for state, setup in (("open", "closed"), ("closed", "open")):
        out.append(("control_curtains", state, {"curtains": setup},
                    [("move_to", {"target": "curtains"}), ("control_curtains", {"state": state})],
                    lambda w, k, s=state: grade(w, [{"predicate": "curtains", "state": s}])[0]["met"], 1))
    for action, setup in (("cooler", {}), ("warmer", {}), ("off", {"ac": {"power": "on", "temperature": 24}}),
                          ("on", {"ac": {"power": "off", "temperature": 24}}),
                          ("warmer", {"ac": {"power": "off", "temperature": 22}})):
        out.append(("control_ac", action + (" (from off)" if setup.get("ac", {}).get("power") == "off" else ""), setup,
                    [("move_to", {"target": "ac_panel"}), ("control_ac", {"action": action})],
                    lambda w, k, a=action: grade(w, [{"predicate": "ac", "change": a}])[0]["met"], 1))
    out.append(("say", "display", {}, [("say", {"text": "Your coffee is ready."})],
                lambda w, k: bool(w.robot.speech_log), 1))
    return [c for c in out if not skills or c[0] in skills]


def run_case(seed, memory, case) -> list[dict]:
    skill, label, setup, steps, judge, repeats = case
    rows = []
    world = CafeWorld(seed)
    with world:
        world.set_up(setup)
        ex = Executor(world.robot_io(), copy.deepcopy(memory))
        runner = ex.runner
        for k in range(repeats):
            t0 = time.time()
            row = {"skill": skill, "at": label, "seed": seed, "already": k}
            for s, args in steps[:-1]:
                r = runner.run(s, args)
                if not r.ok:
                    row.update(ok=False, reason=f"setup failed: {s}: {r.reason}", truth=False, honest=True)
                    break
            else:
                s, args = steps[-1]
                if s == "place":
                    k = row["already"] = _coffees_on(world, args["target"])
                try:
                    r = runner.run(s, args)
                    ok, reason = r.ok, r.reason
                except Exception as exc:  # a crash is a failure with its reason
                    ok, reason = False, f"error: {type(exc).__name__}: {exc}"
                truth = bool(judge(world, k))
                row.update(ok=ok, reason=reason, truth=truth, honest=ok == truth)
            row["seconds"] = round(time.time() - t0, 1)
            rows.append(row)
            if row["reason"].startswith("setup failed"):
                break
    return rows


def episode(ep: dict, config: dict) -> dict:
    """One case of one seed (the runner's episode function): its rows."""
    memory = explored_memory(ep["seed"])  # once per worker process, from the exploration cache
    world = CafeWorld(ep["seed"])
    with world:
        tables = config["tables"] or world.table_names()
    return {"rows": run_case(ep["seed"], memory, cases(tables, config["skills"])[ep["case"]])}


def episodes_for(seeds, tables, skills) -> list[dict]:
    """Every case of every seed; stations first, then each table's cases seed by seed."""
    eps = []
    for seed in seeds:
        ensure_cached(seed)  # explored once here if the cache lacks it, before any worker asks for it; never loaded here
        world = CafeWorld(seed)
        with world:
            names = tables or world.table_names()
        for i, case in enumerate(cases(names, skills)):
            eps.append({"id": f"s{seed}-{i:03d}-{case[0]}-{case[1]}", "seed": seed, "case": i,
                        "station": case[1] not in names})
    return sorted(eps, key=lambda e: (not e["station"], e["case"], e["seed"]))


def summarise(rows) -> dict:
    by = defaultdict(list)
    for r in rows:
        by[r["skill"]].append(r)
    out = {}
    for skill, rs in sorted(by.items()):
        judged = [r for r in rs if not r["reason"].startswith("setup failed")]
        out[skill] = {
            "runs": len(rs), "judged": len(judged),
            "success_rate": round(sum(r["ok"] for r in judged) / len(judged), 3) if judged else None,
            "true_rate": round(sum(r["truth"] for r in judged) / len(judged), 3) if judged else None,
            "honest_rate": round(sum(r["honest"] for r in judged) / len(judged), 3) if judged else None,
            "false_successes": sum(r["ok"] and not r["truth"] for r in judged),
            "failure_reasons": dict(Counter(r["reason"] for r in rs if not r["ok"]).most_common()),
            "mean_seconds": round(sum(r["seconds"] for r in rs) / len(rs), 1),
        }
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--tables", nargs="+", default=None, help="tables to try (default: all of the seed's cafe)")
    ap.add_argument("--skills", nargs="+", default=None, help="only these skills")
    ap.add_argument("--rows", action="store_true", help="also print every run")
    ap.add_argument("--progress", action="store_true", help="a progress bar on the terminal")
    ap.add_argument("--workers", type=int, default=1, help="parallel processes (default 1)")
    ap.add_argument("--results", default=None, help="results file (JSON Lines); a rerun resumes it")
    args = ap.parse_args(argv)
    t0 = time.time()
    eps = episodes_for(args.seeds, args.tables, args.skills)
    config = {"tables": args.tables, "skills": args.skills}
    with tempfile.TemporaryDirectory() as tmp:
        records = run_episodes(eps, "bench_skills:episode", args.results or Path(tmp) / "skills.jsonl",
                               config=config, benchmark="bench-skills", workers=args.workers,
                               progress=args.progress)
    rows, errors = [], []
    for rec in records:
        if rec.get("result") is None:
            errors.append({"id": rec["id"], "error": rec.get("error")})
        else:
            rows.extend(rec["result"]["rows"])
    report = {"seeds": args.seeds, "tables": args.tables or "all", "skills": args.skills or "all",
              "seconds": round(time.time() - t0, 1), "per_skill": summarise(rows), "errors": errors}
    if args.rows:
        report["rows"] = rows
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
