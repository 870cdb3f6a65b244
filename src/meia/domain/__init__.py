"""The symbolic cafe domain: state, skills (preconditions/effects), goals, oracle, validator, SSL.

Pure Python (no PyBullet). One source of truth for the skills of DESIGN section 3 and the goal
predicates of section 4, used by the oracle planner, the plan validator, the built-in planner and
the skill descriptions in prompts. See docs/domain.md. The shared names and numbers (stations, items,
predicates, setup keys, the AC range) live in `meia.domain.vocabulary`; `meia.sim` imports them from here.

    >>> from meia.domain import CafeDomain, oracle_plan, validate_plan
    >>> d = CafeDomain.default(12)
    >>> s = d.initial_state({"dirty_tables": ["table_5"]})
    >>> plan = oracle_plan(d, s, [{"predicate": "table_clean", "target": "table_5"}])
    >>> [step["skill"] for step in plan]
    ['move_to', 'take_towel', 'move_to', 'wipe_table']
    >>> validate_plan(d, s, plan, [{"predicate": "table_clean", "target": "table_5"}]).success
    True
"""

from meia.domain.describe import describe_skill, describe_skills, plan_schema, skill_signature, skill_specs
from meia.domain.goals import Goal, ac_change_holds, all_met, goals_met, parse_goal, parse_goals, unreachable_reason
from meia.domain.oracle import oracle_length, oracle_plan, plan_case, solve
from meia.domain.score import correct_steps, count_correct_steps, removable_steps, score_plan, simulate, ssl_case
from meia.domain.skills import (
    AC_ACTIONS, SKILL_NAMES, SKILLS, Cond, Param, Skill, Step, StepError, apply, establishes, execute,
    register_skill, skill_names, unregister_skill,
    make_step, parse_plan, parse_step, plan_steps, unmet,
)
from meia.domain.state import CafeDomain, CafeState, require_state, state_from_setup
from meia.domain.vocabulary import (
    AC_CHANGES, AC_SETUP_KEYS, DEFAULT_TABLE_COUNT, DEFAULT_TABLES, FOOD, HELD_ITEMS, MESS_SETUP_KEYS,
    NEAR_TABLE_RADIUS_M, ON_OFF, OPEN_CLOSED, PREDICATE_ARGS, PREDICATES, SETUP_KEYS, SOURCE, STATIONS,
    TABLE, TEMP_MAX, TEMP_MIN, TOOLS,
)
from meia.domain.validate import ERROR_TYPES, GOAL_FAILURE_TYPES, PlanReport, classify_goal_failures, validate_plan

__all__ = [
    "AC_ACTIONS", "AC_CHANGES", "AC_SETUP_KEYS", "DEFAULT_TABLE_COUNT", "DEFAULT_TABLES", "ERROR_TYPES",
    "GOAL_FAILURE_TYPES", "FOOD", "HELD_ITEMS", "MESS_SETUP_KEYS", "NEAR_TABLE_RADIUS_M", "ON_OFF", "OPEN_CLOSED",
    "PREDICATE_ARGS", "PREDICATES", "SETUP_KEYS", "SKILLS", "SKILL_NAMES", "register_skill", "skill_names", "unregister_skill", "SOURCE", "STATIONS", "TABLE", "TEMP_MAX",
    "TEMP_MIN", "TOOLS",
    "CafeDomain", "CafeState", "Cond", "Goal", "Param", "PlanReport", "Skill", "Step", "StepError",
    "ac_change_holds", "all_met", "apply", "classify_goal_failures", "correct_steps", "count_correct_steps",
    "describe_skill", "describe_skills", "establishes", "execute", "goals_met", "make_step", "oracle_length",
    "oracle_plan", "parse_goal", "parse_goals", "parse_plan", "parse_step", "plan_case", "plan_schema",
    "plan_steps", "removable_steps", "score_plan", "simulate", "require_state", "skill_signature", "skill_specs", "solve",
    "ssl_case", "state_from_setup", "unmet", "unreachable_reason", "validate_plan",
]
