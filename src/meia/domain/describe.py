"""Skill descriptions for prompts and the JSON schema of a plan reply, generated from `skills.SKILLS`.

Nothing here is written by hand twice: names, arguments, allowed values, needs and effects all
come from the skill table, so prompts cannot drift from what the validator and oracle enforce.
"""

from __future__ import annotations

from meia.domain.skills import SKILLS, Param, Skill
from meia.domain.state import STATIONS, TEMP_MAX, TEMP_MIN, CafeDomain


def _allowed(p: Param, domain: CafeDomain | None) -> list[str] | None:
    if p.kind == "choice":
        return list(p.choices)
    if domain is None:
        return None
    if p.kind == "table":
        return list(domain.tables)
    if p.kind == "object":
        return list(domain.stations) + list(domain.tables) + list(domain.objects)
    return None


def _param_text(p: Param, domain: CafeDomain | None) -> str:
    if p.kind == "choice":
        return f"{p.name} = {' | '.join(p.choices)}" + (f" ({p.doc})" if p.doc else "")
    if p.kind == "text":
        return f"{p.name} = free text ({p.doc})"
    if p.kind == "table":
        where = domain.tables_text() if domain else "table_1 ... table_N"
        return f"{p.name} = {p.doc}: one of {where}"
    names = ", ".join(STATIONS) + (f", {domain.tables_text()}" if domain else ", table_1 ... table_N")
    extra = ", or another object in memory" if domain is None or domain.objects else ""
    if domain is not None and domain.objects:
        shown = ", ".join(domain.objects[:12]) + (", ..." if len(domain.objects) > 12 else "")
        extra = f", or an object in memory ({shown})"
    return f"{p.name} = {p.doc}: {names}{extra}"


def skill_signature(skill: Skill) -> str:
    return f"{skill.name}({', '.join(p.name for p in skill.params)})"


def describe_skill(skill: Skill, domain: CafeDomain | None = None) -> str:
    """One line: signature, arguments with their allowed values, needs, does."""
    parts = [f"- {skill_signature(skill)}:"]
    if skill.params:
        parts.append("; ".join(_param_text(p, domain) for p in skill.params) + ".")
    parts.append(f"Needs: {skill.needs}.")
    parts.append(f"Does: {skill.does}.")
    return " ".join(parts)


def describe_skills(domain: CafeDomain | None = None) -> str:
    """The skill list shown in planning prompts."""
    lines = [
        "Robot skills. A plan is a list of steps {\"skill\": name, \"args\": {...}}, executed in order.",
        "The robot holds one thing at a time; it starts with an empty hand. Served items are consumed by",
        "place; a tool (towel, mop) is released only by put_back at its station. The AC set-point stays in",
        f"{TEMP_MIN}..{TEMP_MAX} degrees.",
    ]
    lines += [describe_skill(skill, domain) for skill in SKILLS.values()]
    return "\n".join(lines)


def skill_specs(domain: CafeDomain | None = None) -> list[dict]:
    """The same information as data, for JSON prompts or documentation."""
    out = []
    for skill in SKILLS.values():
        params = []
        for p in skill.params:
            entry = {"name": p.name, "kind": p.kind, "doc": p.doc}
            allowed = _allowed(p, domain)
            if allowed is not None:
                entry["allowed"] = allowed
            params.append(entry)
        out.append({"name": skill.name, "args": params, "needs": skill.needs, "does": skill.does})
    return out


def plan_schema(domain: CafeDomain | None = None) -> dict:
    """JSON schema of a plan reply ``{"steps": [{"skill": ..., "args": {...}}, ...]}``.

    With a domain, object and table arguments are restricted to its names.
    """
    variants = []
    for skill in SKILLS.values():
        props = {}
        for p in skill.params:
            prop: dict = {"type": "string"}
            allowed = _allowed(p, domain)
            if allowed is not None:
                prop["enum"] = allowed
            if p.doc:
                prop["description"] = p.doc
            props[p.name] = prop
        variants.append({
            "type": "object",
            "properties": {
                "skill": {"type": "string", "const": skill.name},
                "args": {"type": "object", "properties": props, "required": [p.name for p in skill.params],
                         "additionalProperties": False},
            },
            "required": ["skill", "args"],
            "additionalProperties": False,
            "description": f"needs: {skill.needs}; does: {skill.does}",
        })
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "plan",
        "type": "object",
        "properties": {"steps": {"type": "array", "items": {"anyOf": variants}}},
        "required": ["steps"],
        "additionalProperties": False,
    }
