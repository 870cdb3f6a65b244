"""The paper's sub-task evaluation (Table "Sub-task Evaluation"), registry id ``subtasks-v1``.

Two sub-tasks, `trials` trials each (the paper: 50), interleaved (``vqa-0000``, ``spatial-0000``, ``vqa-0001``,
...) so a larger ``--trials`` extends a results file.

VQA (the AC panel). A trial draws a panel state with `panel_state` (room lights on and off in turn, the unit on
three times in four, a set temperature 16..30, a mode; the robot within reach of the panel facing it, every fifth
trial exactly where ``move_to ac_panel`` stands after exploring; the same draws as
``benchmarks/bench_ac_panel.py``) and a wish among ``cooler``, ``warmer``, ``on``, ``off``. The robot's head camera
image (`panel_view`: the head pitched until the display and the four buttons are in view, as the
``control_ac`` skill looks) goes to the AC-panel role (`meia.agent.ac_panel.ACPanelGuide`: the built-in reader of the display's pixels,
or a VLM through ``--model``). Success: the presses it chose equal those the wish needs from the true state
(`meia.agent.ac_panel.decide` on the simulator's AC state, read here for scoring only).

Spatial (seating). A trial seats other guests at 1-6 random tables (each 1..seats guests, bodies of
`meia.sim.guests`), then a group of 1-6 arrives at the door with a random wish (none, window, quiet, bar, worded
by one of the train phrasings of ``guest_profiles.json``); trials are drawn until at least one table suits the group
(`meia.sim.guests.suitable_tables`). The robot, standing at its start by the door with the explored memory
(the exploration cache, `meia.eval.gym_env.cached_memory`), looks around with its head camera
(`meia.agent.seating.look_around` into `GuestSightings`), chooses with `choose_table` and, when the chosen table
was not in a clear view, walks over to look (`look_at_table`) and chooses again (at most `MAX_LOOKS` times).
Success: the table it would lead the group to is free, has enough seats and has the wished tag in the truth
(`suitable_tables`).
"""

from __future__ import annotations

import copy
import math
import random
import statistics
import time
from typing import Mapping, Sequence

from meia.errors import BadInput

PANEL = (19.985, 6.4)
"""Where the AC panel hangs (world x, y) in the default cafe: the trial set-up stands the robot near it."""
SKILL_POSE = (19.625, 6.075, 0.518)
"""Where ``move_to ac_panel`` leaves the robot after exploring the default cafe."""
WISHES = (None, "window", "quiet", "bar")
MAX_LOOKS = 3
GREET_M = 3.0
"""The group the robot greets: the guests it sees standing within this distance of it."""
PAPER = (("miniGPT4", 44, 8), ("CogVLM", 52, 38), ("CogAgent", 46, 32), ("GPT4-V", 98, 94))
"""The paper's Table "Sub-task Evaluation": VQA and spatial success rates (%), 50 trials each."""

_CACHE: dict = {}


# ------------------------------------------------------------------ trial set-up (shared with bench_ac_panel)
def panel_pose(rng: random.Random) -> tuple[float, float, float]:
    """A standing pose 0.35-0.85 m from the panel, facing it within +-0.2 rad, clear of the wall."""
    while True:
        d, bearing = rng.uniform(0.35, 0.85), rng.uniform(-0.9, 0.9)
        x, y = PANEL[0] - d * math.cos(bearing), PANEL[1] - d * math.sin(bearing)
        if x <= 20.0 - 0.32:
            return x, y, math.atan2(PANEL[1] - y, PANEL[0] - x) + rng.uniform(-0.2, 0.2)


def panel_state(rng: random.Random, k: int) -> dict:
    """Trial `k`'s lights, AC state and robot pose: ``{"lights", "power", "temperature", "mode", "pose"}``."""
    from meia.common.ac_display import AC_MODES

    lights = "on" if k % 2 == 0 else "off"
    power = "on" if rng.random() < 0.75 else "off"
    temperature, mode = rng.randint(16, 30), rng.choice(AC_MODES)
    pose = SKILL_POSE if k % 5 == 0 else panel_pose(rng)
    return {"lights": lights, "power": power, "temperature": temperature, "mode": mode, "pose": list(pose)}


def set_panel(world, state: Mapping) -> None:
    """Put the world in a `panel_state` (lights, AC) and the robot at its pose, head aimed at the display."""
    world.devices.set_lights(state["lights"])
    world.devices.set_ac(power=state["power"], temperature=state["temperature"], mode=state["mode"])
    look_at_panel(world, tuple(state["pose"]))


def look_at_panel(world, pose) -> None:
    """Stand the robot at `pose` and turn its head to the display (the trial's set-up, as an operator would)."""
    world.robot.set_base_pose(*pose)
    world.robot.set_joint_positions({"neck_yaw": 0.0, "neck_pitch": 0.0})
    target = world.center_of("ac_display")
    for _ in range(2):
        eye, _ = world.robot.camera_pose_world("head")
        yaw = math.atan2(target[1] - eye[1], target[0] - eye[0]) - pose[2]
        pitch = math.atan2(eye[2] - target[2], math.hypot(target[0] - eye[0], target[1] - eye[1]))
        world.robot.set_joint_positions({"neck_yaw": (yaw + math.pi) % (2 * math.pi) - math.pi, "neck_pitch": pitch})


PANEL_PITCHES = (0.0, 0.15, 0.3, -0.1, 0.45)
"""Neck pitch offsets (down is positive) tried from the set-up's aim at the display (`panel_view`)."""


def panel_view(robot):
    """The robot's own picture of the panel: from where the head points, pitch it down in steps until the
    display and all four buttons are in the image (the semantic sensor says which); else the view with the
    display and the most buttons. Returns ``(observation, {name: segmentation id})``."""
    from meia.common.ac_display import AC_BUTTON_NAMES
    from meia.control.perceive import labels_in_view

    start = robot.joint_positions()
    best, best_n = None, -1
    for dp in PANEL_PITCHES:
        robot.set_joints({"neck_pitch": start["neck_pitch"] + dp, "neck_yaw": start["neck_yaw"]})
        obs = robot.observe("head")
        ids = labels_in_view(robot, obs)
        n = sum(b in ids for b in AC_BUTTON_NAMES) if "ac_display" in ids else -1
        if n == len(AC_BUTTON_NAMES):
            return obs, ids
        if n > best_n:
            best, best_n = (obs, ids), n
    return best


def _check_int(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise BadInput(f"bad --{name} {value!r}: must be an integer >= {low}")
    return value


def _profiles():
    from meia.data.guests import load_profiles

    return load_profiles()


def spatial_spec(rng: random.Random, seats: Mapping[str, int], features: Mapping[str, set], profiles) -> dict:
    """One seating trial: other guests at random tables, a group size and a wish (worded by a train phrasing of
    `profiles`, a guest profile that has that wish) that some free table meets."""
    tables = list(seats)
    while True:
        busy = rng.sample(tables, rng.randint(1, 6))
        occupied = {t: rng.randint(1, seats[t]) for t in sorted(busy, key=lambda t: int(t.split("_")[1]))}
        size = rng.randint(1, 6)
        wish = rng.choice(WISHES)
        ok = [t for t in tables if t not in occupied and seats[t] >= size and (wish is None or wish in features[t])]
        if ok:
            text = None if wish is None else rng.choice(profiles.wishes[wish].of("train"))
            who = [p.id for p in profiles.profiles if wish is None or wish in p.wishes]
            return {"occupied": occupied, "size": size, "wish": wish, "wish_text": text, "suitable": ok,
                    "profile": rng.choice(who)}


def episodes(trials: int = 50, seed: int = 0, model: str = "builtin", base_url: str | None = None,
             world_seed: int = 0, memory_dir: str | None = None) -> list[dict]:
    """`trials` VQA and `trials` spatial episodes, interleaved; trial i depends only on (seed, i)."""
    from meia.domain import AC_CHANGES
    from meia.sim import guests as G
    from meia.sim.world import CafeWorld

    trials, seed, world_seed = _check_int("trials", trials, 1), _check_int("seed", seed, 0), _check_int("world_seed", world_seed, 0)
    if not isinstance(model, str) or not model.strip():
        raise BadInput("--model must be a model string such as builtin or openai:<model>")
    if base_url and model.strip().lower().startswith("builtin"):
        raise BadInput("--base-url is for openai:<model> backends; the builtin reasoner runs offline")
    built = _model({"model": model, "base_url": base_url})  # a missing key or bad model string: refused now
    getattr(built, "close", lambda: None)()
    if ("layout", world_seed) not in _CACHE:
        with CafeWorld(world_seed) as world:
            _CACHE[("layout", world_seed)] = ({t: spec.seats for t, spec in world.tables.items()},
                                              G.table_features(world))
    seats, features = _CACHE[("layout", world_seed)]
    profiles = _profiles()
    out = []
    for i in range(trials):
        rng = random.Random(f"subtasks-v1:vqa:{seed}:{i}")
        state = panel_state(rng, i)
        out.append({"id": f"vqa-{i:04d}", "task": "vqa", "panel": state, "wish": rng.choice(list(AC_CHANGES))})
        rng = random.Random(f"subtasks-v1:spatial:{seed}:{i}")
        out.append({"id": f"spatial-{i:04d}", "task": "spatial", **spatial_spec(rng, seats, features, profiles)})
    return out


# ------------------------------------------------------------------ running one trial
def _model(config: Mapping):
    from meia.eval.planning import model_from_config

    return model_from_config(dict(config))


def episode(ep: dict, config: dict) -> dict:
    """Run one trial (``ep["task"]`` is ``vqa`` or ``spatial``); returns its JSON-able record."""
    if ep.get("task") == "vqa":
        return vqa_trial(ep, config)
    if ep.get("task") == "spatial":
        return spatial_trial(ep, config)
    raise BadInput(f"subtasks episode {ep.get('id')!r} has no task vqa or spatial")


def _panel_world(world_seed: int):
    from meia.sim.world import CafeWorld

    key = ("panel", world_seed)
    if key not in _CACHE:
        _CACHE[key] = CafeWorld(world_seed)
    return _CACHE[key]


def vqa_trial(ep: dict, config: dict) -> dict:
    from meia.agent.ac_panel import ACPanelGuide, decide

    started = time.perf_counter()
    model = _model(config)
    world = _panel_world(int(config.get("world_seed", 0)))
    set_panel(world, ep["panel"])
    robot = world.robot_io()
    obs, labels = panel_view(robot)
    buttons = {n: i for n, i in labels.items() if n.startswith("ac_button_")}
    guide = ACPanelGuide(None if model.name == "builtin" else model)
    error = None
    if "ac_display" not in labels:
        press, error = [], "the display is not in the head camera's view"
    else:
        press = guide(ep["wish"], obs, buttons, labels["ac_display"], labels.get("ac_panel"))
        error = guide.decisions[-1].get("error")
    ac = world.devices.ac  # the truth, for scoring only
    expected, _ = decide(ep["wish"], {"power": ac.power, "temperature": ac.temperature})
    record = guide.decisions[-1] if guide.decisions else {}
    return {"task": "vqa", "success": list(press) == list(expected), "wish": ep["wish"], "press": list(press),
            "expected": list(expected), "truth": {"power": ac.power, "temperature": ac.temperature, "mode": ac.mode,
                                                  "lights": ep["panel"]["lights"]},
            "reading": record.get("reading"), "error": error, "model": model.name,
            "seconds": round(time.perf_counter() - started, 3)}


def _memory(world_seed: int, memory_dir):
    key = ("memory", world_seed, memory_dir)
    if key not in _CACHE:
        if memory_dir:
            from meia.perception.memory import MultimodalMemory

            _CACHE[key] = MultimodalMemory.load(memory_dir)
        else:
            from meia.eval.gym_env import cached_memory

            _CACHE[key] = cached_memory(world_seed)[0]
    return copy.deepcopy(_CACHE[key])


def spatial_trial(ep: dict, config: dict) -> dict:
    from meia.agent.seating import choose_table, look_at_table, look_around, mem_tables
    from meia.control.navigation import Navigator
    from meia.perception.guests import GuestSightings
    from meia.sim import guests as G
    from meia.sim.world import CafeWorld

    started = time.perf_counter()
    model = _model(config)
    world_seed = int(config.get("world_seed", 0))
    memory = _memory(world_seed, config.get("memory_dir"))
    with CafeWorld(world_seed) as world:
        for table, n in ep["occupied"].items():
            G.seat(world, G.arrive(world, n, ep["profile"]), table)
        G.arrive(world, ep["size"], ep["profile"], wish=ep["wish"])
        robot = world.robot_io()
        tables = {n: (t["x"], t["y"]) for n, t in mem_tables(memory).items()}
        sightings = GuestSightings(tables)
        views = look_around(robot, sightings)
        rx, ry, _ = robot.pose  # the group it greets: the people it sees standing by it (not the simulator's list)
        greeted = [g.name for g in sightings.guests.values() if not g.seated and math.hypot(g.x - rx, g.y - ry) < GREET_M]
        looks, choices = 0, []
        nav = None
        while True:
            choice = choose_table(model, memory, sightings, ep["size"], ep["wish_text"], robot.pose, exclude=greeted)
            choices.append(choice.to_dict())
            if not choice.look or choice.table is None or looks >= MAX_LOOKS:
                break
            nav = nav or Navigator(robot, memory)
            look_at_table(robot, memory, sightings, choice.table, nav)
            looks += 1
        truth = {t: len(v) for t, v in G.occupied(world).items() if v}  # for scoring only
        suitable = G.suitable_tables(world, ep["size"], ep["wish"])
        path_m = robot.path_length_m
    occ = sightings.table_occupancy(tables, exclude=greeted)
    seen = {t: n for t, n in occ.items() if n}
    seen_free = sorted((t for t, n in occ.items() if n == 0), key=lambda t: int(t.split("_")[1]))
    success = choice.table in suitable
    return {"task": "spatial", "success": success, "table": choice.table, "size": ep["size"], "wish": ep["wish"],
            "wish_text": ep["wish_text"], "wish_read": choice.wish, "suitable": suitable, "occupied_truth": truth,
            "occupied_seen": seen, "seen_free": seen_free, "looks": looks, "views": views, "path_m": round(path_m, 2),
            "reason": choice.reason, "thoughts": choice.thoughts, "choices": choices, "model": model.name,
            "seconds": round(time.perf_counter() - started, 3)}


# ------------------------------------------------------------------ summary and table
def _failure(rec: dict) -> str:
    rid, res = rec["id"], rec.get("result")
    if res is None:
        return f"{rid}: error {rec.get('error', 'no result')}"
    if res["task"] == "vqa":
        t = res["truth"]
        state = f"panel {t['power']}" + (f" {t['temperature']} {t['mode']}" if t["power"] == "on" else "")
        return (f"{rid}: wish {res['wish']}, {state}, lights {t['lights']}: pressed {res['press']} expected "
                f"{res['expected']}" + (f" ({res['error']})" if res.get("error") else ""))
    wish = f"wish {res['wish']} ({res['wish_text']!r}, read as {res['wish_read']})" if res["wish"] else "no wish"
    return (f"{rid}: group of {res['size']}, {wish}: chose {res['table']}; suitable {', '.join(res['suitable'])}; "
            f"taken {sorted(res['occupied_truth'])}, seen taken {sorted(res['occupied_seen'])}")


def summary(records: Sequence[dict]) -> dict:
    """``{"benchmark", "model", "vqa": {"success_rate", "n", "failures"}, "spatial": {...}}`` (the issue's layout)."""
    out: dict = {"benchmark": "subtasks-v1", "model": None}
    for task in ("vqa", "spatial"):
        rows = [r for r in records if str(r.get("id", "")).startswith(task + "-")]
        done = [r for r in rows if r.get("result") is not None]
        ok = sum(bool(r["result"]["success"]) for r in done)
        out[task] = {"success_rate": round(ok / len(rows), 4) if rows else 0.0, "n": len(rows),
                     "failures": [_failure(r) for r in rows if r.get("result") is None or not r["result"]["success"]]}
        if done and out["model"] is None:
            out["model"] = done[0]["result"]["model"]
    return out


def seconds_per_trial(records: Sequence[dict]) -> dict:
    """Median seconds per trial of each sub-task (the trial's own clock, memory loading excluded)."""
    out = {}
    for task in ("vqa", "spatial"):
        secs = [r["result"]["seconds"] for r in records if r.get("result") and r["result"]["task"] == task]
        out[task] = round(statistics.median(secs), 3) if secs else None
    return out


def table(s: Mapping) -> str:
    """The paper's table with our row below it."""
    def pct(v):
        return f"{100 * v:.0f}%"

    lines = [f"model: {s.get('model')}", "| model | visual question answering | spatial understanding and reasoning |",
             "|---|---:|---:|"]
    lines += [f"| {name} (paper) | {v}% | {sp}% |" for name, v, sp in PAPER]
    lines.append(f"| MEIA, {s.get('model')} (ours) | {pct(s['vqa']['success_rate'])} (n={s['vqa']['n']}) | "
                 f"{pct(s['spatial']['success_rate'])} (n={s['spatial']['n']}) |")
    for task in ("vqa", "spatial"):
        for f in s[task]["failures"][:20]:
            lines.append(f"failed {f}")
    return "\n".join(lines)


__all__ = ["MAX_LOOKS", "PANEL", "PAPER", "SKILL_POSE", "episode", "episodes", "look_at_panel", "panel_pose",
           "panel_state", "seconds_per_trial", "set_panel", "spatial_spec", "spatial_trial", "summary", "table",
           "vqa_trial"]
