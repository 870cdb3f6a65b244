"""The cafe demo (the library behind ``meia demo``): the closed-loop pipeline for a few rounds, with a report.

The robot explores the cafe of the pipeline scene (or loads a saved memory), then serves rounds of
`meia.eval.pipeline` one after another: a group of guests arrives, is seated, talks, is served while
anomalies turn up, asks about the space and leaves; each round is graded on the scenario's own goals.
Everything lands in the output folder:

* ``floor_plan.png``, ``floor_plan_labeled.png``, ``memory.json`` (+ ``.npz``): the explored memory;
* ``rounds.json``: the round records (`meia.eval.pipeline` format), ``summary.json``: the metrics;
* ``transcript.jsonl``: every model call of every round;
* ``<round id>_<nn>_<moment>.png``: head-camera frames of each round;
* ``report.md`` (a short text report) and ``report.html`` (self-contained, `meia.eval.report.write_html`:
  the floor plan with trajectories and guests, frames, dialogue, plans, metrics).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

DEFAULT_ROUNDS = 3


def run_demo(out: Path, chat, rounds: int = DEFAULT_ROUNDS, seed: int = 0, split: str = "train", profiles=None,
             memory_dir=None, world_seed: int = 0, progress=None) -> tuple[dict, list[dict]]:
    """Explore (or load `memory_dir`), run `rounds` pipeline rounds with model `chat`, write everything to
    `out`; returns (summary, the rounds' records)."""
    from meia.data.guests import load_profiles
    from meia.eval import pipeline as P
    from meia.eval.report import plan_meta, write_html
    from meia.models.transcript import Transcript
    from meia.perception.memory import MultimodalMemory
    from meia.sim.scenario import make_round, pipeline_scene

    P.check_options(rounds, seed, split, chat.name, None, world_seed, memory_dir, profiles)
    prof = load_profiles(profiles)  # a missing or malformed file: BadInput before anything runs
    specs = [make_round(seed, k, split, prof) for k in range(rounds)]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    scene = pipeline_scene(seed, prof)
    if memory_dir is not None:
        memory = MultimodalMemory.load(memory_dir)
        explore = {"loaded_from": str(memory_dir)}
    else:
        memory, explore = _explore(scene, world_seed, progress)
    memory.save(out)
    transcript = Transcript(out / "transcript.jsonl")
    records = []
    for k, spec in enumerate(specs):
        rec = P.run_round(spec, chat, memory, scene, world_seed=world_seed, out_dir=out, index=k,
                          transcript=transcript, profiles=profiles)
        records.append(rec)
        if progress is not None:
            progress(rec)
    esr = sum(r["success"] for r in records) / len(records)
    (out / "rounds.json").write_text(json.dumps(records, indent=1))
    bench = P.summary([{"id": r["id"], "result": r} for r in records])
    summary = {**{k: v for k, v in bench.items() if k != "per_round"}, "esr": round(esr, 3),
               "explore": explore, "seconds": round(time.perf_counter() - t0, 1), "out": str(out),
               "results": [{k: r[k] for k in ("round", "id", "table", "success", "needs_met", "needs_total",
                                               "questions_correct", "questions_total", "anomalies_handled",
                                               "anomalies_total", "failures")} for r in records]}
    report = out / "report.md"
    report.write_text(markdown(summary, records))
    summary["report"] = str(report)
    summary["report_html"] = str(write_html(out, {k: v for k, v in summary.items() if k != "results"}, records,
                                            out / "floor_plan_labeled.png", plan_meta(memory)))
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary, records


def _explore(scene: dict, world_seed: int, progress=None):
    """Explore the pipeline scene from the door: (memory, exploration figures)."""
    from meia.eval.cases import explore_world
    from meia.eval.memory_eval import score_memory
    from meia.eval.pipeline import build_world

    with build_world(scene, world_seed) as world:
        world.robot.say("Good morning! Let me have a look around the cafe first.")
        memory, rep = explore_world(world)
        score = score_memory(world, memory)
    keep = ("key_objects_found", "key_objects_total", "objects_found", "median_error_m", "p90_error_m", "coverage")
    return memory, {**{k: score[k] for k in keep if k in score}, "viewpoints": rep.viewpoints, "frames": rep.frames,
                    "path_m": round(rep.path_m, 1), "seconds": round(rep.seconds, 1)}


def _step(s: dict) -> str:
    args = ",".join(str(v) for v in (s.get("args") or {}).values())
    return f"{s['skill']}({args})" + ("" if s.get("ok") else " FAILED")


def markdown(summary: dict, records: list[dict]) -> str:
    """The short text report (``report.md``); ``report.html`` is the one to look at."""
    model = summary.get("model")
    e = summary.get("explore") or {}
    lines = ["# MEIA cafe demo: the closed-loop pipeline", "",
             f"Model: `{model}`" + (" (the built-in offline reasoner, not an LLM)" if model == "builtin" else ""), "",
             "## Exploration", ""]
    if "loaded_from" in e:
        lines.append(f"- memory loaded from {e['loaded_from']}")
    else:
        lines += [f"- tables and stations found: {e.get('key_objects_found')}/{e.get('key_objects_total')}",
                  f"- position error median {e.get('median_error_m')} m, p90 {e.get('p90_error_m')} m; "
                  f"coverage {e.get('coverage')}",
                  f"- {e.get('viewpoints')} viewpoints, {e.get('frames')} frames, {e.get('path_m')} m driven"]
    lines += ["", "![floor plan](floor_plan_labeled.png)", "", "## Rounds", ""]
    for r in records:
        lines += [f"### Round {r['round']} ({r['id']}): {len(r['group'])} guest(s), wish {r['wish'] or 'none'}, "
                  f"seated at {r['table']}", ""]
        for t in r["dialogue"]:
            lines.append(f"- **{t['speaker']}**: {t['text']}")
        lines.append("")
        for p in r["plans"]:
            lines.append(f"- plan for \"{p['request']}\": {' -> '.join(_step(s) for s in p['steps']) or '(none)'}"
                         + (f" ({p['error']})" if p.get("error") else ""))
        lines += ["", f"Result: {'success' if r['success'] else 'failure'}; seated {'ok' if r['seated_ok'] else 'NOT ok'}; "
                      f"needs {r['needs_met']}/{r['needs_total']}; questions {r['questions_correct']}/"
                      f"{r['questions_total']}; anomalies {r['anomalies_handled']}/{r['anomalies_total']}; "
                      f"{r['seconds']} s, {r['path_m']} m, {r['model_calls']} model calls, {r['tokens']} tokens."]
        if r["failures"]:
            lines += ["", "Failures: " + "; ".join(r["failures"])]
        if r["frames"]:
            lines += ["", f"![round {r['round']}]({r['frames'][-1]})"]
        lines.append("")
    lines += ["## Summary", "", f"ESR {summary['esr']:.2f} over {len(records)} rounds (the paper: 0.95 over 20).", ""]
    return "\n".join(lines)


__all__ = ["DEFAULT_ROUNDS", "markdown", "run_demo"]
