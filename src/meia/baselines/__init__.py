"""Instruction-planning methods of the paper's comparison, each a registry entry on the same interfaces.

A method gets what a robot gets - the robot (`RobotIO`), a copy of its explored memory (or none), the guest's words
and table - and returns what it did: the steps it ran (through the one validator and executor,
`meia.control.executor.Executor`, which never runs an invalid plan), the plan length, the validator's errors and the
tokens it spent. Grading against the case's written goals is `meia.eval.planning`'s business.

Methods (``meia bench planning --methods ...``):

* ``meia`` - the agent as it is (`meia.agent.instruct.InstructionAgent`) with the benchmark's ``--model``;
* ``meia-no-mem`` - the paper's ablation without the multimodal memory: the robot starts from what one look-around at
  the door shows and finds what it needs by looking (`meia.baselines.nomem`);
* ``language-planner-retrieval`` - the offline part of Huang et al. 2022: the most similar example task of a pool of
  10 (MiniLM), its steps re-grounded to the most similar admissible actions (`meia.baselines.language_planner`);
* ``language-planner`` - Huang et al. 2022 with a planning LM (CUTOFF 0.6, BETA 0.3, repeat penalty); needs a chat model;
* ``robot-prompt`` - the multi-turn prompts of Wake et al. 2023 (`meia.baselines.robot_prompt`); needs a chat model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from meia.errors import BadInput

__all__ = ["Method", "get", "names", "parse_methods", "register"]


@dataclass(frozen=True)
class Method:
    """A registered method. `act` is ``"module:function"``: ``(robot, memory, instruction, guest_table, ctx) -> dict``."""

    name: str
    description: str
    act: str
    needs_chat_model: bool = False
    uses_memory: bool = True

    def function(self) -> Callable:
        from meia.eval.runner import load_function

        return load_function(self.act)


_METHODS: dict[str, Method] = {}


def register(method: Method) -> Method:
    _METHODS[method.name] = method
    return method


def names() -> list[str]:
    return list(_METHODS)


def get(name: str) -> Method:
    if name not in _METHODS:
        raise BadInput(f"unknown method {name!r} (methods: {', '.join(_METHODS)})")
    return _METHODS[name]


def parse_methods(value) -> list[str]:
    """``"meia,meia-no-mem"`` or a list -> checked method names, in order, without repeats."""
    if isinstance(value, str):
        items = [v.strip() for v in value.split(",")]
    elif isinstance(value, (list, tuple)):
        items = [str(v).strip() for part in value for v in str(part).split(",")]
    else:
        raise BadInput(f"methods must be a comma-separated list of names, got {value!r}")
    items = [v for v in items if v]
    if not items:
        raise BadInput(f"give at least one method (methods: {', '.join(_METHODS)})")
    for v in items:
        get(v)
    return list(dict.fromkeys(items))


register(Method("meia", "the MEIA agent as it is (InstructionAgent) with --model", "meia.baselines.agents:act_meia"))
register(Method("meia-no-mem", "MEIA without the explored multimodal memory: starts from one look-around at the door "
                "and explores frontier by frontier until what its goals need is in view (bounded)",
                "meia.baselines.nomem:act", uses_memory=False))
register(Method("language-planner-retrieval", "offline Language-Planner (Huang et al. 2022): the most similar pool "
                "example's steps re-grounded to admissible actions by MiniLM similarity",
                "meia.baselines.language_planner:act_retrieval"))
register(Method("language-planner", "Language-Planner (Huang et al. 2022): planning LM + MiniLM translation to "
                "admissible actions, CUTOFF 0.6, BETA 0.3, repeat penalty", "meia.baselines.language_planner:act_lm",
                needs_chat_model=True))
register(Method("robot-prompt", "ChatGPT robot-manipulation prompts (Wake et al. 2023): role, functions, environment "
                "JSON, output format, examples, step by step, task sequence, user-feedback round",
                "meia.baselines.robot_prompt:act", needs_chat_model=True))
