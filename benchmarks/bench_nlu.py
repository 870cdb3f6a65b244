"""Language-understanding benchmark: the built-in summary role alone (no physics, no planning). Prints JSON.

    .venv/bin/python benchmarks/bench_nlu.py --cases FILE [--failures N]
    .venv/bin/python benchmarks/bench_nlu.py --guest-train [--table table_3] [--other table_7]

For each case (JSON Lines in the package's case format, read by `meia.data.cases.read_cases`) the summary role of
`meia.agent` is asked exactly as `meia.agent.instruct.InstructionAgent` asks it (a `SummaryRole` over the cafe's
tables, the guest's words as ``dialogue`` and ``context.guest_table``), answered by the ``builtin`` model, parsed by
the role, and the multiset of goals is compared with the case's goals. A case counts as exact when the two multisets
are equal; ``failures`` lists the others with what was expected and what came back (``unknown`` too).

``--guest-train`` reads only the ``train`` phrasings of ``meia/data/guest_profiles.json`` (never the held-out ones):
each need's phrasings with its goals ({table} = ``--table``, also the guest's table), the vague first wordings
(expected: no goal, so the robot asks), and the anomaly mentions (a spill or garbage -> ``floor_clean``, a chair ->
``chairs_straight``; at the guest's own table or at ``--other``).

Output: ``{"model": "builtin", "cases": FILE or "guest-train", "n", "exact", "rate", "seconds_per_case",
"seconds_load", "failures": [{"id", "instruction", "expected", "got", "unknown"}]}``. The first call loads the
packaged MiniLM; its time is reported apart. Deterministic and offline.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from importlib.resources import files

from meia.errors import BadInput

_MENTION_GOAL = {"garbage": "floor_clean", "spill": "floor_clean", "chair": "chairs_straight"}


def _key(goals) -> Counter:
    return Counter(json.dumps(g, sort_keys=True) for g in goals)


def cases_from_file(path: str) -> list[dict]:
    from meia.data.cases import read_cases

    rows = read_cases(path)
    bad = [err for _, case, err in rows if err]
    if bad:
        raise BadInput(f"{path}: {bad[0]}" + (f" (and {len(bad) - 1} more bad lines)" if len(bad) > 1 else ""))
    return [{"id": c.id, "instruction": c.instruction, "guest_table": c.guest_table, "goals": c.goal_dicts()}
            for _, c, _ in rows]


def cases_from_guest_train(table: str, other: str) -> list[dict]:
    """The train phrasings of the guest profiles only (the held-out ones are never read)."""
    data = json.loads((files("meia.data") / "guest_profiles.json").read_text(encoding="utf-8"))
    out = []

    def fill(goals, t):
        return [json.loads(json.dumps(g).replace("{table}", t)) for g in goals]

    for need in data["needs"]:
        for k, text in enumerate(need["phrasings"]["train"]):
            out.append({"id": f"need:{need['id']}:{k}", "instruction": text, "guest_table": table,
                        "goals": fill(need["goals"], table)})
        for k, v in enumerate((need.get("vague") or {}).get("train", [])):
            out.append({"id": f"vague:{need['id']}:{k}", "instruction": v["text"], "guest_table": table, "goals": []})
            out.append({"id": f"answer:{need['id']}:{k}", "instruction": v["answer"], "guest_table": table,
                        "goals": fill(need["goals"], table)})
    for kind, where in data["mentions"].items():
        for place, phr in where.items():
            t = table if place == "own_table" else other
            spoken = "table " + other.split("_")[1]
            for k, text in enumerate(phr["train"]):
                out.append({"id": f"mention:{kind}:{place}:{k}", "instruction": text.replace("{table}", spoken),
                            "guest_table": table, "goals": [{"predicate": _MENTION_GOAL[kind], "target": t}]})
    return out


def summarise(text: str, guest_table: str | None):
    """The builtin summary role's reply for `text`, asked as InstructionAgent asks it: (goals, unknown)."""
    from meia.agent.builtin import BuiltinModel
    from meia.agent.roles import SummaryRole, ask
    from meia.domain import CafeDomain

    role = SummaryRole(CafeDomain.default(12))
    inputs = {"dialogue": text, "guest_table": guest_table}
    reply, _, _ = ask(role, BuiltinModel(), inputs)
    s = role.parse(reply.text)
    return s.goals, s.unknown


def run(cases: list[dict], label: str, max_failures: int) -> dict:
    t = time.perf_counter()
    from meia.agent import nlu

    nlu.load_model()
    load = time.perf_counter() - t
    exact, failures, start = 0, [], time.perf_counter()
    for c in cases:
        goals, unknown = summarise(c["instruction"], c["guest_table"])
        if _key(goals) == _key(c["goals"]):
            exact += 1
        else:
            failures.append({"id": c["id"], "instruction": c["instruction"], "expected": c["goals"], "got": goals,
                             "unknown": unknown})
    per = (time.perf_counter() - start) / max(1, len(cases))
    return {"model": "builtin", "cases": label, "n": len(cases), "exact": exact,
            "rate": round(exact / max(1, len(cases)), 4), "seconds_per_case": round(per, 4),
            "seconds_load": round(load, 2), "failures": failures[:max_failures]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--cases", metavar="FILE", help="a cases file (JSON Lines, the package's case format)")
    src.add_argument("--guest-train", action="store_true", help="the guest profiles' train phrasings")
    ap.add_argument("--table", default="table_3", help="the guest's table for --guest-train (default table_3)")
    ap.add_argument("--other", default="table_7", help="the other table in --guest-train mentions (default table_7)")
    ap.add_argument("--failures", type=int, default=1000, help="list at most this many failures (default 1000)")
    args = ap.parse_args(argv)
    try:
        from meia.domain import CafeDomain

        d = CafeDomain.default(12)
        for name in (args.table, args.other):
            if not d.is_table(name):
                raise BadInput(f"{name!r} is not a table (tables: {d.tables_text()})")
        cases = cases_from_file(args.cases) if args.cases else cases_from_guest_train(args.table, args.other)
        out = run(cases, args.cases or "guest-train", max(0, args.failures))
    except BadInput as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
