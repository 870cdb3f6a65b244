"""Instruction cases end to end: explore (or load) a memory, run each case in a fresh world, grade it.

A case (DESIGN section 4) runs in ``CafeWorld(seed)`` with its ``setup``; the agent sees only
the robot (`RobotIO`) and a copy of the explored memory; the case is graded against the goals
written in it, in the world (`meia.eval.scoring.grade`), never against what the robot understood.
ESR(a) = cases with every goal met / cases run; ESR(b) = goals met / goals of the cases run.
"""

from __future__ import annotations

import copy
from pathlib import Path

from meia.errors import BadInput


def explore_world(world, memory=None, max_viewpoints: int = 40, progress=None):
    """Explore `world` from where the robot stands; returns (memory, report)."""
    from meia.control.explore import Explorer
    from meia.perception.memory import MultimodalMemory

    memory = MultimodalMemory() if memory is None else memory
    rep = Explorer(world.robot_io(), memory, max_viewpoints=max_viewpoints).run(progress=progress)
    return memory, rep


def memory_for(world, memory_dir: Path | None = None):
    """Load `memory_dir`, or explore `world` from the door and put the robot back at the start."""
    from meia.perception.memory import MultimodalMemory
    from meia.sim.layout import START_POSE

    if memory_dir is not None:
        return MultimodalMemory.load(memory_dir)
    memory, _ = explore_world(world)
    world.robot.set_base_pose(*START_POSE)
    world.robot.path_length_m = 0.0
    return memory


def run_case(model, summary_model, memory, seed: int, case: dict, transcript=None, max_replans: int = 2,
             send_image: bool = True) -> dict:
    """One case in a fresh world; returns its row, graded on the case's own goals."""
    from meia.agent.instruct import InstructionAgent
    from meia.eval.scoring import grade
    from meia.sim.world import CafeWorld

    world = CafeWorld(seed)
    with world:
        world.set_up(case.get("setup") or {})
        table = (case.get("context") or {}).get("guest_table")
        if table is not None:
            world.check_table(table)
        agent = InstructionAgent(model, world.robot_io(), copy.deepcopy(memory), transcript, max_replans,
                                 summary_model=summary_model, send_floor_plan=send_image)
        res = agent.handle(case["instruction"], table)
        graded = grade(world, case.get("goals", []))
    met = sum(g["met"] for g in graded)
    return {"success": bool(graded) and met == len(graded) and res["error"] is None, "goals_met": met,
            "goals_total": len(graded), "goals_checked": graded, "plan": res["plan"], "steps": res["steps"],
            "error": res["error"], "understood": res["goals"], "believed_success": res["believed_success"],
            "replans": sum(a["kind"].startswith("replan") and not a["kind"].endswith("repair") for a in res["attempts"])}


def run_cases(rows, model, summary_model, memory, seed: int, transcript=None, max_replans: int = 2,
              send_image: bool = True, progress=None) -> dict:
    """Run parsed case rows ``(line, case dict or None, error or None)``; returns the ESR summary and rows."""
    cases = []
    for n, case, error in rows:
        row = {"id": f"line-{n}", "kind": None, "success": False, "goals_met": 0, "goals_total": 0,
               "plan": [], "error": error, "valid_case": error is None}
        if isinstance(case, dict):
            row["id"], row["kind"] = str(case.get("id", row["id"])), case.get("kind")
        if error is None:
            try:
                row.update(run_case(model, summary_model, memory, seed, case, transcript, max_replans, send_image))
            except BadInput as exc:
                row.update(error=f"bad case: {exc}", valid_case=False)
            except Exception as exc:  # noqa: BLE001 - one broken case must not stop the benchmark
                row.update(error=f"internal error: {type(exc).__name__}: {' '.join(str(exc).split())[:300]}")
        cases.append(row)
        if progress is not None:
            progress(row)
    return summarise(cases, model, summary_model)


def summarise(cases: list[dict], model, summary_model=None) -> dict:
    run = [c for c in cases if c["valid_case"]]
    total = sum(c["goals_total"] for c in run)
    return {"model": model.name, "summary_model": summary_model.name if summary_model else model.name,
            "cases": cases, "cases_run": len(run), "cases_invalid": len(cases) - len(run),
            "esr_a": round(sum(c["success"] for c in run) / len(run), 4) if run else 0.0,
            "esr_b": round(sum(c["goals_met"] for c in run) / total, 4) if total else 0.0}


__all__ = ["explore_world", "memory_for", "run_case", "run_cases", "summarise"]


# ---------------------------------------------------------------- the cases-v1 benchmark (meia.eval.registry)
_MEMORY: dict = {}


def case_episodes(case_set: str = "instructions", seed: int = 0, model: str = "builtin", n: int | None = None) -> list[dict]:
    """One episode per case of a packaged set (`n` cuts it short)."""
    from meia.data.cases import load_case_set

    cases = load_case_set(case_set)
    cases = cases if n is None else cases[: int(n)]
    return [{"id": c.id, "case": c.to_dict()} for c in cases]


def case_episode(episode: dict, config: dict) -> dict:
    """Run one case (in this process's explored memory, built once per seed) and grade it."""
    from meia.models import make_model
    from meia.sim.world import CafeWorld

    seed = int(config.get("seed", 0))
    if seed not in _MEMORY:
        with CafeWorld(seed) as world:
            _MEMORY[seed] = memory_for(world)
    model = make_model(config.get("model", "builtin"))
    row = run_case(model, None, _MEMORY[seed], seed, episode["case"])
    return {"kind": episode["case"].get("kind"), "model": model.name,
            **{k: row[k] for k in ("success", "goals_met", "goals_total", "goals_checked", "plan", "error",
                                   "understood", "believed_success", "replans")}}


def case_summary(records) -> dict:
    out = {"episodes": len(records), "errors": sum(1 for r in records if r.get("error")), "by_kind": {}}
    done = [r["result"] for r in records if r.get("result")]
    out["model"] = done[0]["model"] if done else None
    for kind in sorted({r["kind"] or "all" for r in done}) + ["all"]:
        rows = done if kind == "all" else [r for r in done if (r["kind"] or "all") == kind]
        total = sum(r["goals_total"] for r in rows)
        out["by_kind"][kind] = {"cases": len(rows),
                                "esr_a": round(sum(r["success"] for r in rows) / len(rows), 4) if rows else 0.0,
                                "esr_b": round(sum(r["goals_met"] for r in rows) / total, 4) if total else 0.0,
                                "believed_but_not_met": sum(r["believed_success"] and not r["success"] for r in rows)}
    return out


def case_table(summary) -> str:
    lines = [f"model: {summary.get('model')}", "| kind | cases | ESR(a) | ESR(b) | believed done but not |",
             "|---|---|---|---|---|"]
    for kind, s in summary["by_kind"].items():
        lines.append(f"| {kind} | {s['cases']} | {s['esr_a']:.3f} | {s['esr_b']:.3f} | {s['believed_but_not_met']} |")
    return "\n".join(lines)
