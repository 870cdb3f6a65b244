"""``meia-no-mem``: MEIA without the multimodal memory (the paper's ablation "w/o MEM"), defined operationally.

The paper removes MEM from the planner's prompt and state. Our planner grounds every step in the names and
positions of the memory, so "no memory" means the robot has not explored the cafe beforehand:

1. the robot starts at the door with an EMPTY memory and looks around once (four headings, as on arrival);
2. it understands the guest with the same summary role and model as ``meia``, over the cafe's table names
   (a waiter knows the table numbers, the menu and which station makes what - not where anything is);
3. the names its understood goals need (the goal tables and the guest's table; the stations of the items, tools and
   devices, `meia.domain.SOURCE`) that are not yet in memory are *found by looking*: frontier exploration
   (`meia.control.explore.Explorer`), one viewpoint at a time with a look-around at each, stopping as soon as every
   needed name is in memory, or after ``nomem_viewpoints`` viewpoints (default 6);
4. then the MEIA agent plans and acts as usual with what it has seen (a name still unknown makes the plan invalid,
   so it is never executed; the agent re-plans within its usual budget).

What it found, how many viewpoints and the metres driven while searching are in the result's ``extra``.
"""

from __future__ import annotations

from meia.control.explore import Explorer, look_around
from meia.domain import SOURCE

DEFAULT_VIEWPOINTS = 6
_DEVICE = {"lights": "light_switch", "curtains": "curtains", "ac": "ac_panel",
           "table_clean": SOURCE["towel"][1], "floor_clean": SOURCE["mop"][1]}


def needed_names(goals: list[dict], guest_table: str | None) -> list[str]:
    """The places a plan for `goals` has to go to."""
    out = [guest_table] if guest_table else []
    for g in goals:
        pred = g["predicate"]
        if pred == "served":
            out.append(SOURCE[g["item"]][1])
        elif pred in _DEVICE:
            out.append(_DEVICE[pred])
        if g.get("target"):
            out.append(g["target"])
    return list(dict.fromkeys(out))


class Search(Explorer):
    """Frontier exploration that stops once `wanted` names are all in memory."""

    def search(self, wanted: list[str], budget: int) -> dict:
        start = self.robot.path_length_m
        self._tried = None
        viewpoints = 0

        def missing():
            known = {e.name for e in self.memory.language.entries()}
            return [w for w in wanted if w not in known]

        import numpy as np

        self._tried = np.zeros(self.memory.image.shape, dtype=bool)
        while missing() and viewpoints < budget:
            vp = self.next_viewpoint()
            if vp is None:
                break
            x, y, yaw, label = vp
            labels, _ = self.frontiers()
            self.nav.go_to(x, y, yaw)
            self._tried |= labels == label
            viewpoints += 1
            look_around(self.robot, self.memory)
        return {"viewpoints": viewpoints, "missing": missing(), "search_m": round(self.robot.path_length_m - start, 2)}


def understand(model, instruction: str, guest_table: str | None) -> list[dict]:
    """The summary role's goals (one repair round as in the agent), over the default cafe's table names."""
    from meia.agent.roles import RoleError, SummaryRole, ask
    from meia.data.cases import case_domain

    role = SummaryRole(case_domain())
    inputs = {"dialogue": instruction, "guest_table": guest_table}
    messages, images = role.messages(inputs)
    for call in range(2):
        reply, _, _ = ask(role, model, inputs, messages, images)
        try:
            return role.parse(reply.text).goals
        except RoleError as exc:
            messages = role.repair_messages(messages, reply.text, [str(exc)])
    return []


def act(robot, memory, instruction: str, guest_table: str | None, ctx: dict) -> dict:
    from meia.agent.instruct import InstructionAgent
    from meia.baselines.agents import agent_outcome
    from meia.perception.memory import MultimodalMemory

    memory = MultimodalMemory()  # no explored memory: whatever it was given is not used
    look_around(robot, memory)
    goals = understand(ctx["model"], instruction, guest_table)
    wanted = needed_names(goals, guest_table)
    found = Search(robot, memory).search(wanted, int(ctx.get("nomem_viewpoints", DEFAULT_VIEWPOINTS)))
    extra = {"needed": wanted, **found, "objects_seen": len(memory.language.entries())}
    known = {e.name for e in memory.language.entries()}
    if guest_table is not None and guest_table not in known:
        return {"steps": [], "plan_length": 0, "plan": [], "validator_errors": [], "tokens": None,
                "error": f"the guest's table {guest_table} was not found by looking", "extra": extra}
    if not any(e.category == "table" for e in memory.language.entries()):
        return {"steps": [], "plan_length": 0, "plan": [], "validator_errors": [], "tokens": None,
                "error": "no table found by looking", "extra": extra}
    agent = InstructionAgent(ctx["model"], robot, memory, send_floor_plan=True)
    out = agent_outcome(agent.handle(instruction, guest_table))
    out["extra"].update(extra)
    return out
