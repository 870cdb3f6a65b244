"""How the built-in reasoner reads EQA questions, without physics: template and objects per question.

For every question of a dataset file (DESIGN section 6), `meia.agent.eqa.parse_question` is asked what
the question is, and the reading is compared with the question's own fields: its template, the categories
of its `objects` (in order for `closer`: the subject, then the two it is compared with; as a pair for
`same_table`), its `category` (`exists`) and its `use` (`affordance`: the use row the reading maps to must
be the question's). A question the reasoner cannot read counts as not understood. This is the reading the
answer loop starts from; the loop's ACC also needs the robot to find the things.

    python benchmarks/bench_eqa_parse.py                       # the packaged eqa-v1
    python benchmarks/bench_eqa_parse.py --dataset FILE --rows # and every question that was misread
"""

from __future__ import annotations

import argparse
import json
import re
import time
from collections import Counter, defaultdict

from meia.agent.eqa import parse_question, use_row
from meia.eqa.dataset import load_dataset
from meia.errors import BadInput


def _category(name: str) -> str:
    return re.sub(r"_\d+$", "", name)


def reading(q: dict) -> tuple[str, str]:
    """``(outcome, detail)``: outcome ``right``, ``wrong`` or ``not understood``."""
    try:
        p = parse_question(q["question"])
    except BadInput as exc:
        return "not understood", str(exc)[:120]
    t = q["template"]
    got = f"{p.kind} {p.objects}" + (f" use={p.use!r}" if p.use else "")
    if p.kind != t:
        return "wrong", got
    gold = [_category(o) for o in q.get("objects") or []]
    if t == "same_table_item":
        ok = p.objects[:1] == gold[:1]
    elif t == "same_table":
        ok = sorted(p.objects[:2]) == sorted(gold[:2])
    elif t == "closer":
        ok = p.objects[:3] == gold[:3]
    elif t == "exists":
        ok = p.objects[:1] == [q.get("category")]
    else:
        row = use_row(p.use or "")
        ok = row is not None and row["use"] == q.get("use")
    return ("right" if ok else "wrong"), got


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset", default=None, help="a dataset file (default: the packaged eqa-v1)")
    ap.add_argument("--rows", action="store_true", help="also list every question not read right")
    args = ap.parse_args(argv)
    data = load_dataset(args.dataset)
    t0 = time.perf_counter()
    per = defaultdict(Counter)
    rows = []
    for q in data["questions"]:
        outcome, detail = reading(q)
        per[q["template"]][outcome] += 1
        if outcome != "right":
            rows.append({"id": q["id"], "template": q["template"], "question": q["question"], "outcome": outcome,
                         "read_as": detail})
    total = Counter()
    for c in per.values():
        total.update(c)
    n = sum(total.values())
    report = {"model": "builtin", "dataset": args.dataset or "eqa-v1 (packaged)", "questions": n,
              "read_right": round(total["right"] / n, 4) if n else None,
              "per_template": {t: {"n": sum(c.values()), "right": c["right"], "wrong": c["wrong"],
                                   "not_understood": c["not understood"]} for t, c in sorted(per.items())},
              "seconds": round(time.perf_counter() - t0, 2)}
    if args.rows:
        report["misread"] = rows
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
