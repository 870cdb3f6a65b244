"""The instruction-case model (meia.data.cases): the packaged sets parse; every bad case gets one clear line."""

import json

import pytest

from meia.data.cases import (
    CASE_KINDS, CASE_SETS, ACSetup, Case, Setup, case_set_path, load_case_set, parse_case, read_cases,
)
from meia.domain import vocabulary as V
from meia.domain import CafeDomain, all_met, oracle_plan, parse_goals
from meia.errors import BadInput

LIGHTS_ON = [{"predicate": "lights", "state": "on"}]


def _case(**changes) -> dict:
    case = {"id": "t-1", "kind": "short", "instruction": "Lights, please.", "context": {"guest_table": "table_3"},
            "setup": {"lights": "off"}, "goals": LIGHTS_ON}
    case.update(changes)
    return {k: v for k, v in case.items() if v is not None}


def _raw(name: str) -> list[dict]:
    return [json.loads(line) for line in case_set_path(name).read_text(encoding="utf-8").splitlines() if line.strip()]


@pytest.mark.parametrize("name, count", [("instructions", 60), ("heldout", 34)])
def test_packaged_sets_parse_fully_and_round_trip(name, count):
    cases = load_case_set(name)
    assert len(cases) == count and {c.kind for c in cases} == set(CASE_KINDS)
    assert [c.to_dict() for c in cases] == _raw(name)  # nothing lost, nothing added
    d = CafeDomain.default()
    for c in cases[:: max(1, count // 12)]:
        goals = parse_goals(d, c.goal_dicts())
        assert goals == c.domain_goals() and c.guest_table in d.tables
        assert not all_met(goals, c.initial_state()) and oracle_plan(d, c.initial_state(), c.goal_dicts())


def test_the_model_keys_are_the_vocabulary():
    assert tuple(Setup.model_fields) == V.SETUP_KEYS
    assert tuple(ACSetup.model_fields) == V.AC_SETUP_KEYS
    assert set(Case.model_fields) == {"id", "kind", "instruction", "context", "setup", "goals"}
    assert CASE_SETS == ("instructions", "heldout")


def test_optional_parts_default_and_stay_out_of_the_dict():
    c = parse_case({"id": "m-1", "kind": "long", "instruction": "Clean up by 2.",
                    "setup": {"garbage_near": ["table_2"], "ac": {"power": "off"}},
                    "goals": [{"predicate": "floor_clean", "target": "table_2"}]})
    assert c.guest_table is None and c.setup.lights == V.DEFAULT_LIGHTS and c.setup.ac.temperature == V.DEFAULT_TEMPERATURE
    assert c.setup.to_dict() == {"garbage_near": ["table_2"], "ac": {"power": "off"}}
    assert c.to_dict()["goals"] == [{"predicate": "floor_clean", "target": "table_2"}] and "context" not in c.to_dict()
    assert c.initial_state().spills == {"table_2"}


BAD_CASES = [  # (what is wrong, the case, words its error line must contain)
    ("missing goal argument", _case(goals=[{"predicate": "served", "target": "table_1"}]), "goals[0]: goal served: missing field 'item'"),
    ("unknown predicate", _case(goals=[{"predicate": "levitate"}]), "unknown goal predicate 'levitate'"),
    ("extra goal argument", _case(goals=[{"predicate": "lights", "state": "on", "dim": 3}]), "unexpected field 'dim'"),
    ("bad goal value", _case(goals=[{"predicate": "served", "item": "tea", "target": "table_1"}]), "got 'tea'"),
    ("goal table unknown", _case(goals=[{"predicate": "table_clean", "target": "table_13"}]), "'table_13' is not a table"),
    ("bad guest table", _case(context={"guest_table": "table_99"}), "context.guest_table: 'table_99' is not a table"),
    ("bad setup table", _case(setup={"spills_near": ["patio"]}), "setup.spills_near: 'patio' is not a table"),
    ("extra key", _case(colour="red"), "unknown key 'colour' (allowed: id, kind, instruction"),
    ("extra setup key", _case(setup={"dirty_chairs": []}), "unknown key 'dirty_chairs' in setup (allowed: dirty_tables"),
    ("extra ac key", _case(setup={"ac": {"mode": "cool"}}), "unknown key 'mode' in setup.ac"),
    ("bad ac temperature", _case(setup={"ac": {"temperature": 99}}), "setup.ac.temperature must be a whole number of degrees in 16..30"),
    ("ac temperature as text", _case(setup={"ac": {"temperature": "24"}}), "setup.ac.temperature must be a whole number, got '24'"),
    ("ac temperature fractional", _case(setup={"ac": {"temperature": 24.5}}), "setup.ac.temperature must be a whole number"),
    ("bad lights", _case(setup={"lights": "dim"}), "setup.lights must be one of 'on', 'off', got 'dim'"),
    ("setup list as text", _case(setup={"dirty_tables": "table_1"}), "setup.dirty_tables must be a list"),
    ("instruction not text", _case(instruction=5), "instruction must be a string, got 5"),
    ("instruction blank", _case(instruction="   "), "instruction must not be empty"),
    ("unknown kind", _case(kind="medium"), "kind must be one of 'short', 'long', got 'medium'"),
    ("missing goals", _case(goals=None), "missing key 'goals'"),
    ("no goals", _case(goals=[]), "goals must not be empty"),
    ("goals not a list", _case(goals={"predicate": "lights", "state": "on"}), "goals must be a list"),
    ("goal not an object", _case(goals=["lights"]), "a goal must be an object"),
    ("missing id", _case(id=None), "missing key 'id'"),
    ("context not an object", _case(context="table_3"), "context must be an object"),
    ("contradictory goals", _case(goals=LIGHTS_ON + [{"predicate": "lights", "state": "off"}]), "contradictory goals"),
    ("impossible ac goal", _case(setup={"ac": {"temperature": 16}}, goals=[{"predicate": "ac", "change": "cooler"}]),
     "already the minimum 16"),
]


@pytest.mark.parametrize("what, case, words", BAD_CASES, ids=[b[0] for b in BAD_CASES])
def test_a_bad_case_is_one_clear_bad_input_line(what, case, words):
    with pytest.raises(BadInput) as exc:
        parse_case(case)
    message = str(exc.value)
    assert words in message and "\n" not in message and "pydantic" not in message and len(message) < 300


def test_read_cases_reports_each_bad_line_and_keeps_the_rest(tmp_path):
    lines = [json.dumps(_case(id="good-1")), "", "{not json", json.dumps([1, 2]), json.dumps(_case(id="good-1"))]
    lines += [json.dumps(dict(case, id=f"bad-{k}")) for k, (_, case, _) in enumerate(BAD_CASES) if "id" in case]
    lines += ["   ", json.dumps(_case(id="good-2", setup={"garbage_near": ["table_2"]}))]
    path = tmp_path / "cases.jsonl"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    rows = read_cases(path)
    assert [n for n, _, _ in rows] == [n for n, line in enumerate(lines, 1) if line.strip()]
    good = [(n, c) for n, c, e in rows if e is None]
    assert [(n, c.id) for n, c in good] == [(1, "good-1"), (len(lines), "good-2")]
    errors = {n: e for n, c, e in rows if e is not None}
    assert all(c is None for n, c, e in rows if e is not None)
    assert errors[3].startswith("line 3: not valid JSON")
    assert errors[4] == "line 4: a case must be a JSON object, got list"
    assert errors[5] == "line 5: duplicate id 'good-1' (first used on line 1)"
    with_id = [b for b in BAD_CASES if "id" in b[1]]
    for n, (_, _, words) in zip(range(6, 6 + len(with_id)), with_id):
        assert errors[n].startswith(f"line {n}: ") and words in errors[n] and "\n" not in errors[n]


def test_an_unreadable_or_empty_file_is_bad_input(tmp_path):
    with pytest.raises(BadInput, match="cannot read cases file"):
        read_cases(tmp_path / "missing.jsonl")
    (tmp_path / "latin1.jsonl").write_bytes(b'{"id": "caf\xe9"}\n')
    with pytest.raises(BadInput, match="cannot read cases file"):
        read_cases(tmp_path / "latin1.jsonl")
    (tmp_path / "empty.jsonl").write_text("\n  \n", encoding="utf-8")
    with pytest.raises(BadInput, match="holds no cases"):
        read_cases(tmp_path / "empty.jsonl")
    with pytest.raises(BadInput, match="cannot read"):
        read_cases(tmp_path)  # a folder


def test_table_names_are_checked_against_the_given_tables(tmp_path):
    tables = ["window_table", "corner_table"]
    case = _case(context={"guest_table": "corner_table"}, goals=[{"predicate": "table_clean", "target": "window_table"}],
                 setup={"dirty_tables": ["window_table"]})
    assert parse_case(case, tables).guest_table == "corner_table"
    with pytest.raises(BadInput, match="'corner_table' is not a table of this cafe"):
        parse_case(case)  # the default cafe has table_1 ... table_12
    with pytest.raises(BadInput, match=r"'table_3' is not a table of this cafe \(tables: window_table, corner_table\)"):
        parse_case(_case(), tables)
    path = tmp_path / "c.jsonl"
    path.write_text(json.dumps(case) + "\n", encoding="utf-8")
    assert read_cases(path, tables)[0][2] is None and read_cases(path)[0][2].startswith("line 1: context.guest_table")


def test_unknown_case_set_is_named():
    with pytest.raises(BadInput, match="unknown case set 'train'.*instructions, heldout"):
        load_case_set("train")
