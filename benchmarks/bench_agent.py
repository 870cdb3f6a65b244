"""Benchmark of instruction handling by the builtin reasoner: latency and prompt sizes, no execution.

For every case of ``instructions.jsonl`` (or ``--cases``) the two language roles run exactly as
`meia.agent.instruct.InstructionAgent` runs them, minus the physics: the dialogue summary (builtin:
`meia.agent.nlu.understand`), then the planning prompt (skills, MEM object table, labelled floor
plan, current state) and the builtin plan (symbolic oracle grounded in MEM), then the domain gate
(`plan_problems`) from the case's initial state. Prints one JSON object:

* ``latency_ms``: median (and p90, max) per instruction of summary, plan (prompt building and the
  oracle) and gate, and of their sum, as the agent runs the builtin (which gets no image: it never
  looks at one); the sentence-model load and the floor-plan drawing for LLM prompts are timed apart;
* ``prompt_tokens``: per instruction, the text tokens of the summary and planning prompts an LLM
  would receive (median, max), counted with tiktoken ``cl100k_base`` when installed, else as
  characters / 4 (the output says which), plus the floor plan's image-token estimate (OpenAI's
  high-detail tile formula);
* ``understood`` / ``plans_valid`` / ``plans_meet_gold_goals``: the fraction of cases whose
  understood goals equal the gold goals, whose plan passes the gate, and whose plan meets the gold
  goals symbolically (execution in the world is `meia run --cases`).

The model is ``builtin`` (not an LLM). The memory is explored once from the door (~25-45 s), or
loaded with ``--memory DIR``.

Run: ``.venv/bin/python benchmarks/bench_agent.py [--memory DIR] [--cases FILE] [--limit N]``
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path

import numpy as np

from meia.agent.builtin import BuiltinModel
from meia.agent.nlu import load_model as load_sentence_model
from meia.agent.instruct import floor_plan_png, plan_problems, status_text
from meia.agent.roles import PlanRole, SummaryRole, ask
from meia.agent.templates import estimate_tokens, image_tokens
from meia.control.executor import domain_for
from meia.domain import validate_plan
from meia.models.base import image_info


def load_memory(memory_dir):
    from meia.eval.cases import explore_world
    from meia.perception.memory import MultimodalMemory
    from meia.sim.world import CafeWorld

    t0 = time.perf_counter()
    world = CafeWorld(0)
    memory = MultimodalMemory.load(memory_dir) if memory_dir else explore_world(world)[0]
    return world, memory, time.perf_counter() - t0


def read_cases(path, limit):
    from meia.data.cases import load_case_set, read_cases as read_file

    cases = load_case_set("instructions") if path is None else [c for _, c, _ in read_file(path) if c is not None]
    cases = [c.to_dict() for c in cases]
    return cases[:limit] if limit else cases


def stats(values) -> dict:
    a = np.asarray(values, dtype=float)
    return {"median": round(float(np.median(a)), 3), "p90": round(float(np.percentile(a, 90)), 3),
            "max": round(float(a.max()), 3)}


def prompt_tokens(messages) -> tuple[int, str]:
    total, method = 0, ""
    for m in messages:
        n, method = estimate_tokens(m["content"])
        total += n + 4  # per-message overhead of the chat format
    return total, method


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--memory", type=Path, default=None, help="a saved memory folder (default: explore once)")
    ap.add_argument("--cases", type=Path, default=None, help="instruction cases (default: packaged instructions.jsonl)")
    ap.add_argument("--limit", type=int, default=None, help="only the first N cases")
    args = ap.parse_args(argv)
    world, memory, memory_s = load_memory(args.memory)
    cases = read_cases(args.cases, args.limit)
    model = BuiltinModel()
    domain = domain_for(memory)
    known = sorted(n for n in domain.known if memory.find(n) is not None)
    summary_role, plan_role = SummaryRole(domain), PlanRole(domain)

    t0 = time.perf_counter()
    load_sentence_model()
    model_load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    png = floor_plan_png(memory)  # what an LLM planner gets; drawn once (the memory does not change here)
    floor_plan_ms = (time.perf_counter() - t0) * 1e3

    rows = []
    for case in cases:
        guest = (case.get("context") or {}).get("guest_table")
        state = domain.initial_state(case.get("setup"))
        t0 = time.perf_counter()
        s_inputs = {"dialogue": case["instruction"], "guest_table": guest}
        s_reply, s_messages, _ = ask(summary_role, model, s_inputs)
        summary = summary_role.parse(s_reply.text)
        t1 = time.perf_counter()
        p_inputs = {"instruction": case["instruction"], "goals": summary.goals, "status": status_text(state),
                    "state": state.to_dict(), "object_table": memory.object_table(), "known": known, "feedback": [],
                    "floor_plan": None}  # as the agent calls the builtin: it never looks at images
        p_reply, _, _ = ask(plan_role, model, p_inputs)
        plan = plan_role.parse(p_reply.text)
        t2 = time.perf_counter()
        blocking, _, _ = plan_problems(domain, state, plan.steps, summary.goals, known) if plan.steps else (["none"], [], [])
        t3 = time.perf_counter()
        gold = validate_plan(domain, state, plan.steps, case["goals"], known=known) if plan.steps else None
        s_tokens, method = prompt_tokens(s_messages)
        p_messages, images = plan_role.messages({**p_inputs, "floor_plan": png})  # the prompt an LLM gets
        p_tokens, _ = prompt_tokens(p_messages)
        info = image_info(images[0]) if images else {"width": 0, "height": 0}
        rows.append({
            "id": case.get("id"), "summary_ms": (t1 - t0) * 1e3, "plan_ms": (t2 - t1) * 1e3, "gate_ms": (t3 - t2) * 1e3,
            "total_ms": (t3 - t0) * 1e3, "summary_tokens": s_tokens, "plan_tokens": p_tokens, "method": method,
            "image_tokens": image_tokens(info["width"], info["height"]), "image": f"{info['width']}x{info['height']}",
            "understood": Counter(map(json.dumps, summary.goals)) == Counter(map(json.dumps, case["goals"])),
            "valid": not blocking, "meets_gold": bool(gold and gold.success), "steps": len(plan.steps),
        })
    world.close()
    n = len(rows)
    return {
        "model": model.name,
        "what": "builtin summary + plan + domain gate per instruction, no execution",
        "cases": n, "cases_file": str(args.cases or "meia/data/cases/instructions.jsonl"),
        "memory_objects": len(known), "memory_seconds": round(memory_s, 2),
        "sentence_model_load_s": round(model_load_s, 2),
        "floor_plan_render_ms": round(floor_plan_ms, 1),
        "latency_ms": {k: stats([r[f"{k}_ms"] for r in rows]) for k in ("summary", "plan", "gate", "total")},
        "prompt_tokens": {
            "method": rows[0]["method"] if rows else None,
            "summary": stats([r["summary_tokens"] for r in rows]),
            "plan_text": stats([r["plan_tokens"] for r in rows]),
            "plan_image": {"size": rows[0]["image"] if rows else None,
                           "tokens_estimate": rows[0]["image_tokens"] if rows else 0,
                           "estimate": "OpenAI high-detail tiles: 85 + 170 per 512 px tile"},
        },
        "builtin_reply_tokens": 0,
        "understood": round(sum(r["understood"] for r in rows) / n, 4) if n else 0.0,
        "plans_valid": round(sum(r["valid"] for r in rows) / n, 4) if n else 0.0,
        "plans_meet_gold_goals": round(sum(r["meets_gold"] for r in rows) / n, 4) if n else 0.0,
        "plan_steps": stats([r["steps"] for r in rows]) if n else None,
    }


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
