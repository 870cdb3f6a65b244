"""Exploration builds MEM from the cameras alone; scored against the simulator's ground truth."""

import json
import subprocess
import sys

import numpy as np
import pytest

from meia.control.navigation import Navigator
from meia.perception.memory import MultimodalMemory


def test_every_table_and_station_is_found(explored):
    _, _, score = explored
    assert score["key_objects_found"] == score["key_objects_total"] == 24, score["key_objects_missing"]


def test_position_errors_within_bounds_and_better_than_single_pixel(explored):
    _, _, score = explored
    print("ours:", score["median_error_m"], score["p90_error_m"], "paper:", score["paper_estimator"])
    assert score["median_error_m"] <= 0.01 and score["p90_error_m"] <= 0.05
    assert score["median_error_m"] < score["paper_estimator"]["median_error_m"]
    assert score["p90_error_m"] < score["paper_estimator"]["p90_error_m"]


def test_coverage_and_occupancy_match_the_layout(explored):
    memory, report, score = explored
    assert score["coverage"] >= 0.99
    assert score["occupancy_iou"] >= 0.9
    assert report.viewpoints >= 5 and report.frames == len(memory.update_ms)
    assert report.path_m > 10


def test_memory_round_trips(explored, tmp_path):
    memory = explored[0]
    memory.save(tmp_path)
    for f in ("memory.json", "floor_plan.png", "floor_plan_labeled.png"):
        assert (tmp_path / f).stat().st_size > 0
    back = MultimodalMemory.load(tmp_path)
    assert [e.to_dict() for e in back.language.entries()] == [e.to_dict() for e in memory.language.entries()]
    assert back.object_table() == memory.object_table()
    assert np.array_equal(back.image.occupancy(), memory.image.occupancy())


def test_navigation_plans_on_its_own_map(fresh_world):
    """With an empty memory nothing is known to be free, so no path exists, though the room is open."""
    nav = Navigator(fresh_world.robot_io(), MultimodalMemory())
    res = nav.go_to(6.5, 4.6, 0.0)
    assert not res.ok and "unreachable" in res.reason
    assert fresh_world.robot.pose[:2] == pytest.approx((2.0, 1.0))
    assert fresh_world.move_robot(6.5, 4.6, 0.0).ok  # the simulator's own planner would get there


def test_explore_cli_writes_its_files(tmp_path):
    p = subprocess.run([sys.executable, "-m", "meia", "explore", "--out", str(tmp_path), "--max-viewpoints", "2", "--json"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for key in ("objects_found", "key_objects_found", "key_objects_total", "median_error_m", "p90_error_m", "coverage",
                "frames", "update_ms_median", "seconds"):
        assert key in d
    # three look-arounds of 8 frames, plus one look ahead after each bump on the way (counted since frames
    # are the memory's updates)
    assert 24 <= d["frames"] <= 24 + 6 and d["objects_found"] > 50
    for f in ("floor_plan.png", "floor_plan_labeled.png", "memory.json", "cloud.ply"):
        assert (tmp_path / f).exists()
    import open3d as o3d

    assert len(o3d.io.read_point_cloud(str(tmp_path / "cloud.ply")).points) > 10_000
    assert "exploring" not in p.stderr  # no progress bar under --json
    bad = subprocess.run([sys.executable, "-m", "meia", "explore", "--max-viewpoints", "-1"], capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_floor_plan_has_no_streaks(explored):
    """Free floor well away from any furniture shows the floor's colour: before the fix ~5.6% of it
    was painted in the colours of the chair legs in front of it (radial streaks), now ~0.2%."""
    from scipy import ndimage

    from meia.eval.memory_eval import true_grid
    from meia.perception.image_memory import FREE
    from meia.sim.world import CafeWorld

    eim = explored[0].image
    with CafeWorld(0) as w:
        truth = true_grid(w, eim)
    far = ~ndimage.binary_dilation(truth, np.ones((7, 7), bool)) & (eim.occupancy() == FREE)
    img = eim.floor_plan_image()[::-1].astype(int)
    floor_colour = np.median(img[far], axis=0)
    off = np.abs(img - floor_colour).sum(axis=-1) > 60
    assert far.sum() > 50_000
    assert (off & far).sum() / far.sum() < 0.01


def test_update_cost_does_not_grow_with_the_map(explored):
    parts = explored[0].update_parts_ms
    ms = explored[0].update_ms
    assert len(parts["image"]) == len(parts["language"]) == len(parts["devices"]) == len(ms)
    # the bound is 1.5 (bench_explore reports it); timing on a shared machine is noisy, so the
    # test leaves room and still fails if one update's cost grows with the map
    assert np.median(ms[190:210]) <= 2.0 * np.median(ms[10:30])


def test_progress_bar_only_on_a_terminal():
    import io

    from meia.control.explore import ExploreReport, explore_progress

    with explore_progress(5) as cb:  # pytest captures stdout: not a terminal
        assert cb is None
    with explore_progress(5, enabled=False) as cb:
        assert cb is None
    buf = io.StringIO()
    with explore_progress(5, enabled=True, stream=buf) as cb:
        cb(ExploreReport(viewpoints=2, frames=24))
    assert callable(cb)


def test_gym_memory_cache_is_built_once_and_reused(tmp_path, monkeypatch):
    import meia
    from meia.control.explore import Explorer
    from meia.eval import gym_env

    monkeypatch.setenv(gym_env.CACHE_ENV, str(tmp_path))
    assert gym_env.cache_dir() == tmp_path
    mem, path, hit = gym_env.cached_memory(0, max_viewpoints=0)
    assert not hit and path.parent == tmp_path and (path / "key.json").is_file()
    assert len(mem.language) > 50

    def no_exploring(*a, **k):
        raise AssertionError("explored although the memory was cached")

    monkeypatch.setattr(Explorer, "run", no_exploring)
    from meia.perception.memory import MultimodalMemory

    with monkeypatch.context() as m:  # a parent filling the cache for its workers neither explores nor loads
        m.setattr(MultimodalMemory, "load", classmethod(lambda cls, *a, **k: no_exploring()))
        assert gym_env.ensure_cached(0, max_viewpoints=0) == (path, True)
    back, path2, hit = gym_env.cached_memory(0, max_viewpoints=0)
    assert hit and path2 == path and back.object_table() == mem.object_table()
    env = gym_env.CafeEnv(world_seed=0, explore_viewpoints=0)  # loads, never explores
    obs, info = env.reset(seed=1)
    assert env.memory_path == path and obs["state"].shape == env.observation_space["state"].shape
    env.close()
    # the key follows the layout, the package version, the exploration bound and the code
    key = gym_env.memory_cache_key(0, 0)
    assert gym_env.memory_cache_key(1, 0) != key and gym_env.memory_cache_key(0, 40) != key
    monkeypatch.setattr(meia, "__version__", "99.0")
    assert gym_env.memory_cache_key(0, 0) != key
    assert gym_env.cache_path(0, 0)[0] != path
    monkeypatch.undo()
    # a corrupt entry is explored again and replaced
    monkeypatch.setenv(gym_env.CACHE_ENV, str(tmp_path))
    (path / "memory.json").write_text("{not json")
    again, path3, hit = gym_env.cached_memory(0, max_viewpoints=0)
    assert not hit and path3 == path and again.object_table() == mem.object_table()
