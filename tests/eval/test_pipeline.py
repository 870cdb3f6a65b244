"""pipeline-v1: one round end to end in physics with the builtin model, the runner's resume, grading, bad input.

The explored memory is the repository-wide ``explored`` fixture (the default cafe); the rounds' worlds hold the
pipeline scene, whose added objects the robot then does not know (no question here asks for one).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from meia.domain import STATIONS
from meia.errors import BadInput
from meia.eval import pipeline as P
from meia.eval import registry

ISSUE_KEYS = {"round", "success", "group", "table", "needs_met", "needs_total", "questions_correct",
              "anomalies_handled", "failures"}
VAGUE = "Hmm, could you sort that out for me?"


def spec_by_hand() -> dict:
    """A round written here (the scenario format): two guests wanting the window, a vague need, a spill
    by their table after they sit, a question about a station."""
    return {"id": "t000", "seed": 0, "index": 0, "split": "train",
            "group": {"size": 2, "profiles": ["student", "student"], "wish": "window",
                      "wish_text": "Could we sit by the window?"},
            "occupied": {"table_1": 1}, "setup": {"lights": "on", "curtains": "open"},
            "needs": [{"guest": 0, "need": "lights_off", "kind": "lights", "text": VAGUE,
                       "goals": [{"predicate": "lights", "state": "off"}],
                       "vague": {"text": VAGUE, "answer": "Please switch the lights off."}}],
            "questions": [{"guest": 1, "id": "where_trash", "kind": "where", "target": "trash_bin",
                           "text": "Where is the trash bin?"}],
            "anomalies": [{"kind": "spill", "when": "after_seating", "where": "own_table"}]}


def cheap_seed() -> int:
    """A seed whose round 0 is short (few needs, no chair to carry) and asks only about stations."""
    from meia.sim.scenario import make_round

    def cost(s):
        sp = make_round(s, 0)
        if not all(q["target"] in STATIONS for q in sp["questions"]):
            return math.inf
        return (8 * len(sp["needs"]) + 15 * len(sp["anomalies"]) + 20 * any(a["kind"] == "chair" for a in sp["anomalies"])
                + 5 * sum(n["kind"] in ("temperature", "dirty_table") for n in sp["needs"]))

    return min(range(60), key=lambda s: (cost(s), s))


@pytest.fixture(scope="module")
def scene():
    from meia.sim.scenario import pipeline_scene

    return pipeline_scene(0)


def test_a_round_end_to_end_is_graded_on_the_scenario(explored, scene, tmp_path):
    chat = P.make_chat("builtin")
    rec = P.run_round(spec_by_hand(), chat, explored[0], scene, out_dir=tmp_path)
    assert ISSUE_KEYS <= set(rec) and rec["model"] == "builtin" and rec["tokens"] == 0
    assert rec["success"], rec["failures"]
    assert rec["table"] in ("table_2", "table_3", "table_4") and rec["seated_ok"]  # a free window table
    assert (rec["needs_met"], rec["questions_correct"], rec["anomalies_handled"]) == (1, 1, 1)
    talk = [(t["speaker"], t["text"]) for t in rec["dialogue"]]
    g0, g1 = rec["group"]
    assert talk[1] == (g0, "Could we sit by the window?") and "2 of you" in talk[0][1]
    # the vague wish: one clarifying question, the guest's answer, then the plan of the whole conversation
    k = talk.index((g0, VAGUE))
    assert talk[k + 1][0] == "robot" and "sort that out" in talk[k + 1][1]
    assert talk[k + 2] == (g0, "Please switch the lights off.")
    lights = next(p for p in rec["plans"] if p["goals"] == [{"predicate": "lights", "state": "off"}])
    assert [s["skill"] for s in lights["steps"]] == ["move_to", "control_lights"]
    # the spill was seen by the robot itself and mopped (its own request, no guest words)
    mop = next(p for p in rec["plans"] if p["request"].startswith("(seen by the robot)"))
    assert {"predicate": "floor_clean", "target": rec["table"]} in mop["goals"]
    assert "mop_floor" in [s["skill"] for s in mop["steps"]]
    assert rec["answers"][0]["answer"]["target"] == "trash_bin" and rec["answers"][0]["correct"]
    assert any(t == ("robot", rec["answers"][0]["answer"]["text"]) for t in talk)  # said on the chest display
    assert rec["model_calls"] >= 4 and rec["path_m"] > 5 and len(rec["trajectory"]) > 5
    assert {n for n, _, _ in rec["guests_xy"]} >= {g0, g1}
    assert rec["frames"] and all((tmp_path / f).stat().st_size > 0 for f in rec["frames"])
    json.dumps(rec)  # JSON-able (the runner writes it)


def test_the_benchmark_runs_resumes_and_prints_the_issue_layout(memory_dir, tmp_path):
    seed = cheap_seed()
    bench = registry.get("pipeline")
    results = tmp_path / "pipeline.jsonl"
    records, summary = bench.run(results, rounds=1, seed=seed, memory_dir=str(memory_dir))
    assert set(summary) >= {"benchmark", "model", "rounds", "esr", "per_round"}
    assert summary["benchmark"] == "pipeline-v1" and summary["model"] == "builtin" and summary["rounds"] == 1
    row = summary["per_round"][0]
    assert ISSUE_KEYS <= set(row) and row["round"] == 1 and isinstance(row["failures"], list)
    assert "error" not in records[0], records[0].get("traceback")
    assert summary["esr"] == float(row["success"])
    assert row["success"] == (not row["failures"])
    lines = results.read_text().splitlines()
    again, summary2 = bench.run(results, rounds=1, seed=seed, memory_dir=str(memory_dir))  # resumes: nothing to run
    assert results.read_text().splitlines() == lines and again == records and summary2 == summary
    with pytest.raises(BadInput, match="split"):  # another split is another config: refused, file untouched
        bench.run(results, rounds=1, seed=seed, memory_dir=str(memory_dir), split="heldout")
    assert bench.table(summary).startswith("model: builtin")


def test_grading_reads_the_world(scene):
    from meia.sim import guests as G

    with P.build_world(scene) as world:
        charger = next(o for o in scene["objects"] if o["category"] == "phone_charger")
        cx, cy = charger["position"][:2]
        group = G.arrive(world, 1, "student")
        G.seat(world, group, "table_6")
        asker = group.guests[0]
        q = {"id": "where_charger", "kind": "where", "target": "phone_charger"}

        def entry(**ans):
            return {"answer": {"target": None, "position": None, "distance_m": None, "direction": None, **ans},
                    "asker": asker}

        assert P.grade_answer(world, q, entry(target=charger["name"], position=[cx + 0.5, cy]), None)[0]
        ok, why = P.grade_answer(world, q, entry(target=charger["name"], position=[cx + 1.0, cy]), None)
        assert not ok and "from any real phone_charger" in why
        ok, why = P.grade_answer(world, q, entry(target="vase_1", position=[cx, cy]), None)
        assert not ok and "not a phone_charger" in why
        assert not P.grade_answer(world, q, entry(target=None), None)[0]  # "none" while the cafe has one
        assert not P.grade_answer(world, q, None, None)[0]
        gx, gy = world.position(asker)[:2]
        bx, by = world.center_of("trash_bin")[:2]
        true_d = math.hypot(bx - gx, by - gy)
        far = {"id": "how_far_trash", "kind": "how_far", "target": "trash_bin"}
        assert P.grade_answer(world, far, entry(target="trash_bin", position=[bx, by], distance_m=true_d * 1.15), None)[0]
        assert not P.grade_answer(world, far, entry(target="trash_bin", position=[bx, by], distance_m=true_d * 1.5), None)[0]
        from meia.agent.spatial import direction_words

        truth = direction_words((gx, gy), (bx, by), world.yaw(asker))
        way = {"id": "direction_trash", "kind": "direction", "target": "trash_bin"}
        assert P.grade_answer(world, way, entry(target="trash_bin", position=[bx, by], direction=truth), None)[0]
        opposite = {"ahead": "behind", "behind": "ahead", "to your left": "to your right",
                    "to your right": "to your left"}[truth]
        assert not P.grade_answer(world, way, entry(target="trash_bin", position=[bx, by], direction=opposite), None)[0]
        window = {"id": "free_window", "kind": "free_window_table", "target": None}
        feats = G.table_features(world)
        free_window = [t for t in world.tables if "window" in feats[t]]
        assert P.grade_answer(world, window, entry(target=free_window[0]), None)[0]
        G.seat(world, G.arrive(world, 1, "student"), free_window[0])
        ok, why = P.grade_answer(world, window, entry(target=free_window[0]), None)
        assert not ok and "guests sit" in why
        assert not P.grade_answer(world, window, entry(target="table_6"), None)[0]  # not by the window
        # an anomaly is handled when its goal holds in the world
        spill = world.make_spill("table_6")
        a = {"kind": "spill", "when": "after_needs", "where": "own_table"}
        info = {"kind": "spill", "table": "table_6", "objects": [spill],
                "goal": {"predicate": "floor_clean", "target": "table_6"}}
        assert not P.anomaly_handled(world, a, info, "table_6")[0]
        world.remove_object(spill)
        assert P.anomaly_handled(world, a, info, "table_6")[0]


def test_a_guest_asked_again_rewords_from_the_same_split():
    from types import SimpleNamespace

    from meia.agent.dialogue import clarifying_question
    from meia.agent.roles import Summary
    from meia.data.guests import load_profiles

    prof = load_profiles()
    heldout = prof.need("water").phrasings.of("heldout")
    r = SimpleNamespace(spec={"split": "heldout"}, profiles=lambda: prof)
    need = {"need": "water", "text": heldout[0], "vague": None}
    again = P.guest_reply(r, need, clarifying_question(Summary([])))
    assert again in heldout and again != heldout[0]  # reworded, still a held-out phrasing
    part = clarifying_question(Summary([{"predicate": "lights", "state": "off"}], unknown=["a song"]))
    assert P.guest_reply(r, need, part) == P.NO_MORE  # the robot noted the rest: that is all
    vague = {**need, "vague": {"text": "Surprise me.", "answer": "Plain water, please."}}
    assert P.guest_reply(r, vague, clarifying_question(Summary([]))) == "Plain water, please."


def test_first_picks_rounds_of_the_full_run():
    full = P.episodes(rounds=8, split="heldout")
    assert P.episodes(rounds=2, first=5, split="heldout") == full[5:7]
    bench = registry.get("pipeline-v1")
    assert bench.config(rounds=2, first=5) == bench.config(rounds=20)  # a slice resumes in the full run's file


def test_the_path_is_cut_into_legs():
    from meia.agent.host import split_legs

    legs = split_legs([(0, 0), (3.2, 0), (3.2, 1.0)], 1.5)
    starts = [(0.0, 0.0)] + [leg[-1] for leg in legs[:-1]]
    lengths = [round(sum(math.dist(a, b) for a, b in zip([s, *leg[:-1]], leg)), 2) for s, leg in zip(starts, legs)]
    assert lengths == [1.5, 1.5, 1.2] and legs[-1] == [(3.2, 0.0), (3.2, 1.0)]
    assert split_legs([(0, 0), (1.6, 0)], 1.5) == [[(1.5, 0.0), (1.6, 0.0)]]  # a stub joins the leg before


def meia(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "meia", *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("args,needle", [
    (("bench", "pipeline", "--rounds", "0"), "--rounds"),
    (("bench", "pipeline", "--rounds", "-2"), "--rounds"),
    (("bench", "pipeline", "--split", "test", "--rounds", "1"), "split"),
    (("bench", "pipeline", "--rounds", "1", "--opt", "first=-1"), "first"),
    (("demo", "--rounds", "0"), "--rounds"),
    (("demo", "--profiles", "/nonexistent/guests.json"), "guest profiles"),
    (("demo", "--split", "dev"), "--split"),
])
def test_bad_input_exits_2_with_one_line(args, needle, tmp_path):
    p = meia(*args, "--results" if args[0] == "bench" else "--out", str(tmp_path / "x"))
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in p.stderr


@pytest.mark.parametrize("content,needle", [("{not json", "not valid JSON"), ('{"version": 1}', "guest profiles")])
def test_a_malformed_profile_file_exits_2(content, needle, tmp_path):
    bad = tmp_path / "profiles.json"
    bad.write_text(content)
    p = meia("demo", "--profiles", str(bad), "--out", str(tmp_path / "out"))
    assert p.returncode == 2 and needle in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert not (tmp_path / "out").exists()  # nothing ran


def test_faults_are_injected_noticed_and_named(memory_dir, tmp_path):
    seed = cheap_seed()
    bench = registry.get("pipeline")
    with pytest.raises(BadInput, match="faults"):
        bench.build(rounds=1, seed=seed, faults="teleport=0.5")
    spec = "miss=0.6,block=0.6,slip=0.6,model_malformed=0.3"
    records, summary = bench.run(tmp_path / "faults.jsonl", rounds=1, seed=seed, memory_dir=str(memory_dir),
                                 faults=spec)
    row = summary["per_round"][0]
    assert "error" not in records[0], records[0].get("traceback")
    assert row["faults"] and summary["faults_fired"] == {k: sum(f["kind"] == k for f in row["faults"])
                                                         for k in {f["kind"] for f in row["faults"]}}
    if not row["success"]:  # every failure carries the faults the round met
        assert row["failures"] and all("[faults: " in f for f in row["failures"])
    assert "faults fired:" in bench.table(summary)


def test_a_table_taken_while_the_robot_leads_is_seen_and_the_group_led_on(memory_dir, tmp_path):
    """``taken``: another guest sits down at the chosen table during the walk; the robot looks on arrival,
    sees it and leads the group to another table (graded on where the group really sits)."""
    seed = cheap_seed()
    records, summary = registry.get("pipeline").run(tmp_path / "taken.jsonl", rounds=1, seed=seed,
                                                    memory_dir=str(memory_dir), faults="taken=1")
    rec = records[0]["result"]
    fired = [f for f in rec["faults"] if f["kind"] == "taken"]
    assert len(fired) == 1
    first = fired[0]["detail"].rsplit(" ", 1)[-1]
    assert any(n.startswith(f"seating: {first} was taken, led on to") for n in rec["notes"]), rec["notes"]
    assert rec["table"] != first and rec["seated_ok"], (rec["table"], rec["seated_ok"])


def test_the_robot_says_why_a_request_failed():
    ok = {"believed_success": True, "steps": [{"skill": "place", "ok": True, "attempt": 1}]}
    assert P.reply_after(ok).startswith("Done")
    failed = {"steps": [
        {"skill": "move_to", "args": {"target": "table_1"}, "ok": False, "reason": "blocked", "attempt": 1},
        {"skill": "move_to", "args": {"target": "table_1"}, "ok": True, "reason": "", "attempt": 2},
        {"skill": "place", "args": {"target": "table_1"}, "ok": False,
         "reason": "after letting go, bread_1 is not seen on table_1", "attempt": 2}]}
    said = P.reply_after(failed)
    assert said.startswith("I am sorry") and "place table 1" in said and "bread 1 is not seen on table 1" in said
    assert "blocked" not in said  # the reason of the last attempt, not of an earlier one
    assert "could not work out" in P.reply_after({"steps": [], "error": "the planner cannot carry out the requests"})
