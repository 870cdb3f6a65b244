"""``pipeline-v1``: the closed-loop cafe with guests (paper: "Full Pipeline Evaluation", ESR over 20 rounds).

A round (one episode; rounds are independent, so ``--workers`` runs them in parallel and a rerun resumes):

1. The world: the default cafe plus the pipeline scene (`meia.sim.scenario.pipeline_scene`: the things the
   guests ask about), explored ONCE per scene into MEM and cached on disk (`pipeline_memory`); every round
   starts from a fresh world and a copy of that memory. `apply_round` seats the other groups of the round.
2. The robot waits at a spot it chooses from MEM, near the door and facing it, after looking round the
   cafe (`meia.agent.host.Host.go_wait`). The group arrives (`meia.sim.guests.arrive`); the robot sees and
   counts it in its head camera (`GuestSightings`), greets it (``robot.say``: the chest display) and hears
   the group's wish about where to sit (the scenario's words, or none).
3. Seating guidance: `meia.agent.seating.choose_table` (MEM, what the robot has seen of the seated guests,
   the group size, the words) picks a table; the robot leads the way in legs and the world moves the group
   after it (`follow` each leg), then seats it (`seat`).
4. Dialogue: each guest need is said in the scenario's words (a vague one first in its vague wording); the
   robot summarises the conversation, asks once when it does not understand (`meia.agent.dialogue`: the
   guest answers from its profile, `guest_reply`), plans and executes (`InstructionAgent`).
5. Anomalies (`inject_anomaly`, after seating or after the needs): the robot looks round where it stands;
   a mess it sees in its own views becomes its own cleaning request; what it does not see a guest mentions
   (the anomaly's words from the scenario), and that goes through the dialogue like any request. Before the
   questions the robot looks round once more and deals with any mess MEM holds by the tables near the group's.
6. Questions about the space: `meia.agent.spatial.answer_question` from MEM and the guest's position as
   the robot sees it; the answer is said on the chest display. Then the group leaves.

Grading reads the world, only here, never what the robot understood:

* seated: every guest of the group sits at the chosen table, which was free when the group came, has
  enough seats and carries the wish's tag (`table_features`; `suitable_tables` with the occupancy at arrival);
* needs: every goal of every need, with ``{table}`` filled with the group's table (`meia.eval.scoring.grade`);
* questions (`grade_answer`): ``where``: the named object is of the asked category and the answer's position
  within `WHERE_TOL_M` (0.75 m) of a real object of it; ``free_window_table``: a table tagged window with
  nobody at it when asked (or "none" when there is none); ``how_far``: the stated distance within
  ``max(DIST_TOL_M, DIST_TOL_FRAC x true)`` (0.5 m, 20 %) of the guest's true distance to the named (right
  category) object; ``direction``: the word of `meia.agent.spatial.direction_words` computed from the
  guest's true position and heading to the true object, or the neighbouring word when the true bearing is
  within `DIRECTION_SLACK_DEG` (15 degrees) of a sector edge;
* anomalies: the world holds no trace of it (`anomaly_handled`).

A round succeeds when all four hold. Each failure is named (``seating: ...``, ``need coffee: ...``,
``question where_charger: ...``, ``anomaly spill: ...``). Per round: seconds, metres driven, model calls and
tokens. The ``split`` option picks the guests' train or held-out phrasings.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import time
import zlib
from pathlib import Path
from typing import Any

from meia.errors import BadInput

SPLITS = ("train", "heldout")
WHERE_TOL_M = 0.75
DIST_TOL_M, DIST_TOL_FRAC = 0.5, 0.2
DIRECTION_SLACK_DEG = 15.0
PAPER_ESR = 0.95
TIDY_M = 4.0
"""Before the questions the robot deals with the messes MEM holds by tables this close to the group's."""
NO_MORE = "No, that's all, thank you."
"""A guest's answer to a clarifying question that asks about a part of a clear request (the robot "noted the rest")."""

_MEMORY: dict = {}


# ------------------------------------------------------------------ options and episodes
def _int(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise BadInput(f"option {name} must be an integer >= {low}, got {value!r}")
    return value


def check_options(rounds=20, seed=0, split="train", model="builtin", base_url=None, world_seed=0, memory_dir=None,
                  profiles=None, faults="none", first=0) -> dict:
    """The options, checked (`BadInput` with one line)."""
    from meia.sim.faults import parse_faults

    parse_faults(faults)
    _int("rounds", rounds, 1)
    _int("first", first, 0)
    _int("seed", seed, 0)
    _int("world_seed", world_seed, 0)
    if split not in SPLITS:
        raise BadInput(f"bad split {split!r}: use train or heldout")
    if not isinstance(model, str) or not model.strip():
        raise BadInput(f"bad model {model!r}: use builtin or openai:<model>")
    return {"rounds": rounds, "seed": seed, "split": split, "model": model, "base_url": base_url,
            "world_seed": world_seed, "memory_dir": memory_dir, "profiles": profiles, "faults": faults, "first": first}


def episodes(rounds: int = 20, seed: int = 0, split: str = "train", model: str = "builtin", base_url=None,
             world_seed: int = 0, memory_dir=None, profiles=None, faults: str = "none", first: int = 0) -> list[dict]:
    """Rounds `first` .. `first + rounds - 1`, one episode each; round k depends only on (seed, k, split), so a
    larger `rounds` extends a run and ``first=9, rounds=1`` is round 9 of the full run, alone."""
    from meia.data.guests import load_profiles
    from meia.sim.scenario import make_round

    check_options(rounds, seed, split, model, base_url, world_seed, memory_dir, profiles, faults, first)
    prof = load_profiles(profiles)
    return [{"id": f"{split}-{k:03d}", "index": k, "spec": make_round(seed, k, split, prof)}
            for k in range(first, first + rounds)]


def episode(ep: dict, config: dict) -> dict:
    """The runner's entry: one round in a fresh world, graded (see the module docstring)."""
    from meia.models.faults import FaultyModel
    from meia.sim.faults import model_rates

    faults = config.get("faults") or "none"
    chat = make_chat(config.get("model", "builtin"), config.get("base_url"))
    fault_seed = zlib.crc32(f"{ep['id']}/{config.get('seed', 0)}".encode())
    rates, model_log = model_rates(faults), []
    if rates:  # spoiled replies (--faults); a server's 429s and time-outs are the backend's (meia.models.faults)
        chat = FaultyModel(chat, rates, fault_seed, model_log)
    scene, memory = pipeline_memory(int(config.get("seed", 0)), int(config.get("world_seed", 0)),
                                    config.get("memory_dir"))
    return run_round(ep["spec"], chat, memory, scene, world_seed=int(config.get("world_seed", 0)),
                     index=int(ep.get("index", 0)), profiles=config.get("profiles"),
                     faults=(faults, fault_seed, model_log))


def make_chat(model: str = "builtin", base_url: str | None = None):
    from meia.cli.run_cmd import build_model

    return build_model(model, base_url, "OPENAI_API_KEY", 60.0)


# ------------------------------------------------------------------ the explored memory, cached
def scene_key(scene: dict, world_seed: int) -> tuple[str, dict]:
    """(cache folder name, key) of the memory explored in `scene`: the scene's objects and what the
    code that explores depends on (`meia.eval.gym_env.memory_cache_key`)."""
    from meia.eval.gym_env import memory_cache_key

    digest = hashlib.sha256(json.dumps(scene, sort_keys=True, default=str).encode()).hexdigest()[:16]
    key = {**memory_cache_key(world_seed), "scene": digest}
    name = "pipeline-" + hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
    return name, key


def build_world(scene: dict, world_seed: int = 0):
    """A fresh `CafeWorld` holding the pipeline scene's objects."""
    from meia.sim.scenes import build_scene
    from meia.sim.world import CafeWorld

    world = CafeWorld(world_seed)
    try:
        build_scene(scene, world)
    except BaseException:
        world.close()
        raise
    return world


def pipeline_memory(seed: int = 0, world_seed: int = 0, memory_dir=None, progress=None):
    """``(scene, memory)``: the pipeline scene of `seed` and its explored MEM.

    `memory_dir`: a folder holding a saved memory of this scene (used as is), or to fill (an empty or
    new folder: explored now and saved there). Otherwise the memory is cached under ``$MEIA_CACHE_DIR``
    (default ``~/.cache/meia``), keyed by the scene and the exploring code; one process explores while
    another waits on the entry's lock. Kept in this process too (workers explore or load once)."""
    from meia.sim.scenario import pipeline_scene

    scene = pipeline_scene(seed)
    name, key = scene_key(scene, world_seed)
    if (name, memory_dir) in _MEMORY:
        return scene, _MEMORY[(name, memory_dir)]
    from meia.perception.memory import MultimodalMemory

    if memory_dir is not None and (Path(memory_dir) / "memory.json").is_file():
        memory = MultimodalMemory.load(memory_dir)
    else:
        from meia.eval.gym_env import cache_dir, store_memory

        path = Path(memory_dir) if memory_dir is not None else cache_dir() / name
        memory = _load_or_explore(path, key, scene, world_seed, progress, store_memory, MultimodalMemory)
    _MEMORY[(name, memory_dir)] = memory
    return scene, memory


def _load_or_explore(path: Path, key: dict, scene: dict, world_seed: int, progress, store, mem_cls):
    path.parent.mkdir(parents=True, exist_ok=True)
    lock = path.parent / (path.name + ".lock")
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            import fcntl

            fcntl.flock(fd, fcntl.LOCK_EX)  # another worker exploring the same scene: wait for its entry
        except ImportError:  # pragma: no cover - not POSIX
            pass
        if (path / "key.json").is_file():
            try:
                if json.loads((path / "key.json").read_text()) == key:
                    return mem_cls.load(path)
            except (BadInput, OSError, ValueError):
                pass
        from meia.eval.cases import explore_world

        with build_world(scene, world_seed) as world:
            memory, _ = explore_world(world, progress=progress)
        store(memory, path, key)
        return memory
    finally:
        os.close(fd)


# ------------------------------------------------------------------ the robot's path, as it drove
class TracedRobot:
    """The `RobotIO` with every base move recorded (``trajectory``: world (x, y) points); all else passes
    through. Evaluation only: it records what the robot did, it tells the robot nothing."""

    def __init__(self, robot):
        self._inner = robot
        x, y, _ = robot.pose
        self.trajectory: list[list[float]] = [[round(x, 3), round(y, 3)]]

    def __getattr__(self, name):
        return getattr(self._inner, name)

    def _mark(self, waypoints=()) -> None:
        x, y, _ = self._inner.pose
        for p in [*waypoints, (x, y)]:
            q = [round(float(p[0]), 3), round(float(p[1]), 3)]
            if math.dist(q, self.trajectory[-1]) >= 0.05:
                self.trajectory.append(q)

    def drive(self, waypoints, *args, **kwargs):
        res = self._inner.drive(waypoints, *args, **kwargs)
        self._mark(list(waypoints) if res.ok else [])
        return res

    def shift(self, *args, **kwargs):
        res = self._inner.shift(*args, **kwargs)
        self._mark()
        return res


# ------------------------------------------------------------------ one round
class Round:
    """One round's world and robot, run step by step (`run_round` runs them all)."""

    def __init__(self, spec: dict, chat, memory, scene: dict, world_seed: int = 0, out_dir=None, index: int = 0,
                 transcript=None, profiles=None):
        from meia.agent.host import Host
        from meia.agent.instruct import InstructionAgent
        from meia.models.transcript import Transcript

        self.spec, self.chat, self.index = spec, chat, index
        self.t0 = time.perf_counter()
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.world = build_world(scene, world_seed)
        self.robot = TracedRobot(self.world.robot_io())
        self.memory = copy.deepcopy(memory)
        self.transcript = transcript if transcript is not None else Transcript()
        self.calls_before = len(self.transcript)
        self.agent = InstructionAgent(chat, self.robot, self.memory, self.transcript)
        self.host = Host(self.robot, self.memory, navigator=None)
        self.dialogue: list[dict] = []
        self.plans: list[dict] = []
        self.frames: list[str] = []
        self.failures: list[str] = []
        self.notes: list[str] = []
        self.group = None
        self.table = None
        self.seen_messes = None
        self._profiles = profiles
        self._loaded = None

    def profiles(self):
        """The guest profiles (the packaged ones unless the run gave a file): how guests word things."""
        if self._loaded is None:
            from meia.data.guests import load_profiles

            self._loaded = load_profiles(self._profiles)
        return self._loaded

    # -- helpers
    def t(self) -> float:
        return round(time.perf_counter() - self.t0, 2)

    def say(self, text: str) -> None:
        self.robot.say(text)
        self.dialogue.append({"speaker": "robot", "text": text, "t": self.t()})

    def hear(self, speaker: str, text: str) -> None:
        self.dialogue.append({"speaker": speaker, "text": text, "t": self.t()})

    def frame(self, label: str) -> None:
        """Keep the head camera's current view as a PNG in the output folder (when there is one)."""
        if self.out_dir is None:
            return
        from PIL import Image

        self.out_dir.mkdir(parents=True, exist_ok=True)
        name = f"{self.spec['id']}_{len(self.frames):02d}_{label}.png"
        Image.fromarray(self.robot.observe("head").rgb).save(self.out_dir / name)
        self.frames.append(name)

    def close(self) -> None:
        self.world.close()

    def _plan_record(self, request: str, res: dict) -> None:
        steps = [{"skill": s.get("skill"), "args": s.get("args") or {}, "ok": bool(s.get("ok")),
                  "reason": s.get("reason") or ""} for s in res.get("steps") or []]
        self.plans.append({"request": request, "goals": res.get("goals") or [], "steps": steps,
                           "error": res.get("error")})


def run_round(spec: dict, chat, memory, scene: dict, *, world_seed: int = 0, out_dir=None, index: int = 0,
              transcript=None, profiles=None, faults=None) -> dict:
    """Run and grade one round (see the module docstring); returns its record (contract C of issue 12).

    `out_dir`: where the round's camera frames go (none kept when None); `transcript`: a `Transcript` to
    record the model calls in (the round's own when None); `profiles`: the guest-profile file the round's
    guests reword from when asked (the packaged one when None); `faults`: ``(spec, seed, model log)`` of
    `meia.sim.faults` to inject in the round's world (the model's are already wrapped round `chat`)."""
    from meia.models.base import ModelError
    from meia.sim.faults import install

    r = Round(spec, chat, memory, scene, world_seed, out_dir, index, transcript, profiles)
    world_faults = install(r.world, faults[0], faults[1]) if faults else None
    graded: dict[str, Any] = {}
    try:
        try:
            _play(r, graded)
        except ModelError as exc:  # the model could not be reached: the round fails, named
            r.failures.append(f"model: {type(exc).__name__}: {' '.join(str(exc).split())[:200]}")
        _grade_rest(r, graded)
        guests_xy = graded.get("guests_xy", [])
        fired = [*(world_faults.log if world_faults else []), *(faults[2] if faults else [])]
    finally:
        r.close()
    rec = _record(r, graded, guests_xy)
    rec["faults"] = fired
    if fired and not rec["success"]:  # each failure named with the faults the round met
        kinds = ", ".join(sorted({f["kind"] for f in fired}))
        rec["failures"] = [f"{x} [faults: {kinds}]" for x in rec["failures"]] or [f"[faults: {kinds}]"]
    return rec


def _play(r: Round, graded: dict) -> None:
    from meia.agent.dialogue import converse
    from meia.agent.roles import RoleError
    from meia.agent.seating import choose_table
    from meia.sim import guests as G
    from meia.sim.scenario import BACKGROUND_PROFILE, after_seating, apply_round, inject_anomaly

    spec, world, host = r.spec, r.world, r.host
    apply_round(world, spec)
    # 1. wait where the robot chooses, looking round the cafe
    wait = host.go_wait()
    if not wait.ok:
        r.notes.append(f"waiting spot: {wait.reason}")
    r.frame("waiting")
    graded["taken_at_arrival"] = {t: len(v) for t, v in G.occupied(world).items()}
    g = spec["group"]
    group = G.arrive(world, g["size"], g["profiles"], g.get("wish"))
    r.group = group
    seen = host.count_arrivals()
    r.frame("arrival")
    n = len(seen) or 1
    lead = group.guests[0]
    r.say(f"Good day and welcome! I see {'one guest' if n == 1 else f'{n} of you'}. "
          "Do you have a wish for where to sit?")
    wish_text = g.get("wish_text")
    r.hear(lead, wish_text or "No, anywhere is fine.")

    def pick(after: str = ""):
        try:
            return choose_table(host_model(r, "seating"), r.memory, host.sightings, n, wish_text, r.robot.pose,
                                exclude=seen)
        except RoleError as exc:
            r.failures.append(f"seating: no usable table choice{after} ({exc})")
            return None

    choice = pick()
    if choice is None:
        return
    r.table = choice.table
    if choice.table is None:
        r.failures.append(f"seating: the robot found no table ({choice.reason})")
        r.say("I am sorry, there is no free table for you right now.")
        return
    r.say(f"Please follow me, I will take you to {choice.table.replace('_', ' ')}.")
    for attempt in range(3):
        if attempt == 0 and world.faults is not None and world.faults.fires("taken"):
            # another guest sits down at the chosen table while the robot leads the group there
            G.seated_group(world, choice.table, 1, BACKGROUND_PROFILE)
            world.faults.note("taken", f"another guest sat down at {choice.table}", world.frames)
        led = host.lead(choice.table, on_leg=lambda trail: G.follow(world, group, trail))
        if not led.ok:
            r.notes.append(f"leading: {led.reason}")
        # on arrival the robot looks whether anyone sits there, and leads on if the table is taken
        host.look_at_guests(choice.table)
        if not host.sightings.table_occupancy(host.tables(), exclude=seen).get(choice.table):
            break
        again = pick(f" after {choice.table} was taken")
        if again is None:
            return
        if again.table is None or again.table == choice.table:
            break
        r.notes.append(f"seating: {choice.table} was taken, led on to {again.table}")
        choice = again
        r.table = choice.table
        r.say(f"I am sorry, this table is taken. Please follow me to {choice.table.replace('_', ' ')}.")
    try:
        G.seat(world, group, choice.table)
    except BadInput as exc:
        r.failures.append(f"seating: {exc}")
        return
    after_seating(world, spec, choice.table)  # the needs' own messes (a sticky top, a guest's spill)
    graded["seated_now"] = G.occupied(world).get(choice.table, [])
    graded["guests_xy"] = [[name, round(x, 3), round(y, 3)] for name, x, y in G.positions(world)]
    r.say("Here you are. Please have a seat; I will be right with you.")
    host.look_at_guests(choice.table)
    host.survey()
    r.seen_messes = host.messes_now()
    r.frame("seated")
    graded["anomalies"] = []
    for a in spec.get("anomalies") or []:
        if a.get("when") == "after_seating":
            _anomaly(r, a, graded, inject_anomaly)
    for need in spec.get("needs") or []:
        _need(r, need, converse)
        back_to_table(r)
    for a in spec.get("anomalies") or []:
        if a.get("when") != "after_seating":
            _anomaly(r, a, graded, inject_anomaly)
    tidy_up(r)
    graded["answers"] = []
    for q in spec.get("questions") or []:
        graded["answers"].append(_question(r, q))
    r.frame("done")
    r.say("Enjoy your time here! Just wave if you need anything.")


def host_model(r: Round, role: str):
    """The round's model, recorded in its transcript under `role`."""
    return r.transcript.wrap(r.chat, role=role)


def guest_reply(r: Round, need: dict, question: str) -> str:
    """What the guest answers the robot's clarifying question: a vague need's answer (its profile's); for a clear
    need, when the robot caught nothing ("... did not catch ..." / "... did not quite understand ..." without
    "noted the rest"), another phrasing of the same need in the round's split; otherwise that is all."""
    vague = need.get("vague")
    if vague:
        return vague["answer"]
    if "noted the rest" in question:
        return NO_MORE
    try:
        texts = r.profiles().need(need["need"]).phrasings.of(r.spec.get("split", "train"))
    except (BadInput, KeyError, AttributeError):
        return NO_MORE
    said = need["text"]
    others = texts[texts.index(said) + 1:] + texts[:texts.index(said)] if said in texts else list(texts)
    return next((t for t in others if t != said), NO_MORE)


def _need(r: Round, need: dict, converse) -> None:
    speaker = r.group.guests[min(int(need.get("guest", 0)), len(r.group.guests) - 1)]
    vague = need.get("vague")
    text = vague["text"] if vague else need["text"]

    def say(q):
        r.say(q)

    def listen(q):
        answer = guest_reply(r, need, q)
        r.hear(speaker, answer)
        return answer

    r.hear(speaker, text)
    res = converse(r.agent, speaker, text, r.table, listen=listen, say=say)
    r._plan_record(text, res)
    if res.get("error"):
        r.notes.append(f"need {need.get('need')}: {res['error']}")
    r.say(reply_after(res))


def reply_after(res: dict) -> str:
    """What the robot says when it comes back from a request (from what it did and saw, not the truth)."""
    if res.get("believed_success"):
        return "Done. Is there anything else?"
    steps = res.get("steps") or []
    last = [s for s in steps if s.get("attempt") == steps[-1].get("attempt")] if steps else []
    if last and all(s.get("ok") for s in last):  # every step ran, but looking again it did not see it done
        return "I have done it, although I could not see the result from where I stood."
    failed = next((s for s in reversed(last) if not s.get("ok")), None)
    if failed is None:  # nothing ran: no plan came of it
        return "I am sorry, I could not work out how to do that."
    args = " ".join(str(v) for v in (failed.get("args") or {}).values())
    what = " ".join(w for w in (str(failed.get("skill", "")), args) if w).replace("_", " ")
    why = str(failed.get("reason") or "it did not work").replace("_", " ")
    return f"I am sorry, I could not manage that: {what} failed ({why})."


MENTIONS = {"spill": "Oh dear, someone spilled a drink on the floor next to us.",
            "garbage": "There is some rubbish lying on the floor by our table.",
            "chair": "One of the chairs at our table got knocked out of place."}
"""What a guest says about an anomaly the robot did not notice itself, when the scenario gives no words for it
(`inject_anomaly`'s ``text``); the guest's table is where they see it."""


def back_to_table(r: Round) -> None:
    """After a request the robot goes back to the group's table (where it hears the next one)."""
    if r.table is None:
        return
    res = r.host.nav.move_to(r.table, look=r.host.look)
    if not res.ok:
        r.notes.append(f"back to {r.table}: {res.reason}")


def tidy_up(r: Round) -> None:
    """Before the questions the robot looks round the group's table once more; any spill, garbage or dirt
    MEM holds by a table within `TIDY_M` of it (seen now or on its errands) it deals with itself."""
    if r.table is None:
        return
    r.host.survey()
    here = r.host.where(r.table)
    tables = r.host.tables()
    goals = []
    for field, predicate in (("dirty_tables", "table_clean"), ("spills", "floor_clean")):
        for t in sorted(r.host.messes_now().get(field, ())):
            if here is not None and t in tables and math.dist(tables[t], here) <= TIDY_M:
                goals.append({"predicate": predicate, "target": t})
    if not goals:
        return
    what = "; ".join(f"{g['predicate']} {g['target']}" for g in goals)
    r.say("Let me just tidy up around here.")
    res = r.agent.handle(f"the robot saw: {what}", r.table, goals=goals)
    r._plan_record(f"(seen by the robot) {what}", res)
    back_to_table(r)


def _anomaly(r: Round, a: dict, graded: dict, inject) -> None:
    """Make the anomaly happen, let the robot notice it in its own views (or a guest mention it), deal with it."""
    info = inject(r.world, a, r.table) or {}
    graded["anomalies"].append({"spec": a, "info": info})
    before = r.seen_messes if r.seen_messes is not None else r.host.messes_now()
    r.host.survey()
    goals = r.host.noticed_goals(before)
    r.frame(f"anomaly_{a.get('kind')}")
    if goals:
        what = "; ".join(f"{g['predicate']} {g['target']}" for g in goals)
        r.say("Oh, I see something is not right here. I will take care of it right away.")
        res = r.agent.handle(f"the robot saw: {what}", r.table, goals=goals)
        r._plan_record(f"(seen by the robot) {what}", res)
        if res.get("error"):
            r.notes.append(f"anomaly {a.get('kind')}: {res['error']}")
    else:
        words = info.get("text") or MENTIONS.get(a.get("kind"))
        r.notes.append(f"anomaly {a.get('kind')}: not seen by the robot; a guest mentions it")
        speaker = r.group.guests[0]
        from meia.agent.dialogue import converse

        r.hear(speaker, words)

        def listen(q):
            r.hear(speaker, NO_MORE)
            return NO_MORE

        res = converse(r.agent, speaker, words, r.table, listen=listen, say=r.say)
        r._plan_record(words, res)
    back_to_table(r)
    r.seen_messes = r.host.messes_now()


def _question(r: Round, q: dict) -> dict:
    from meia.agent.roles import RoleError
    from meia.agent.spatial import answer_question

    speaker = r.group.guests[min(int(q.get("guest", 0)), len(r.group.guests) - 1)]
    r.hear(speaker, q["text"])
    xy, yaw = r.host.guest_pose(speaker, r.table)
    if xy is None:  # never seen: the robot answers for where it seated the group
        xy = r.host.where(r.table) if r.table else tuple(r.robot.pose[:2])
    try:
        ans = answer_question(host_model(r, "spatial"), r.memory, q["text"], xy, r.host.sightings, guest_yaw=yaw)
    except RoleError as exc:
        r.say("I am sorry, I cannot answer that.")
        return {"question": q, "answer": None, "error": str(exc)}
    r.say(ans.text)
    return {"question": q, "answer": ans.to_dict(), "asker": speaker, "error": None}


# ------------------------------------------------------------------ grading (reads the world)
def _grade_rest(r: Round, graded: dict) -> None:
    from meia.eval.scoring import grade
    from meia.sim import guests as G

    world, spec = r.world, r.spec
    group = r.group
    size = int(spec["group"]["size"])
    wish = spec["group"].get("wish")
    graded["seated_ok"] = False
    if group is not None and r.table is not None and "seated_now" in graded:
        ok_tables = G.suitable_tables(world, size, wish, taken=graded["taken_at_arrival"])
        all_in = set(group.guests) <= set(graded["seated_now"])
        graded["seated_ok"] = bool(all_in and r.table in ok_tables)
        if not all_in:
            r.failures.append(f"seating: not every guest sits at {r.table}")
        elif r.table not in ok_tables:
            feats = sorted(G.table_features(world).get(r.table, ()))
            why = []
            if graded["taken_at_arrival"].get(r.table):
                why.append("it was occupied")
            if world.tables[r.table].seats < size:
                why.append(f"{world.tables[r.table].seats} seats for {size}")
            if wish and wish not in feats:
                why.append(f"not {wish} (tags: {', '.join(feats) or 'none'})")
            r.failures.append(f"seating: {r.table} does not suit the group ({'; '.join(why) or 'unsuitable'})")
    elif group is not None and r.table is None and not any(f.startswith("seating") for f in r.failures):
        r.failures.append("seating: the group was never seated")
    table = r.table or "table_1"
    needs = spec.get("needs") or []
    met = 0
    for need in needs:
        goals = json.loads(json.dumps(need.get("goals") or []).replace("{table}", table))
        checked = grade(world, goals) if r.table is not None else [{**g, "met": False} for g in goals]
        if checked and all(g["met"] for g in checked):
            met += 1
        else:
            unmet = [g for g in checked if not g["met"]]
            r.failures.append(f"need {need.get('need')}: not met: " + "; ".join(_goal_text(g) for g in unmet))
    graded["needs_met"], graded["needs_total"] = met, len(needs)
    answers = graded.get("answers") or []
    asked = spec.get("questions") or []
    correct = 0
    for k, q in enumerate(asked):
        entry = answers[k] if k < len(answers) else None
        ok, why = grade_answer(world, q, entry, r.table)
        if entry is not None:
            entry["correct"], entry["why"] = ok, why
        correct += ok
        if not ok:
            r.failures.append(f"question {q.get('id')}: {why}")
    graded["questions_correct"], graded["questions_total"] = correct, len(asked)
    anomalies = spec.get("anomalies") or []
    handled = 0
    injected = graded.get("anomalies") or []
    for k, a in enumerate(anomalies):
        info = injected[k]["info"] if k < len(injected) else None
        ok, why = anomaly_handled(world, a, info, r.table)
        handled += ok
        if not ok:
            r.failures.append(f"anomaly {a.get('kind')}: {why}")
    graded["anomalies_handled"], graded["anomalies_total"] = handled, len(anomalies)
    if group is not None:
        G.leave(world, group)


def _goal_text(g: dict) -> str:
    return g["predicate"] + "(" + ", ".join(str(v) for k, v in g.items() if k not in ("predicate", "met")) + ")"


def _of_category(world, name: str, category: str) -> bool:
    from meia.sim.scenes import name_prefix

    obj = world.objects.get(name)
    return obj is not None and (obj.category == category or name_prefix(name) == category or name == category)


def _true_things(world, category: str) -> list[tuple[str, tuple[float, float]]]:
    out = []
    for name, o in world.objects.items():
        if _of_category(world, name, category):
            p = world.center_of(name)
            out.append((name, (float(p[0]), float(p[1]))))
    return out


def grade_answer(world, q: dict, entry: dict | None, table: str | None) -> tuple[bool, str]:
    """Was the answer to question `q` right, by the world's truth? (ok, why); see the module docstring."""
    from meia.agent.spatial import direction_words
    from meia.sim import guests as G

    if entry is None:
        return False, "not asked (the round ended before)"
    ans = entry.get("answer")
    if ans is None:
        return False, f"no answer ({entry.get('error')})"
    kind, category, target = q.get("kind"), q.get("target"), ans.get("target")
    if kind == "free_window_table":
        feats = G.table_features(world)
        taken = G.occupied(world)
        free_window = [t for t in world.tables if "window" in feats[t] and not taken[t]]
        if target is None:
            return (not free_window), ("said there is none" + (f" but {', '.join(free_window)} is free" if free_window else ""))
        if target not in world.tables:
            return False, f"named {target}, not a table"
        if "window" not in feats[target]:
            return False, f"named {target}, not by the window"
        if taken[target]:
            return False, f"named {target}, where guests sit"
        return True, f"{target}: free, by the window"
    if not category:
        return False, f"question of kind {kind} names no target category"
    things = _true_things(world, category)
    if target is None:
        return (not things), ("said there is none" + (f" but the cafe has {things[0][0]}" if things else ""))
    if not _of_category(world, target, category):
        return False, f"named {target}, not a {category}"
    pos = ans.get("position")
    if pos is None:
        return False, f"named {target} without a position"
    near = min(math.dist(pos, p) for _, p in things)
    if near > WHERE_TOL_M:
        return False, f"{target} placed {near:.2f} m from any real {category}"
    asker = entry.get("asker")
    if kind == "where" or asker is None or asker not in world.objects:
        return True, f"{target}, {near:.2f} m from the real one"
    gp = world.position(asker)
    gx, gy = float(gp[0]), float(gp[1])
    tp = dict(things)[target] if target in dict(things) else pos
    if kind == "how_far":
        true_d = math.hypot(tp[0] - gx, tp[1] - gy)
        said = ans.get("distance_m")
        tol = max(DIST_TOL_M, DIST_TOL_FRAC * true_d)
        if said is None or abs(float(said) - true_d) > tol:
            return False, f"said {said} m, the true distance is {true_d:.2f} m (tolerance {tol:.2f} m)"
        return True, f"said {said} m, true {true_d:.2f} m"
    if kind == "direction":
        said = ans.get("direction")
        if isinstance(said, str) and said.startswith("towards"):  # compass-free: said of no heading
            ok_words = _direction_words_ok((gx, gy), tp, lambda g, t: direction_words(g, t, None, _true_marks(world)))
        else:  # relative to the way the guest truly faces
            yaw = world.yaw(asker)
            ok_words = _direction_words_ok((gx, gy), tp, lambda g, t: direction_words(g, t, yaw))
        if said not in ok_words:
            return False, f"said {said!r}, the truth is {' or '.join(repr(w) for w in ok_words)}"
        return True, f"said {said!r}"
    return False, f"unknown question kind {kind!r}"


def _direction_words_ok(guest_xy, target_xy, words) -> list[str]:
    """The true direction word, plus its neighbour when the bearing lies near a sector edge (the target
    turned `DIRECTION_SLACK_DEG` about the guest either way)."""
    out = [words(guest_xy, target_xy)]
    gx, gy = guest_xy
    dx, dy = target_xy[0] - gx, target_xy[1] - gy
    for d in (-DIRECTION_SLACK_DEG, DIRECTION_SLACK_DEG):
        c, s_ = math.cos(math.radians(d)), math.sin(math.radians(d))
        w = words(guest_xy, (gx + c * dx - s_ * dy, gy + s_ * dx + c * dy))
        if w not in out:
            out.append(w)
    return out


def _true_marks(world) -> dict:
    """The door, the bar and the windows as they truly are (centre and extent), for `direction_words`."""
    from types import SimpleNamespace

    out = {"door": [], "bar": [], "window": []}
    for name, o in world.objects.items():
        stem = "window" if name.startswith("window_") else name
        if stem in out and o.category == "structure":
            lo, hi = world.aabb(name)
            out[stem].append(SimpleNamespace(position=((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2),
                                             size=(hi[0] - lo[0], hi[1] - lo[1])))
    return out


def anomaly_handled(world, a: dict, info: dict | None, table: str | None) -> tuple[bool, str]:
    """Is the anomaly gone from the world? By its goal (``info["goal"]``, or the kind's: floor_clean for a
    spill or garbage, table_clean for dirt, chairs_straight for a chair), checked by `grade`."""
    from meia.eval.scoring import grade

    if info is None:
        return False, "never happened (the round ended before)"
    goal = info.get("goal")
    if goal is None:
        target = info.get("table") or table
        pred = {"spill": "floor_clean", "garbage": "floor_clean", "dirt": "table_clean",
                "chair": "chairs_straight"}.get(a.get("kind"))
        if pred is None or target is None:
            return False, f"cannot grade anomaly {a!r}"
        goal = {"predicate": pred, "target": target}
    checked = grade(world, [goal])
    return (checked[0]["met"], _goal_text(checked[0]) + (" met" if checked[0]["met"] else " not met"))


def _record(r: Round, graded: dict, guests_xy) -> dict:
    entries = r.transcript.entries[r.calls_before:]
    success = (graded.get("seated_ok", False) and graded.get("needs_met", 0) == graded.get("needs_total", 0)
               and graded.get("questions_correct", 0) == graded.get("questions_total", 0)
               and graded.get("anomalies_handled", 0) == graded.get("anomalies_total", 0) and not r.failures)
    return {
        "round": r.index + 1, "id": r.spec.get("id"), "split": r.spec.get("split"), "success": bool(success),
        "group": list(r.group.guests) if r.group is not None else [],
        "size": r.spec["group"]["size"], "wish": r.spec["group"].get("wish"), "table": r.table,
        "seated_ok": bool(graded.get("seated_ok", False)),
        "needs_met": graded.get("needs_met", 0), "needs_total": graded.get("needs_total", 0),
        "questions_correct": graded.get("questions_correct", 0), "questions_total": graded.get("questions_total", 0),
        "anomalies_handled": graded.get("anomalies_handled", 0), "anomalies_total": graded.get("anomalies_total", 0),
        "failures": list(r.failures), "notes": list(r.notes),
        "seconds": round(time.perf_counter() - r.t0, 1), "path_m": round(r.robot.path_length_m, 2),
        "model": r.chat.name, "model_calls": len(entries),
        "tokens": sum(int((e.get("usage") or {}).get("total_tokens", 0)) for e in entries),
        "dialogue": r.dialogue, "plans": r.plans, "answers": graded.get("answers") or [],
        "trajectory": r.robot.trajectory, "guests_xy": guests_xy, "frames": r.frames,
    }


# ------------------------------------------------------------------ summary and table
PER_ROUND_KEYS = ("round", "success", "group", "table", "needs_met", "needs_total", "questions_correct",
                  "anomalies_handled", "failures", "questions_total", "anomalies_total", "seconds", "path_m",
                  "model_calls", "tokens", "faults")


def summary(records) -> dict:
    """The issue's layout: {"benchmark", "model", "rounds", "esr", "per_round": [...]} (+ split, totals)."""
    per_round, model, split = [], None, None
    for k, rec in enumerate(records):
        res = rec.get("result")
        if res is None:  # the episode raised: a failed round, its error named
            per_round.append({"round": k + 1, "success": False, "group": [], "table": None, "needs_met": 0,
                              "needs_total": 0, "questions_correct": 0, "anomalies_handled": 0,
                              "failures": [f"error: {rec.get('error')}"], "questions_total": 0,
                              "anomalies_total": 0, "seconds": rec.get("seconds"),
                              "path_m": 0.0, "model_calls": 0, "tokens": 0})
            continue
        model = model or res.get("model")
        split = split or res.get("split")
        per_round.append({key: res.get(key) for key in PER_ROUND_KEYS})
    n = len(per_round)
    esr = round(sum(bool(p["success"]) for p in per_round) / n, 4) if n else 0.0
    secs = [p["seconds"] for p in per_round if isinstance(p.get("seconds"), (int, float))]
    fired: dict[str, int] = {}
    for p in per_round:
        for f in p.get("faults") or []:
            fired[f["kind"]] = fired.get(f["kind"], 0) + 1
    return {"benchmark": "pipeline-v1", "model": model, "rounds": n, "esr": esr, "split": split, "faults_fired": fired,
            "paper_esr": PAPER_ESR, "median_seconds": sorted(secs)[len(secs) // 2] if secs else None,
            "per_round": per_round}


def table(s: dict) -> str:
    lines = [f"model: {s.get('model')}; split: {s.get('split')}",
             "| round | success | group | table | needs | questions | anomalies | s | m | calls | tokens | failures |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in s["per_round"]:
        lines.append(f"| {p['round']} | {'yes' if p['success'] else 'no'} | {len(p.get('group') or [])} | {p.get('table')} | "
                     f"{p.get('needs_met')}/{p.get('needs_total')} | {p.get('questions_correct')}/{p.get('questions_total')} | "
                     f"{p.get('anomalies_handled')}/{p.get('anomalies_total')} | {p.get('seconds')} | {p.get('path_m')} | "
                     f"{p.get('model_calls')} | "
                     f"{p.get('tokens')} | {'; '.join(p.get('failures') or []) or '-'} |")
    lines.append(f"ESR {s['esr']:.2f} over {s['rounds']} rounds (paper, GPT-4/GPT-4V: {PAPER_ESR:.2f})")
    if s.get("faults_fired"):
        lines.append("faults fired: " + ", ".join(f"{k} {n}" for k, n in sorted(s["faults_fired"].items())))
    return "\n".join(lines)


__all__ = ["SPLITS", "TracedRobot", "anomaly_handled", "episode", "episodes", "grade_answer", "pipeline_memory",
           "run_round", "summary", "table"]
