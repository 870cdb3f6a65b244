"""Plans are validated before anything moves; broken plans are classified and not executed."""

import json
import subprocess
import sys

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

from meia.agent.instruct import belief_state
from meia.control.executor import Executor
from meia.eval.scoring import grade, world_cross_check
from meia.sim.world import CafeWorld

TOWEL_PLAN = [
    {"skill": "move_to", "args": {"target": "towel_rack"}},
    {"skill": "take_towel", "args": {}},
    {"skill": "move_to", "args": {"target": "table_2"}},
    {"skill": "wipe_table", "args": {"target": "table_2"}},
]
GOALS = [{"predicate": "table_clean", "target": "table_2"}]


@pytest.fixture()
def dirty(memory_copy):
    w = CafeWorld(0)
    w.set_up({"dirty_tables": ["table_2"]})
    yield w, Executor(w.robot_io(), memory_copy, cross_check=world_cross_check(w))
    w.close()


def test_valid_plan_executes_and_cleans(dirty):
    w, ex = dirty
    ex.note_request()
    rep = ex.run(TOWEL_PLAN, GOALS, state=belief_state(ex.perceived(), GOALS))
    assert rep.validation["valid"] and rep.executed and rep.believed_success
    assert grade(w, GOALS)[0]["met"] and rep.path_cm > 500 and rep.disagreements == []
    # the robot saw the dirt while wiping it and forgot it once it looked again and it was gone
    assert not any(e.name.startswith("dirt_") for e in ex.memory.language.entries())


@pytest.mark.parametrize("broken,step,kind", [
    ([s for s in TOWEL_PLAN if s["skill"] != "take_towel"], 2, "missing_step"),
    ([TOWEL_PLAN[1], TOWEL_PLAN[0]] + TOWEL_PLAN[2:], 0, "wrong_order"),
    (TOWEL_PLAN[:2] + [{"skill": "move_to", "args": {"target": "table_99"}}] + TOWEL_PLAN[3:], 2, "unknown_object"),
    (TOWEL_PLAN[:1] + [{"skill": "teleport", "args": {}}] + TOWEL_PLAN[1:], 1, "unknown_skill"),
    (TOWEL_PLAN[:3] + [{"skill": "wipe_table", "args": {"target": "coffee_machine"}}], 3, "affordance"),
])
def test_invalid_plans_are_classified_and_not_executed(dirty, broken, step, kind):
    w, ex = dirty
    pose = w.robot.pose
    rep = ex.run(broken, GOALS)
    assert not rep.validation["valid"] and not rep.executed and rep.steps == []
    assert {"step": step, "type": kind} in [{"step": e["step"], "type": e["type"]} for e in rep.validation["errors"]]
    assert w.robot.pose == pose and not grade(w, GOALS)[0]["met"]  # nothing moved


def test_doubled_step_is_redundant(dirty):
    _, ex = dirty
    rep = ex.validate(TOWEL_PLAN[:1] + TOWEL_PLAN, GOALS, state=belief_state(ex.perceived(), GOALS))
    assert [e["type"] for e in rep.errors] == ["redundant_step"] and rep.errors[0]["step"] == 1


def test_forced_invalid_plan_stops_at_first_failure(dirty):
    w, ex = dirty
    rep = ex.run([s for s in TOWEL_PLAN if s["skill"] != "take_towel"], GOALS, force=True)
    assert rep.executed and [s["ok"] for s in rep.steps] == [True, True, False]
    assert "not holding towel" in rep.steps[-1]["reason"] and not grade(w, GOALS)[0]["met"]


def test_unseen_object_is_unknown(memory_copy):
    w = CafeWorld(0)
    try:
        w.add_object("teapot", (4.5, 3.2, 0.75))  # added after exploration: not in memory
        rep = Executor(w.robot_io(), memory_copy).run([{"skill": "move_to", "args": {"target": "teapot_1"}}])
        assert [e["type"] for e in rep.validation["errors"]] == ["unknown_object"] and not rep.executed
    finally:
        w.close()


def test_gymnasium_env_passes_check_env(explored):
    import meia.envs  # noqa: F401

    env = gym.make("meia/Cafe-v0", memory=explored[0])
    try:
        check_env(env.unwrapped)
        obs, info = env.reset(seed=5)
        assert env.observation_space.contains(obs) and info["goals_total"] >= 1
        a = next(i for i, act in enumerate(env.unwrapped.actions) if act["skill"] == "say")
        obs, reward, term, trunc, info = env.step(a)
        assert info["last"]["ok"] and reward < 0 and not term
    finally:
        env.close()


def meia(*args):
    return subprocess.run([sys.executable, "-m", "meia", *args], capture_output=True, text=True, timeout=300)


def test_exec_cli(memory_dir, tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps({"setup": {"dirty_tables": ["table_2"]}, "steps": TOWEL_PLAN, "goals": GOALS}))
    p = meia("exec", "--plan", str(plan), "--memory", str(memory_dir), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["validation"] == {"valid": True, "errors": []} and d["goals_met"] == d["goals_total"] == 1
    assert [s["skill"] for s in d["steps"]] == [s["skill"] for s in TOWEL_PLAN] and all(s["ok"] for s in d["steps"])
    assert d["path_cm"] > 0
    bad = tmp_path / "bad.json"
    bad.write_text('{"steps": [')
    for args in (("exec", "--plan", str(bad)), ("exec", "--plan", str(tmp_path / "missing.json")),
                 ("exec", "--plan", str(plan), "--memory", str(tmp_path / "nomem"))):
        p = meia(*args)
        assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
