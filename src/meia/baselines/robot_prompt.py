"""``robot-prompt``: the multi-turn ChatGPT robot-manipulation prompts of Wake et al. 2023, as the MEIA paper used them.

The conversation (prompt files ``prompts/robot_prompt_*.txt``):

1. system - the role ("an excellent interpreter of human instructions ..."), asked to wait for the next input;
2. user - the function list (every skill with its arguments, `meia.domain.describe_skills` over the robot's
   memory); assistant - "Waiting for next input.";
3. user - how the environment is given (the JSON of the paper: assets, asset_states, objects, object_states);
4. user - the output format: a dictionary with ``task_cohesion.task_sequence`` (function calls such as
   ``move_to(coffee_machine)``), ``step_instructions``, ``environment_before``, ``environment_after``,
   ``instruction_summary``, ``question``;
5. user - in-context examples; then the query: the environment now (from what the robot perceives) and the
   instruction, with "Let's think step by step";
6. the user-feedback round: the task sequence is parsed and checked by the domain validator from the perceived state;
   if it has problems, the user's feedback (the problems in words) goes back once and the corrected dictionary is
   taken. A sequence still unparsable or invalid is never executed (the executor refuses it).
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from importlib.resources import files

from meia.baselines.agents import execute_plan, known_names, make_executor
from meia.domain import SKILLS, STATIONS, describe_skills
from meia.models.base import ModelBadResponse, parse_json_text

CALL = re.compile(r"^\s*([a-z_]+)\s*\((.*)\)\s*$")


@lru_cache(maxsize=None)
def template(name: str) -> str:
    return (files("meia.baselines") / "prompts" / f"robot_prompt_{name}.txt").read_text(encoding="utf-8")


def environment(executor, memory) -> dict:
    """The environment dictionary of Wake et al. from the robot's memory and perceived state."""
    s = executor.state()
    known = set(known_names(memory))
    tables = sorted(executor.domain().tables, key=lambda t: [int(p) if p.isdigit() else p for p in t.split("_")])
    assets = [n for n in STATIONS if n in known] + tables
    states = {"lights": s.lights, "curtains": s.curtains, "ac": f"{s.ac_power}, {s.temperature} degrees"}
    for t in tables:
        bits = []
        if t in s.dirty_tables:
            bits.append("dirty")
        if t in s.spills:
            bits.append("spill on the floor nearby")
        if t in s.misplaced_chairs:
            bits.append("chairs out of place")
        if bits:
            states[t] = ", ".join(bits)
    hand = f"holding {s.held}" if s.held else "hand empty"
    return {"assets": assets, "asset_states": states, "objects": [], "object_states": {"robot": f"at {s.place}, {hand}"}}


def messages(functions: str, env: dict, instruction: str) -> list[dict]:
    wait = {"role": "assistant", "content": "Understood. Waiting for next input."}
    return [
        {"role": "system", "content": template("system")},
        {"role": "user", "content": template("functions").format(functions=functions)}, wait,
        {"role": "user", "content": template("environment").format()}, wait,
        {"role": "user", "content": template("output").format()}, wait,
        {"role": "user", "content": template("examples").format()}, wait,
        {"role": "user", "content": template("query").format(environment=json.dumps(env),
                                                              instruction=instruction.replace('"', "'"))},
    ]


def parse_sequence(text: str) -> list[dict]:
    """``task_cohesion.task_sequence`` of a reply as step dicts; `ValueError` naming what is wrong."""
    try:
        doc = parse_json_text(text, "robot-prompt")
    except ModelBadResponse as exc:
        raise ValueError(str(exc)) from None
    seq = (doc.get("task_cohesion") or {}).get("task_sequence") if isinstance(doc, dict) else None
    if not isinstance(seq, list):
        raise ValueError("the reply has no task_cohesion.task_sequence list")
    steps = []
    for i, call in enumerate(seq):
        m = CALL.match(str(call))
        if not m:
            raise ValueError(f"task_sequence[{i}] {call!r} is not a function call like move_to(coffee_machine)")
        name, raw = m.group(1), m.group(2).strip()
        values = [v.strip().strip("'\"") for v in raw.split(",")] if raw else []
        skill = SKILLS.get(name)
        params = [p.name for p in skill.params] if skill is not None else [f"arg{k}" for k in range(len(values))]
        args = {}
        for k, v in enumerate(values):
            key, sep, val = v.partition("=")
            if sep:
                args[key.strip()] = val.strip().strip("'\"")
            else:
                args[params[k] if k < len(params) else f"arg{k}"] = v
        steps.append({"skill": name, "args": args})
    return steps


def converse(model, domain, state, env: dict, said: str) -> tuple[list[dict] | None, list[dict], int]:
    """The conversation and its user-feedback round: (steps or None, rounds, tokens)."""
    from meia.domain import validate_plan

    msgs = messages(describe_skills(domain), env, said)
    tokens, rounds, steps = 0, [], None
    for round_ in range(2):
        reply = model.chat(msgs)
        tokens += int(reply.usage.get("total_tokens", 0))
        try:
            steps = parse_sequence(reply.text)
            report = validate_plan(domain, state, steps, None, known=domain.known)
            problems = [f"step {e['step']}: {e['type']}: {e['detail']}" for e in report.errors
                        if e["type"] != "redundant_step"]
        except ValueError as exc:
            steps, problems = None, [str(exc)]
        rounds.append({"round": round_, "problems": problems[:8], "steps": steps})
        if not problems or round_ == 1:
            break
        msgs = msgs + [{"role": "assistant", "content": reply.text},
                       {"role": "user", "content": template("feedback").format(
                           feedback="\n".join(f"- {p}" for p in problems[:8]))}]
    return steps, rounds, tokens


def act(robot, memory, instruction: str, guest_table: str | None, ctx: dict) -> dict:
    executor = make_executor(robot, memory)
    domain = executor.domain()
    env = environment(executor, memory)
    said = instruction if guest_table is None else f"{instruction} (said by the guest at {guest_table})"
    steps, rounds, tokens = converse(ctx["model"], domain, executor.state(), env, said)
    if steps is None:
        return {"steps": [], "plan_length": 0, "plan": [], "validator_errors": [{"type": "bad_argument"}],
                "tokens": tokens, "error": f"no usable task sequence: {rounds[-1]['problems'][0]}",
                "extra": {"rounds": rounds}}
    out = execute_plan(executor, steps)
    out.update(tokens=tokens, extra={"rounds": rounds, "environment": env})
    return out
