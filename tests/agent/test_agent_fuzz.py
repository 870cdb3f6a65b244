"""Fuzz: 10,000 random and malformed planner replies through the plan parser and the domain gate.

No reply may crash the parser or the validator (a `RoleError` is the only accepted failure), and,
executing a handful of them through `InstructionAgent` in the real cafe, no step that is not part of
a plan the validator accepted may ever reach the world (`SkillRunner.run` is wrapped to record).
"""

from __future__ import annotations

import json
import random
import string

import pytest

from meia.agent.instruct import InstructionAgent, plan_problems
from meia.agent.roles import PlanRole, RoleError
from meia.control.executor import Executor
from meia.control.skills import SkillRunner
from meia.domain import SKILL_NAMES, oracle_plan
from meia.models import ScriptedModel

N_REPLIES = 10_000
GOALS = [{"predicate": "lights", "state": "off"}, {"predicate": "curtains", "state": "closed"}]
FAKE_NAMES = ["espresso_robot", "table_99", "", "TABLE_3", "coffee machine", "../../etc/passwd", "\x00", "robot 🤖",
              "table_3; drop", "null", "kettle\n", "a" * 300]
ARG_KEYS = ["target", "state", "action", "text", "item", "speed", "", "args", "skill"]
CHOICES = ["on", "off", "open", "closed", "cooler", "warmer", "hot", "", "ON"]


def junk(rng: random.Random, depth: int = 0):
    """A random JSON value, sometimes nested, sometimes huge."""
    r = rng.random()
    if depth > 4 or r < 0.3:
        return rng.choice([None, True, False, 0, -1, 2**70, 3.5, float("1e308"), "", "x", rng.choice(FAKE_NAMES)])
    if r < 0.45:
        return "".join(rng.choice(string.printable) for _ in range(rng.randint(0, 40)))
    if r < 0.47:
        return "z" * rng.randint(10_000, 200_000)
    if r < 0.75:
        return [junk(rng, depth + 1) for _ in range(rng.randint(0, 5))]
    return {rng.choice(ARG_KEYS + ["thoughts", "steps"]): junk(rng, depth + 1) for _ in range(rng.randint(0, 4))}


def random_step(rng: random.Random, names: list[str]):
    r = rng.random()
    skill = rng.choice(SKILL_NAMES) if r < 0.7 else rng.choice(["teleport", "fly", "MOVE_TO", "", "make coffee",
                                                                  "move_to ", "sudo", "place\x00"])
    if r < 0.05:
        return junk(rng)
    step = {"skill": skill}
    if rng.random() < 0.9:
        args = {}
        for _ in range(rng.randint(0, 2)):
            key = rng.choice(ARG_KEYS)
            args[key] = rng.choice([rng.choice(names), rng.choice(FAKE_NAMES), rng.choice(CHOICES), junk(rng, 3)])
        step["args"] = args if rng.random() < 0.95 else junk(rng, 3)
    if rng.random() < 0.05:
        step[rng.choice(["why", "skil", "args2"])] = junk(rng, 3)
    return step


def mutate(rng: random.Random, plan: list[dict], names: list[str]) -> list[dict]:
    """The oracle plan with a few edits: some stay valid, most break an ordering or a name."""
    plan = [json.loads(json.dumps(s)) for s in plan]
    for _ in range(rng.randint(0, 3)):
        op = rng.choice(["drop", "swap", "dup", "insert", "rename", "noop", "say"])
        i = rng.randrange(len(plan)) if plan else 0
        if op == "drop" and plan:
            plan.pop(i)
        elif op == "swap" and len(plan) > 1:
            j = rng.randrange(len(plan))
            plan[i], plan[j] = plan[j], plan[i]
        elif op == "dup" and plan:
            plan.insert(i, json.loads(json.dumps(plan[i])))
        elif op == "insert":
            plan.insert(i, random_step(rng, names))
        elif op == "rename" and plan and plan[i].get("args"):
            key = next(iter(plan[i]["args"]))
            plan[i]["args"][key] = rng.choice(names + FAKE_NAMES + CHOICES)
        elif op == "say":
            plan.insert(i, {"skill": "say", "args": {"text": rng.choice(["hello", "$tables", "{x}", "z" * 5000])}})
    return plan


def encode(rng: random.Random, doc) -> str:
    text = json.dumps(doc)
    r = rng.random()
    if r < 0.1:
        return "```json\n" + text + "\n```"
    if r < 0.15:
        return "Sure! Here is the plan:\n" + text + "\nLet me know."
    if r < 0.22:
        return text[: rng.randint(0, max(0, len(text) - 1))]  # truncated
    if r < 0.27:
        chars = list(text)
        for _ in range(rng.randint(1, 5)):
            if chars:
                chars[rng.randrange(len(chars))] = rng.choice('{}[]",:\\x')
        return "".join(chars)
    if r < 0.28:
        return rng.choice(["[" * 5000 + "]" * 5000, "[" + "9" * 6000 + "]", "", "null", "NaN", "\x00\x01",
                           "{" * 3000, '{"steps": ' + "[" * 2000])
    return text


def fuzz_replies(rng: random.Random, oracle: list[dict], names: list[str], n: int) -> list[str]:
    out = []
    for _ in range(n):
        r = rng.random()
        if r < 0.35:
            doc = {"thoughts": "t", "steps": mutate(rng, oracle, names), "cannot": None}
        elif r < 0.75:
            doc = {"steps": [random_step(rng, names) for _ in range(rng.randint(0, 12))]}
            if rng.random() < 0.2:
                doc["thoughts"], doc["cannot"] = junk(rng), junk(rng)
        elif r < 0.8:
            doc = [random_step(rng, names) for _ in range(rng.randint(0, 70))]
        else:
            doc = junk(rng)
        out.append(encode(rng, doc))
    return out


@pytest.fixture()
def setting(world, memory):
    executor = Executor(world.robot_io(), memory)
    domain, state = executor.domain(), executor.state()
    known = sorted(n for n in domain.known if memory.find(n) is not None)
    return domain, state, known


def gate(role, domain, state, known, text):
    """'parse' / 'blocked' / 'valid', and the steps when parsed."""
    try:
        reply = role.parse(text)
    except RoleError:
        return "parse", None
    blocking, _, _ = plan_problems(domain, state, reply.steps, GOALS, known)
    return ("blocked" if blocking else "valid"), reply.steps


def test_ten_thousand_random_replies_never_crash_the_gate(setting):
    domain, state, known = setting
    rng = random.Random(20240607)
    oracle = oracle_plan(domain, state, GOALS)
    names = known[:40] + ["light_switch", "curtains", "table_3"]
    role = PlanRole(domain)
    counts = {"parse": 0, "blocked": 0, "valid": 0}
    for text in fuzz_replies(rng, oracle, names, N_REPLIES):
        verdict, steps = gate(role, domain, state, known, text)
        counts[verdict] += 1
        if verdict == "valid":  # what passes the gate runs from this state with known names only
            for step in steps:
                for value in (step.get("args") or {}).values():
                    if step["skill"] != "say" and isinstance(value, str) and value not in ("on", "off", "open", "closed",
                                                                                           "cooler", "warmer"):
                        assert value in known, (step, text[:200])
    print("fuzz verdicts:", counts)
    assert sum(counts.values()) == N_REPLIES
    assert min(counts.values()) >= 300, counts  # every outcome is exercised


def test_only_validated_plans_reach_the_world(setting, agent_memory, monkeypatch):
    import copy

    from meia.sim.world import CafeWorld

    domain, state, known = setting
    rng = random.Random(7)
    role = PlanRole(domain)
    oracle = oracle_plan(domain, state, GOALS)
    names = ["light_switch", "curtains", "table_3", "door", "bar"]
    pools = {"parse": [], "blocked": [], "valid": []}
    for text in fuzz_replies(rng, oracle, names, 3000):
        verdict, steps = gate(role, domain, state, known, text)
        if verdict != "valid" or len(steps) <= 6:  # keep the executed handful short
            pools[verdict].append((text, steps))
    chosen = [(pools["blocked"][0], pools["parse"][0]), (pools["parse"][1], pools["valid"][0]),
              (pools["blocked"][1], pools["blocked"][2]), (pools["valid"][1], pools["blocked"][3]),
              (pools["blocked"][4], pools["valid"][2])]
    calls: list[tuple] = []
    original = SkillRunner.run

    def record(self, skill, args):
        calls.append((skill, dict(args)))
        return original(self, skill, args)

    monkeypatch.setattr(SkillRunner, "run", record)
    ran = 0
    for first, second in chosen:
        calls.clear()
        summary = ScriptedModel(default={"thoughts": "", "goals": GOALS, "unknown": []})
        planner = ScriptedModel([first[0], second[0]], default='{"steps": [{"skill": "teleport"}]}')
        with CafeWorld(0) as world:
            agent = InstructionAgent(planner, world.robot_io(), copy.deepcopy(agent_memory), max_replans=0,
                                     summary_model=summary, send_floor_plan=False)
            result = agent.handle("too bright, and the sun", "table_3")
        validated = [steps for text, steps in (first, second) if gate(role, domain, state, known, text)[0] == "valid"]
        executed = [{"skill": s, "args": a} for s, a in calls]
        if not validated:
            assert executed == [] and result["steps"] == [], result["error"]
        else:  # one accepted reply runs: its own steps, in order, and nothing else
            assert result["plan"] in validated
            plan = [{"skill": s["skill"], "args": s.get("args") or {}} for s in result["plan"]]
            assert executed == plan[:len(executed)]
            ran += bool(executed)
    assert ran >= 2  # the handful really moved the robot for the plans that passed
