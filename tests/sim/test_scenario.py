"""Guest profiles and the pipeline rounds: determinism, valid goals, disjoint splits, feasible seating, the scene."""

import json
import subprocess
import sys
from importlib.resources import files

import pytest

from meia.data.guests import fill_table, load_profiles, norm_text
from meia.domain import CafeDomain, goals_met, oracle_plan, parse_goals, state_from_setup, unreachable_reason
from meia.errors import BadInput
from meia.sim import guests as G
from meia.sim import scenario as S
from meia.sim.scenes import validate_scene

ROUNDS = 120


@pytest.fixture(scope="module")
def rounds():
    return {split: S.make_rounds(5, ROUNDS, split) for split in ("train", "heldout")}


# ---------------------------------------------------------------- the profiles file
def test_profiles_cover_every_need_kind_with_enough_phrasings():
    p = load_profiles()
    kinds = {n.kind for n in p.needs}
    assert kinds == {"order", "temperature", "lights", "curtains", "dirty_table", "spill"}
    items = {g["item"] for n in p.needs for g in n.goals if g["predicate"] == "served"}
    assert items == {"coffee", "water", "milk", "bread"}  # what the stations make
    for n in p.needs:
        assert len(n.phrasings.train) >= 4 and len(n.phrasings.heldout) >= 2, n.id
    for q in p.questions:
        assert len(q.phrasings.train) >= 4 and len(q.phrasings.heldout) >= 2, q.id
    assert {q.kind for q in p.questions} == {"where", "free_window_table", "how_far", "direction"}
    assert set(p.wishes) == {"window", "quiet", "bar"}
    assert "charge my phone" in " ".join(p.question("where_charger").phrasings.train)


def test_train_and_heldout_phrasings_are_disjoint_and_fresh():
    p = load_profiles()
    train = {norm_text(t) for t in p.all_phrasings("train")}
    heldout = {norm_text(t) for t in p.all_phrasings("heldout")}
    assert train and heldout and not train & heldout
    # written fresh: no phrasing is a case instruction or an NLU prototype, and no held-out one
    # shares a 5-word run with the lexicon (held-out words never tune the language understanding)
    cases = []
    for f in (files("meia.data") / "cases").iterdir():
        if f.name.endswith(".jsonl"):
            cases += [json.loads(line)["instruction"] for line in f.read_text().splitlines() if line.strip()]
    lex = json.loads((files("meia.data") / "nlu_lexicon.json").read_text())
    protos = [t for bank in lex["prototypes"].values() for t in bank]
    taken = {norm_text(t) for t in cases + protos}
    assert not (train | heldout) & taken

    def grams(t, n=5):
        w = norm_text(t).split()
        return {tuple(w[i:i + n]) for i in range(len(w) - n + 1)}

    lex_grams = set().union(*(grams(t) for t in protos))
    for t in p.all_phrasings("heldout"):
        assert not grams(t) & lex_grams, t


def _write(tmp_path, data):
    path = tmp_path / "profiles.json"
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


def test_bad_profile_files_are_bad_input_in_one_line(tmp_path):
    good = json.loads((files("meia.data") / "guest_profiles.json").read_text())
    assert load_profiles(_write(tmp_path, good)).need("coffee").kind == "order"
    bad = []
    with pytest.raises(BadInput, match="cannot read guest profiles") as e:
        load_profiles(tmp_path / "nope.json")
    bad.append(e)
    with pytest.raises(BadInput, match="not valid JSON") as e:
        load_profiles(_write(tmp_path, '{"version": 1, "needs": ['))
    bad.append(e)
    with pytest.raises(BadInput, match="version") as e:
        load_profiles(_write(tmp_path, {**good, "version": 2}))
    bad.append(e)
    leak = json.loads(json.dumps(good))
    leak["needs"][0]["phrasings"]["heldout"].append(leak["needs"][0]["phrasings"]["train"][0])
    with pytest.raises(BadInput, match="share the phrasing") as e:
        load_profiles(_write(tmp_path, leak))
    bad.append(e)
    goal = json.loads(json.dumps(good))
    goal["needs"][0]["goals"] = [{"predicate": "served", "item": "tea", "target": "{table}"}]
    with pytest.raises(BadInput, match="needs.0.goals") as e:
        load_profiles(_write(tmp_path, goal))
    bad.append(e)
    ref = json.loads(json.dumps(good))
    ref["profiles"][0]["needs"].append("caviar")
    with pytest.raises(BadInput, match="unknown need 'caviar'") as e:
        load_profiles(_write(tmp_path, ref))
    bad.append(e)
    few = json.loads(json.dumps(good))
    few["questions"][0]["phrasings"]["train"] = few["questions"][0]["phrasings"]["train"][:2]
    with pytest.raises(BadInput, match="questions.0.phrasings.train") as e:
        load_profiles(_write(tmp_path, few))
    bad.append(e)
    for e in bad:
        assert "\n" not in str(e.value)


# ---------------------------------------------------------------- rounds
def test_same_seed_same_bytes_in_another_process():
    here = json.dumps(S.make_rounds(11, 5, "heldout"), sort_keys=True)
    assert here == json.dumps(S.make_rounds(11, 5, "heldout"), sort_keys=True)
    code = "import json; from meia.sim.scenario import make_rounds; print(json.dumps(make_rounds(11, 5, 'heldout'), sort_keys=True))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONHASHSEED": "123", "PATH": ""}).stdout.strip()
    assert out == here
    assert json.dumps(S.make_round(12, 0)) != json.dumps(S.make_round(11, 0))
    assert json.dumps(S.pipeline_scene(4)) == json.dumps(S.pipeline_scene(4))


def _structure(r):
    keep = dict(r, split=None, group={**r["group"], "wish_text": None})
    keep["needs"] = [{k: v for k, v in n.items() if k not in ("text", "vague")} | {"vague": n["vague"] is not None}
                     for n in r["needs"]]
    keep["questions"] = [{k: v for k, v in q.items() if k != "text"} for q in r["questions"]]
    keep["anomalies"] = [{k: v for k, v in a.items() if k != "mention"} for a in r["anomalies"]]
    return keep


def test_every_round_is_feasible_and_its_needs_are_real(rounds):
    domain = CafeDomain.default()
    p = load_profiles()
    sizes = set()
    for r in rounds["train"]:
        size, wish = r["group"]["size"], r["group"]["wish"]
        sizes.add(size)
        assert 1 <= size <= 6 and len(r["group"]["profiles"]) == size
        assert r["id"] == f"r{r['index']:03d}" and json.loads(json.dumps(r)) == r
        free = S.suitable_free(size, wish, r["occupied"])
        assert free, r["id"]
        for t, n in r["occupied"].items():
            assert 1 <= n <= S._tables()[t].seats
        if any(q["kind"] == "free_window_table" for q in r["questions"]):
            assert len([t for t in S._free_window_tables(r["occupied"])]) >= 2
        kinds = [n["kind"] for n in r["needs"] if n["kind"] != "order"]
        assert len(kinds) == len(set(kinds)), r["id"]
        for table in free[:2]:
            goals = parse_goals(domain, S.round_goals(r, table))  # the domain's goal validator
            state = state_from_setup(domain, fill_table(r["setup"], table))
            assert unreachable_reason(goals, state) is None, r["id"]
            assert not any(goals_met(goals, state)), (r["id"], table)  # every need has something to do
        for need in r["needs"]:
            assert need["goals"] == p.need(need["need"]).goals
            assert (need["vague"] is None) or need["text"] == need["vague"]["text"]
        for a in r["anomalies"]:
            assert a["kind"] in S.ANOMALY_KINDS and a["when"] in S.ANOMALY_WHEN and a["where"] in ("own_table", "floor")
    assert sizes == {1, 2, 3, 4, 5, 6}
    r = rounds["train"][0]
    table = S.suitable_free(r["group"]["size"], r["group"]["wish"], r["occupied"])[0]
    assert oracle_plan(domain, state_from_setup(domain, fill_table(r["setup"], table)), S.round_goals(r, table))


def test_train_and_heldout_rounds_share_the_situation_not_the_words(rounds):
    p = load_profiles()
    heldout_texts = {norm_text(t) for t in p.all_phrasings("heldout")}
    train_texts = {norm_text(t) for t in p.all_phrasings("train")}
    for a, b in zip(rounds["train"], rounds["heldout"]):
        assert _structure(a) == _structure(b)
        for n in a["needs"]:
            assert norm_text(n["text"]) in train_texts
        for n in b["needs"]:
            assert norm_text(n["text"]) in heldout_texts
            if n["vague"]:
                assert norm_text(n["vague"]["answer"]) in heldout_texts
        for q in b["questions"]:
            assert norm_text(q["text"]) in heldout_texts
        if b["group"]["wish"]:
            assert norm_text(b["group"]["wish_text"]) in heldout_texts
        for a in b["anomalies"]:
            assert {norm_text(t) for t in a["mention"].values()} <= heldout_texts


def test_question_targets_exist_in_the_pipeline_scene(rounds):
    asked = {q["target"] for rs in rounds.values() for r in rs for q in r["questions"] if q["target"]}
    assert {"phone_charger", "door", "bar"} <= asked
    for seed in range(12):
        scene = S.pipeline_scene(seed)
        validate_scene(scene)  # fits on the tables, names free
        for target in S.question_targets():
            assert S.scene_has(scene, target), (seed, target)
        cats = [o["category"] for o in scene["objects"]]
        assert len(cats) == len(set(cats)) and len(cats) == len([t for t in S.question_targets() if t in cats]) + 3
    with pytest.raises(BadInput):
        S.make_round(0, -1)
    with pytest.raises(BadInput):
        S.make_round(0, 0, "test")


def test_apply_round_seat_and_anomalies_in_the_world(rounds):
    from meia.sim import goals as SG
    from meia.sim.scenes import build_scene

    r = next(r for r in rounds["train"] if len(r["occupied"]) >= 2 and any(n["kind"] == "dirty_table" for n in r["needs"]))
    world = build_scene(S.pipeline_scene(5))
    try:
        for target in S.question_targets():
            assert any(o.name == target or o.category == target for o in world.objects.values()), target
        groups = S.apply_round(world, r)
        occ = G.occupied(world)
        assert {t: len(v) for t, v in occ.items() if v} == r["occupied"]
        assert [g.table for g in groups] == list(r["occupied"])
        assert world.devices.state()["lights"] == r["setup"]["lights"]
        assert world.devices.ac.temperature == r["setup"]["ac"]["temperature"]
        size, wish = r["group"]["size"], r["group"]["wish"]
        free = G.suitable_tables(world, size, wish)
        assert free == S.suitable_free(size, wish, r["occupied"])
        group = G.arrive(world, size, r["group"]["profiles"], wish)
        table = free[0]
        G.seat(world, group, table)
        made = S.after_seating(world, r, table)
        assert made and not SG.table_clean(world, table)
        mention = {"own_table": "It's wet by us.", "other_table": "It's wet by {table}."}
        results = [S.inject_anomaly(world, {**a, "mention": mention}, table) for a in
                   ({"kind": "spill", "where": "floor"}, {"kind": "garbage", "where": "own_table"}, {"kind": "chair"})]
        assert results[0]["table"] != table and not SG.floor_clean(world, results[0]["table"])
        assert results[0]["text"] == f"It's wet by {results[0]['table'].replace('_', ' ')}."
        assert results[1]["text"] == "It's wet by us."
        assert results[1]["table"] == table and not SG.floor_clean(world, table)
        chair = results[2]["objects"][0]
        assert chair not in group.chairs and not world.chairs_straight(results[2]["table"])
        assert all(r_["goal"]["target"] == r_["table"] for r_ in results)
        # the next round starts clean: no guests, messes or knocked chairs left
        S.apply_round(world, {**r, "occupied": {}})
        assert not G.guests(world) and not world.anomalies() and all(world.chairs_straight(t) for t in world.tables)
    finally:
        world.close()
