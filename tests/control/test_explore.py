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
    assert score["median_error_m"] <= 0.10 and score["p90_error_m"] <= 0.30
    assert score["median_error_m"] < score["paper_estimator"]["median_error_m"]
    assert score["p90_error_m"] < score["paper_estimator"]["p90_error_m"]


def test_coverage_and_occupancy_match_the_layout(explored):
    memory, report, score = explored
    assert score["coverage"] >= 0.95
    assert score["occupancy_iou"] >= 0.8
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
    assert d["frames"] == 24 and d["objects_found"] > 50
    for f in ("floor_plan.png", "floor_plan_labeled.png", "memory.json"):
        assert (tmp_path / f).exists()
    bad = subprocess.run([sys.executable, "-m", "meia", "explore", "--max-viewpoints", "-1"], capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
