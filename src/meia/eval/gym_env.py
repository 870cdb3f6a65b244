"""The cafe as a Gymnasium environment: one action = one skill call.

Description:
    The robot stands at the door of the default cafe with a memory of the room, built by
    exploration once per layout seed and kept on disk (`cached_memory`): the first
    environment of a seed explores (~20-30 s), every later one loads it (about a second),
    and every reset copies it. A task is a random set
    of 1-3 goals (DESIGN section 4) with the anomalies and device states they need. An
    action is one skill call from a fixed list (``env.unwrapped.actions[k]``); it runs in
    the physics world.

Observation:
    ``{"rgb": head camera image (H, W, 3) uint8, "state": float32 vector}``: the state
    vector is what the robot perceives of itself and the devices (held item one-hot; lights,
    curtains, AC power and temperature as last read off its images, 0.5 when never seen;
    standing at its last ``move_to`` target) plus one flag per goal slot (met or not, the
    task's reward signal from the simulator, as an RL environment gives it).

Rewards:
    +1 for each goal newly met, -0.01 per step, -0.1 for a failed skill.

Success conditions:
    ``terminated`` when every goal is met; ``truncated`` after ``max_steps`` actions.
    ``info`` carries ``goals`` (each with ``met``), ``goals_met``, the last step's result.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from meia.control.skills import AT_DISTANCE
from meia.domain.state import FOOD, STATIONS

CACHE_ENV = "MEIA_CACHE_DIR"
"""Environment variable naming the folder of the explored-memory cache (default: the user cache dir)."""
MAX_GOALS = 3
HELD = (None, "coffee", "water", "milk", "bread", "towel", "mop")


def cache_dir() -> Path:
    """Where explored memories are cached: ``$MEIA_CACHE_DIR``, else the user cache dir (``~/.cache/meia``)."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    try:
        from platformdirs import user_cache_dir

        return Path(user_cache_dir("meia"))
    except ImportError:  # platformdirs is optional; the XDG convention otherwise
        return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "meia"


# the code whose change changes an explored memory: the simulator (what the cameras see), perception
# (what it makes of it) and the exploration loop with its planner (where it looks from)
_MEMORY_SOURCES = ("sim", "perception", "control/explore.py", "control/navigation.py", "common/gridpath.py")


def memory_cache_key(world_seed: int, max_viewpoints: int = 40) -> dict:
    """Everything an explored memory depends on: the layout seed, the package version, the memory
    formats, the exploration bound and a digest of the code that builds it (simulator, perception,
    exploration). Two equal keys give the same memory (exploration is deterministic)."""
    import meia
    from meia.perception import memory as mem_mod

    root = Path(meia.__file__).parent
    h = hashlib.sha256()
    for rel in _MEMORY_SOURCES:
        base = root / rel
        files = sorted(base.rglob("*.py")) if base.is_dir() else [base]
        for f in files:
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return {"world_seed": int(world_seed), "version": meia.__version__,
            "memory_format": [mem_mod.MEM_FORMAT, mem_mod.MEM_VERSION], "max_viewpoints": int(max_viewpoints),
            "code": h.hexdigest()[:16]}


def cache_path(world_seed: int = 0, max_viewpoints: int = 40, directory=None) -> tuple[Path, dict]:
    """The cache folder of one explored memory and its key (see `memory_cache_key`)."""
    key = memory_cache_key(world_seed, max_viewpoints)
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
    root = Path(directory) if directory is not None else cache_dir()
    return root / f"memory-seed{int(world_seed)}-{digest}", key


def store_memory(memory, path: Path, key: dict) -> Path:
    """Save `memory` as the cache entry `path` (written aside, then renamed: never half-written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=path.name + ".", dir=path.parent))
    try:
        memory.save(tmp)
        (tmp / "key.json").write_text(json.dumps(key, indent=1) + "\n")
        if path.exists():
            shutil.rmtree(path, ignore_errors=True)
        try:
            tmp.rename(path)
        except OSError:  # another process filled the entry first: theirs is as good
            pass
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return path


def _key_matches(path: Path, key: dict) -> bool:
    """Whether the cache entry at `path` was stored under `key` (an unreadable key file does not match)."""
    try:
        return json.loads((path / "key.json").read_text()) == key
    except (OSError, ValueError):
        return False


def cached_memory(world_seed: int = 0, max_viewpoints: int = 40, directory=None, progress=None):
    """The memory of the cafe of `world_seed` explored from the door: loaded from the cache, or
    explored now and saved there.

    Args:
        world_seed: the layout seed.
        max_viewpoints: the exploration bound (part of the key).
        directory: the cache folder; `cache_dir()` when ``None``.
        progress: passed to `Explorer.run` when exploring.

    Returns:
        ``(memory, path, hit)``: the `MultimodalMemory`, its folder, whether it came from the cache.
        An entry that cannot be read, or whose key differs, is explored again and replaced.
    """
    from meia.errors import BadInput
    from meia.perception.memory import MultimodalMemory

    path, key = cache_path(world_seed, max_viewpoints, directory)
    if _key_matches(path, key):
        try:
            return MultimodalMemory.load(path), path, True
        except (BadInput, OSError, ValueError):
            pass
    from meia.control.explore import Explorer
    from meia.sim.world import CafeWorld

    memory = MultimodalMemory()
    with CafeWorld(world_seed) as world:
        Explorer(world.robot_io(), memory, max_viewpoints=max_viewpoints).run(progress=progress)
    store_memory(memory, path, key)
    return memory, path, False


def ensure_cached(world_seed: int = 0, max_viewpoints: int = 40, directory=None, progress=None) -> tuple[Path, bool]:
    """Make sure the cache holds the explored memory of `world_seed`, without loading it when it does.

    For a parent process that fills the cache before its workers load it (``benchmarks/bench_skills.py``).
    Returns ``(path, hit)``; on a miss (no entry, another key) the cafe is explored and stored, as
    `cached_memory` does. An entry whose key matches counts as a hit unread; if its memory file turns out
    unreadable, `cached_memory` explores again when it is loaded."""
    path, key = cache_path(world_seed, max_viewpoints, directory)
    if _key_matches(path, key):
        return path, True
    _, path, hit = cached_memory(world_seed, max_viewpoints, directory, progress)
    return path, hit


def action_table(tables) -> list[dict]:
    """Every skill call an agent may choose, in a fixed order: generated from the skill registry."""
    from meia.control.registry import action_table as from_registry

    return from_registry(tables, STATIONS)


def sample_task(rng: np.random.Generator, tables) -> tuple[dict, list[dict]]:
    """A random (setup, goals) pair of 1-3 sub-tasks."""
    setup: dict = {"dirty_tables": [], "spills_near": [], "misplaced_chairs_at": []}
    goals = []
    kinds = ["served", "lights", "curtains", "ac", "table_clean", "floor_clean", "chairs_straight"]
    for kind in rng.choice(kinds, size=int(rng.integers(1, MAX_GOALS + 1)), replace=False):
        t = str(rng.choice(tables))
        if kind == "served":
            goals.append({"predicate": "served", "item": str(rng.choice(FOOD)), "target": t})
        elif kind == "lights":
            setup["lights"] = "on"
            goals.append({"predicate": "lights", "state": "off"})
        elif kind == "curtains":
            setup["curtains"] = "open"
            goals.append({"predicate": "curtains", "state": "closed"})
        elif kind == "ac":
            setup["ac"] = {"power": "on", "temperature": 26}
            goals.append({"predicate": "ac", "change": "cooler"})
        elif kind == "table_clean":
            setup["dirty_tables"].append(t)
            goals.append({"predicate": "table_clean", "target": t})
        elif kind == "floor_clean":
            setup["spills_near"].append(t)
            goals.append({"predicate": "floor_clean", "target": t})
        else:
            setup["misplaced_chairs_at"].append(t)
            goals.append({"predicate": "chairs_straight", "target": t})
    return setup, goals


class CafeEnv(gym.Env):
    """Gymnasium view of the cafe (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, world_seed: int = 0, memory=None, image_size=(80, 60), max_steps: int = 30, render_mode=None,
                 cache: bool = True, explore_viewpoints: int = 40):
        from meia.sim.world import CafeWorld

        self.world_seed = world_seed
        self.image_size = tuple(image_size)
        self.max_steps = max_steps
        self.render_mode = render_mode
        self.memory_path = None
        probe = CafeWorld(world_seed)
        self.tables = probe.table_names()
        if memory is None and cache:
            probe.close()
            memory, self.memory_path, _ = cached_memory(world_seed, explore_viewpoints)
        elif memory is None:
            from meia.control.explore import Explorer
            from meia.perception.memory import MultimodalMemory

            memory = MultimodalMemory()
            Explorer(probe.robot_io(), memory, max_viewpoints=explore_viewpoints).run()
            probe.close()
        else:
            probe.close()
        self._base_memory = memory
        self.actions = action_table(self.tables)
        w, h = self.image_size
        self.action_space = spaces.Discrete(len(self.actions))
        n_state = len(HELD) + 2 + 2 + 1 + MAX_GOALS
        self.observation_space = spaces.Dict({
            "rgb": spaces.Box(0, 255, (h, w, 3), dtype=np.uint8),
            "state": spaces.Box(0.0, 1.0, (n_state,), dtype=np.float32),
        })
        self.world = None
        self.executor = None

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        from meia.control.executor import Executor
        from meia.sim.world import CafeWorld

        if self.world is not None:
            self.world.close()
        self.world = CafeWorld(self.world_seed)
        options = options or {}
        if "goals" in options:
            self.setup, self.goals = dict(options.get("setup", {})), list(options["goals"])
        else:
            self.setup, self.goals = sample_task(self.np_random, self.tables)
        self.world.set_up(self.setup)
        self.memory = copy.deepcopy(self._base_memory)
        self.executor = Executor(self.world.robot_io(), self.memory)
        self.steps = 0
        self._met = self._goal_status()
        return self._obs(), self._info(None)

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        self.steps += 1
        call = self.actions[int(action)]
        res = self.executor.runner.run(call["skill"], dict(call["args"]))
        if res.ok and call["skill"] == "move_to":
            self.executor.place = call["args"]["target"]
        met = self._goal_status()
        reward = float(sum(m and not p for m, p in zip(met, self._met))) - 0.01 - (0.0 if res.ok else 0.1)
        self._met = met
        terminated = all(met)
        truncated = self.steps >= self.max_steps and not terminated
        return self._obs(), reward, terminated, truncated, self._info(res)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.world.robot.observe("head", 320, 240).rgb
        return None

    def close(self):
        if self.world is not None:
            self.world.close()
            self.world = None

    # ------------------------------------------------------------------ helpers
    def _goal_status(self) -> list[bool]:
        from meia.eval.scoring import check_goals

        return [bool(m) for m in check_goals(self.world, self.goals)]

    def _obs(self):
        w, h = self.image_size
        rgb = self.world.robot_io().observe("head", w, h).rgb
        held = self.executor.runner.held_item
        vec = np.zeros(self.observation_space["state"].shape, dtype=np.float32)
        vec[HELD.index(held) if held in HELD else 0] = 1.0
        k = len(HELD)
        d = self.memory.devices
        vec[k] = 0.5 if d.lights is None else float(d.lights == "on")
        vec[k + 1] = 0.5 if d.curtains is None else float(d.curtains == "closed")
        vec[k + 2] = 0.5 if d.ac is None else float(d.ac.power == "on")
        vec[k + 3] = 0.5 if d.ac is None or d.ac.temperature is None else (d.ac.temperature - 16) / 14.0
        dist = self.executor.runner.distance_to(self.executor.place)
        vec[k + 4] = float(dist is not None and dist <= AT_DISTANCE)  # standing at its last move_to target
        for i, m in enumerate(self._met[:MAX_GOALS]):
            vec[k + 5 + i] = float(m)
        return {"rgb": rgb, "state": vec}

    def _info(self, res) -> dict:
        return {"goals": [{**g, "met": m} for g, m in zip(self.goals, self._met)], "goals_met": int(sum(self._met)),
                "goals_total": len(self.goals), "setup": copy.deepcopy(self.setup),
                "last": None if res is None else res.to_dict()}
