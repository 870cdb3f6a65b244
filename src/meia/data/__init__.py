"""Data files that ship with the package (read-only; found with `importlib.resources`).

``cases/instructions.jsonl`` and ``cases/heldout.jsonl`` are instruction cases in the format of DESIGN section 4
(one JSON object a line: id, kind, instruction, context.guest_table, setup, goals); ``cases/README.md`` says how they
were written and what each file is for. Read one with::

    import json
    from importlib.resources import files

    cases = [json.loads(line) for line in (files("meia.data") / "cases" / "instructions.jsonl").open()]
"""
