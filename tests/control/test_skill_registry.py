"""The skill registry: a skill registered in one module reaches the validator, the prompts, the plan
schema, the Gymnasium action table and the executor; every registered skill passes the same checks."""

from __future__ import annotations

import pytest

from meia.control.registry import action_table, entries, entry, register_skill, unregister_skill
from meia.control.skills import SkillResult
from meia.domain import CafeDomain, CafeState, Param, Skill, describe_skills, parse_step, plan_schema, validate_plan
from meia.domain.skills import StepError
from meia.domain.state import STATIONS

TABLES = [f"table_{i}" for i in range(1, 13)]


def _wave(runner, side: str) -> SkillResult:
    """The toy skill's body: raise one arm (a real joint command on the robot)."""
    applied = runner.robot.set_joints({f"{side}_shoulder_pitch": -1.2})
    return SkillResult("wave", bool(applied), "", {"joints": applied})


WAVE = Skill("wave", (Param("side", "choice", ("left", "right"), doc="which hand"),), "nothing", "waves a hand at the guests",
             requires=lambda s, a: (), effect=lambda s, a: s, establishes=lambda a: frozenset())


@pytest.fixture()
def wave():
    e = register_skill(WAVE, _wave)
    yield e
    unregister_skill("wave")


def test_a_registered_skill_is_everywhere(wave):
    d = CafeDomain(TABLES)
    report = validate_plan(d, CafeState(), [{"skill": "wave", "args": {"side": "left"}}])
    assert report.valid, report.errors
    assert not validate_plan(d, CafeState(), [{"skill": "wave", "args": {"side": "up"}}]).valid
    assert "wave(side)" in describe_skills(d) and "waves a hand" in describe_skills(d)
    assert "wave" in str(plan_schema(d))
    acts = action_table(TABLES, STATIONS)
    assert {"skill": "wave", "args": {"side": "left"}} in acts and {"skill": "wave", "args": {"side": "right"}} in acts
    assert entry("wave").run is _wave


def test_an_unregistered_skill_is_gone_again():
    d = CafeDomain(TABLES)
    assert not validate_plan(d, CafeState(), [{"skill": "wave", "args": {"side": "left"}}]).valid
    assert all(a["skill"] != "wave" for a in action_table(TABLES, STATIONS))


def test_the_toy_skill_runs_on_the_robot(wave, world):
    from meia.control.skills import SkillRunner
    from meia.perception.memory import MultimodalMemory

    runner = SkillRunner(world.robot_io(), MultimodalMemory())
    before = world.robot.joint_positions()["left_shoulder_pitch"]
    # the runner checks a call against the skill's spec before anything moves
    for bad in ({"side": "both"}, {}, {"side": "left", "speed": 2}):
        res = runner.run("wave", bad)
        assert not res.ok and res.reason.startswith("bad argument"), (bad, res)
    assert world.robot.joint_positions()["left_shoulder_pitch"] == before
    res = runner.run("wave", {"side": "right"})
    assert res.ok and world.robot.joint_positions()["right_shoulder_pitch"] == pytest.approx(-1.2, abs=1e-6)
    assert not runner.run("no_such_skill", {}).ok


@pytest.mark.parametrize("e", entries(), ids=lambda e: e.name)
def test_every_registered_skill_conforms(e):
    """Arguments are checked before anything moves: a missing, an extra and a wrong-typed argument are rejected."""
    d = CafeDomain(TABLES)
    good = {p.name: (p.choices[0] if p.kind == "choice" else "table_1" if p.kind in ("table", "object") else "hi")
            for p in e.spec.params}
    step = parse_step(d, {"skill": e.name, "args": good})
    assert step.name == e.name
    with pytest.raises(StepError):
        parse_step(d, {"skill": e.name, "args": {**good, "bogus": "x"}})
    for p in e.spec.params:
        with pytest.raises(StepError):
            parse_step(d, {"skill": e.name, "args": {k: v for k, v in good.items() if k != p.name}})
        with pytest.raises(StepError):
            parse_step(d, {"skill": e.name, "args": {**good, p.name: 3}})
    assert e.spec.needs and e.spec.does and callable(e.run)


def test_every_registered_skill_fails_with_a_reason_when_it_cannot_act(fresh_world):
    """From the door with an empty memory, no skill but `say` can act: each says why, none raises."""
    from meia.control.skills import SkillRunner
    from meia.perception.memory import MultimodalMemory

    runner = SkillRunner(fresh_world.robot_io(), MultimodalMemory())
    pose = fresh_world.robot.pose
    for e in entries():
        args = {p.name: (p.choices[0] if p.kind == "choice" else "table_1" if p.kind in ("table", "object") else "hi")
                for p in e.spec.params}
        res = runner.run(e.name, args)
        if e.name == "say":
            assert res.ok
        else:
            assert not res.ok and res.reason, (e.name, res)
    assert fresh_world.robot.pose == pose  # nothing drove anywhere
