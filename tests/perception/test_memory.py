"""MultimodalMemory (MEM = ELM + EIM): joint updates, timing, the saved directory, bad files."""

import json

import numpy as np
import pytest

from meia.errors import BadInput
from meia.perception.memory import MEMORY_FILE, MultimodalMemory

from meia.perception.synthetic import box, render, views_around

CUBE = box(7, (5.0, 4.0, 0.4), (0.6, 0.6, 0.8))
TABLE = box(11, (7.0, 6.0, 0.375), (1.2, 0.8, 0.75), rgb=(120, 80, 40))
LABELS = {7: ("box_7", "box"), 11: ("table_1", "table")}


def _look(mem, xy, yaw, frame):
    head = render([CUBE, TABLE], xy, yaw, frame=frame)
    chest = render([CUBE, TABLE], xy, yaw, pitch=0.9, height=1.0, camera="chest", segmentation=False, frame=frame + 1)
    return mem.update([head, chest], LABELS)


def test_update_feeds_both_memories_and_records_time():
    mem = MultimodalMemory()
    assert _look(mem, (3.0, 4.5), 0.2, 0) == [7, 11]
    assert mem.image.frames == 2  # both cameras feed the image memory
    assert len(mem.update_ms) == 2 and all(t > 0 for t in mem.update_ms)
    assert mem.median_update_ms() == pytest.approx(float(np.median(mem.update_ms)))
    assert mem.find("table_1").category == "table"
    assert "box_7" in mem.object_table()
    mem.update(render([CUBE], (3.0, 4.0), 0.0))  # no labeler: only the image memory
    assert mem.image.frames == 3 and len(mem.language) == 2
    mem.clear()
    assert len(mem.language) == 0 and mem.image.frames == 0 and mem.update_ms == []


def test_saved_directory_round_trips_exactly(tmp_path):
    mem = MultimodalMemory()
    for k, obs in enumerate(views_around([CUBE, TABLE], (6.0, 5.0), 3.0, [0.0, 1.5, 3.0])):
        mem.update(obs, LABELS)
    mem.save(tmp_path / "a")
    for name in ("memory.json", "floor_plan.png", "floor_plan_labeled.png", "image_memory.npz"):
        assert (tmp_path / "a" / name).is_file()
    data = json.loads((tmp_path / "a" / MEMORY_FILE).read_text())
    assert data["format"] == "meia-memory" and data["version"] == 1
    assert {o["name"] for o in data["language"]["objects"]} == {"box_7", "table_1"}
    assert data["image"]["shape"] == list(mem.image.shape)
    back = MultimodalMemory.load(tmp_path / "a")
    assert back.to_dict() == mem.to_dict()
    back.save(tmp_path / "b")
    assert (tmp_path / "b" / MEMORY_FILE).read_text() == (tmp_path / "a" / MEMORY_FILE).read_text()
    # the loaded memory resumes: another view updates both parts exactly like the original
    obs = render([CUBE, TABLE], (6.0, 2.0), np.pi / 2, frame=9)
    mem.update(obs, LABELS)
    back.update(obs, LABELS)
    assert back.language.to_dict() == mem.language.to_dict()
    assert np.array_equal(back.image.occupancy(), mem.image.occupancy())


def test_missing_or_corrupt_memory_raises_one_line_bad_input(tmp_path):
    with pytest.raises(BadInput, match="not found") as exc:
        MultimodalMemory.load(tmp_path / "nowhere")
    assert "memory.json" in str(exc.value) and "\n" not in str(exc.value)
    d = tmp_path / "m"
    d.mkdir()
    (d / MEMORY_FILE).write_text('{"format": "meia-memory", "version": 1, "language": ')
    with pytest.raises(BadInput, match="memory.json") as exc:
        MultimodalMemory.load(d)
    assert "\n" not in str(exc.value)
    (d / MEMORY_FILE).write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(BadInput, match="memory.json"):
        MultimodalMemory.load(d)
    (d / MEMORY_FILE).write_text(json.dumps({"format": "meia-memory", "version": 1, "language": {}}))
    with pytest.raises(BadInput, match="memory.json"):
        MultimodalMemory.load(d)
    mem = MultimodalMemory()
    mem.update(render([CUBE], (3.0, 4.0), 0.0), LABELS)
    mem.save(d)
    (d / "image_memory.npz").write_bytes(b"\x00garbage")
    with pytest.raises(BadInput, match="image_memory.npz"):
        MultimodalMemory.load(d)
    (d / "image_memory.npz").unlink()
    (d / "language_surface.npz").write_bytes(b"PK\x03\x04broken")
    with pytest.raises(BadInput, match="language_surface.npz"):
        MultimodalMemory.load(d)


def test_bad_observations_are_rejected_and_leave_memory_unchanged():
    mem = MultimodalMemory()
    obs = render([CUBE], (3.0, 4.0), 0.0)
    obs.robot_T = np.array([np.nan, 4.0, 0.0])
    with pytest.raises(BadInput, match="robot_T"):
        mem.update(obs, LABELS)
    with pytest.raises(BadInput, match="Observation"):
        mem.update(["not an observation"], LABELS)
    assert len(mem.language) == 0 and mem.image.frames == 0
