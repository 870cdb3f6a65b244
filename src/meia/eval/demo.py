"""The cafe demo's rounds, end to end (the library behind ``meia demo``).

The robot explores the cafe, then serves rounds of guest requests (`meia/data/demo_rounds.json`: the
table, a set-up mess or device state, what the guest says, and the goals the round is graded on).
Each round: the agent summarises, plans, validates and executes through the robot; the round is
graded in the world against its written goals. Everything lands in the output folder: floor plans
and memory, ``rounds.json``, ``transcript.jsonl``, head-camera images, ``report.md``, ``summary.json``.
"""

from __future__ import annotations

import json
import time
from importlib import resources
from pathlib import Path


def demo_rounds() -> list[dict]:
    """The demo's rounds (a versioned data file)."""
    return json.loads(resources.files("meia.data").joinpath("demo_rounds.json").read_text())["rounds"]


def run_demo(out: Path, chat, rounds: int | None = None, seed: int = 0) -> tuple[dict, list[dict]]:
    """Explore, serve `rounds` rounds with model `chat`, write everything to `out`; returns
    (summary, the rounds' full records)."""
    from meia.agent.instruct import InstructionAgent
    from meia.eval.cases import explore_world
    from meia.eval.memory_eval import score_memory
    from meia.eval.scoring import grade
    from meia.models.transcript import Transcript
    from meia.sim.render import save_observation
    from meia.sim.world import CafeWorld

    out = Path(out)
    ROUNDS = demo_rounds()
    rounds = len(ROUNDS) if rounds is None else rounds
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    transcript = Transcript(out / "transcript.jsonl")
    results = []
    with CafeWorld(seed) as world:
        world.robot.say("Good morning! Let me have a look around the cafe first.")
        memory, rep = explore_world(world)
        memory.save(out)
        explore = {**score_memory(world, memory), "viewpoints": rep.viewpoints, "frames": rep.frames,
                   "path_m": round(rep.path_m, 1), "seconds": round(rep.seconds, 1)}
        agent = InstructionAgent(chat, world.robot_io(), memory, transcript)
        for k, rnd in enumerate(ROUNDS[:rounds], 1):
            world.set_up(rnd["setup"])
            start_cm = world.robot.path_length_m * 100
            r = agent.handle(rnd["say"], rnd["table"])
            graded = grade(world, rnd["goals"])  # the round's written goals, not what the robot understood
            met = sum(g["met"] for g in graded)
            save_observation(world.robot.observe("head"), out, f"round_{k}_end_head")
            results.append({"round": k, "table": rnd["table"], "guest_says": rnd["say"], "setup": rnd["setup"],
                            "goals": graded, "understood": r.get("goals"), "plan": r.get("plan"), "steps": r.get("steps"),
                            "goals_met": met, "goals_total": len(graded),
                            "success": met == len(graded) and not r.get("error"), "error": r.get("error"),
                            "replans": max(0, len(r.get("attempts") or []) - 1),
                            "path_cm": round(world.robot.path_length_m * 100 - start_cm, 1)})
        speech = list(world.robot.speech_log)
    esr = sum(r["success"] for r in results) / len(results)
    (out / "rounds.json").write_text(json.dumps(results, indent=2))
    report = out / "report.md"
    report.write_text(_report(results, explore, chat.name, esr))
    summary = {"model": chat.name, "rounds": len(results), "esr": round(esr, 3), "report": str(report),
               "explore": {k: explore[k] for k in ("key_objects_found", "key_objects_total", "median_error_m",
                                                   "p90_error_m", "coverage", "frames", "seconds")},
               "results": [{k: r[k] for k in ("round", "table", "success", "goals_met", "goals_total", "error")}
                           for r in results],
               "speech": speech, "seconds": round(time.perf_counter() - t0, 1), "out": str(out)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary, results


def _step(s: dict) -> str:
    args = ",".join(str(v) for v in (s.get("args") or {}).values())
    return f"{s['skill']}({args})"


def _report(results, explore, model: str, esr: float) -> str:
    lines = ["# MEIA cafe demo", "", f"Model: `{model}`" + (" (the built-in offline reasoner, not an LLM)" if model == "builtin" else ""),
             "", "## Exploration", "",
             f"- tables and stations found: {explore['key_objects_found']}/{explore['key_objects_total']}",
             f"- objects found: {explore['objects_found']}; position error median {explore['median_error_m']} m, "
             f"p90 {explore['p90_error_m']} m (paper's single-pixel estimator: "
             f"{explore['paper_estimator']['median_error_m']} / {explore['paper_estimator']['p90_error_m']} m)",
             f"- coverage of the reachable floor: {explore['coverage']}; occupancy IoU {explore['occupancy_iou']}",
             f"- {explore['viewpoints']} viewpoints, {explore['frames']} frames, {explore['path_m']} m driven",
             "", "![floor plan](floor_plan_labeled.png)", "", "## Rounds", ""]
    for r in results:
        lines += [f"### Round {r['round']}: {r['table']}", "", f"> {r['guest_says']}", "",
                  f"Goals of the round: {json.dumps([{k: v for k, v in g.items() if k != 'met'} for g in r['goals']])}", "",
                  f"Understood: {json.dumps(r['understood'])}", "", "| # | skill | args | ok | reason |", "|---|---|---|---|---|"]
        for i, s in enumerate(r["steps"] or []):
            plan = (r["plan"] or [])
            args = json.dumps(plan[i]["args"]) if i < len(plan) else ""
            lines.append(f"| {i} | {s.get('skill')} | {args} | {s.get('ok')} | {s.get('reason') or ''} |")
        lines += ["", f"Result: {'success' if r['success'] else 'failure: ' + str(r['error'])}; "
                      f"{r['goals_met']}/{r['goals_total']} goals; {r['replans']} re-plans; {r['path_cm']} cm driven.",
                  "", f"![round {r['round']}](round_{r['round']}_end_head_rgb.png)", ""]
    lines += ["## Summary", "", f"ESR {esr:.2f} over {len(results)} rounds.", ""]
    return "\n".join(lines)
