"""Environmental Language Memory: estimators, convergence over views, bad input, JSON files."""

import json

import numpy as np
import pytest

from meia.errors import BadInput
from meia.perception.language_memory import EnvironmentalLanguageMemory
from meia.perception.transforms import camera_position
from meia.sim.types import NO_OBJECT

from meia.perception.synthetic import box, render, views_around

CAB = box(3, (6.0, 5.0, 0.9), (0.5, 0.5, 1.8), rgb=(90, 60, 30))  # taller than the camera: top never seen
CUBE = box(7, (5.0, 4.0, 0.4), (0.6, 0.6, 0.8))
LABELS = {3: ("cabinet_1", "cabinet"), 7: ("box_7", "box")}


def _xy_error(pos, b):
    return float(np.linalg.norm(np.asarray(pos)[:2] - b.center[:2]))


def test_one_view_creates_an_entry_with_both_estimates():
    elm = EnvironmentalLanguageMemory()
    obs = render([CUBE], (3.0, 4.0), 0.0, frame=12)
    assert elm.update(obs, LABELS) == [7]
    e = elm.find("box_7")
    assert e is not None and e.id == 7 and e.category == "box"
    assert e.observations == 1 and e.last_seen == 12
    assert e.position == e.position_surface
    assert np.linalg.norm(np.asarray(e.position_surface) - CUBE.center) < 0.05
    # the paper's estimate lands on the surface facing the camera: nearer the camera than the centre
    cam = camera_position(obs)
    assert np.linalg.norm(np.asarray(e.position_paper) - cam) < np.linalg.norm(CUBE.center - cam) - 0.2
    assert np.asarray(e.position_paper)[0] == pytest.approx(CUBE.lo[0], abs=0.02)
    paper = EnvironmentalLanguageMemory(estimator="paper")
    paper.update(obs, LABELS)
    assert paper.get(7).position == paper.get(7).position_paper


def test_surface_estimate_converges_as_more_sides_are_seen():
    elm = EnvironmentalLanguageMemory()
    errors = []
    for obs in views_around([CAB], CAB.center, 2.5, [0.0, np.pi / 2, np.pi, 3 * np.pi / 2]):
        elm.update(obs, LABELS)
        errors.append(_xy_error(elm.get(3).position_surface, CAB))
    assert errors[0] > 0.15  # one face only: biased toward the camera by half the depth
    assert all(b <= a + 1e-3 for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 0.02
    e = elm.get(3)
    assert e.observations == 4 and e.last_seen == 3
    np.testing.assert_allclose(e.size[:2], (0.5, 0.5), atol=0.04)


def test_labeler_decides_what_is_remembered_and_small_objects_are_skipped():
    far_small = box(9, (9.0, 4.0, 0.05), (0.04, 0.04, 0.1))
    obs = render([CUBE, CAB, far_small], (3.0, 4.5), -0.1)
    assert set(np.unique(obs.segmentation)) >= {3, 7, 9}
    elm = EnvironmentalLanguageMemory(min_pixels=20)
    labels = {7: ("box_7", "box"), 9: ("pea_9", "pea")}
    assert elm.update(obs, lambda oid: labels.get(oid)) == [7]
    assert len(elm) == 1 and "box_7" in elm and elm.find("cabinet_1") is None
    assert [e.name for e in elm.by_category("box")] == ["box_7"]


def test_empty_segmentation_and_missing_segmentation_change_nothing():
    obs = render([CUBE], (3.0, 4.0), 0.0)
    obs.segmentation = np.full_like(obs.segmentation, NO_OBJECT)
    elm = EnvironmentalLanguageMemory()
    assert elm.update(obs, LABELS) == [] and len(elm) == 0
    obs.segmentation = None
    assert elm.update(obs, LABELS) == [] and len(elm) == 0
    assert elm.object_table().splitlines() == ["id  name  category  x  y  z"]


def test_depth_holes_never_put_nan_into_memory():
    obs = render([CUBE, CAB], (3.0, 4.5), 0.0)
    rng = np.random.default_rng(0)
    d = obs.depth.copy()
    d[rng.random(d.shape) < 0.3] = 0.0
    d[rng.random(d.shape) < 0.1] = np.nan
    d[rng.random(d.shape) < 0.1] = np.inf
    cj, ci = np.argwhere(obs.segmentation == 7).mean(axis=0).round().astype(int)
    d[cj - 6:cj + 7, ci - 6:ci + 7] = 0.0  # a hole right at the centre pixel
    obs.depth = d
    elm = EnvironmentalLanguageMemory()
    assert elm.update(obs, LABELS) == [3, 7]
    for e in elm:
        assert np.isfinite(e.position_paper + e.position_surface + e.size).all()
    assert np.linalg.norm(np.asarray(elm.get(7).position_surface) - CUBE.center) < 0.08
    obs.depth = np.where(obs.segmentation == 7, 0.0, obs.depth).astype(np.float32)  # cube has no depth
    before = elm.get(7)
    assert 7 not in elm.update(obs, LABELS)
    assert elm.get(7) == before


def test_object_table_lists_every_object():
    elm = EnvironmentalLanguageMemory()
    elm.update(render([CUBE, CAB], (3.0, 4.5), 0.0), LABELS)
    lines = elm.object_table().splitlines()
    assert lines[0].split() == ["id", "name", "category", "x", "y", "z"]
    assert [ln.split()[1] for ln in lines[1:]] == ["cabinet_1", "box_7"]
    x, y, z = (float(v) for v in lines[2].split()[3:])
    assert (x, y, z) == pytest.approx(elm.get(7).position, abs=0.006)


def test_json_round_trip_is_exact(tmp_path):
    elm = EnvironmentalLanguageMemory(zeta=15.0)
    for obs in views_around([CAB, CUBE], CAB.center, 3.0, [0.0, 2.0]):
        elm.update(obs, LABELS)
    p = elm.save(tmp_path / "elm.json")
    back = EnvironmentalLanguageMemory.load(p)
    assert back.to_dict() == elm.to_dict()
    assert back.entries() == elm.entries() and back.zeta == 15.0
    back.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text() == p.read_text()


def test_missing_and_corrupt_files_raise_bad_input(tmp_path):
    with pytest.raises(BadInput, match="not found"):
        EnvironmentalLanguageMemory.load(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    with pytest.raises(BadInput, match="bad.json"):
        EnvironmentalLanguageMemory.load(bad)
    elm = EnvironmentalLanguageMemory()
    elm.update(render([CUBE], (3.0, 4.0), 0.0), LABELS)
    d = elm.to_dict()
    d["objects"][0]["position"] = [1.0, "x", 2.0]
    bad.write_text(json.dumps(d))
    with pytest.raises(BadInput, match="bad.json"):
        EnvironmentalLanguageMemory.load(bad)
    with pytest.raises(BadInput, match="estimator"):
        EnvironmentalLanguageMemory(estimator="magic")


def test_a_moved_object_restarts_its_estimate():
    elm = EnvironmentalLanguageMemory()
    for obs in views_around([CUBE], CUBE.center, 2.5, [0.0, 1.0]):
        elm.update(obs, LABELS)
    assert elm.get(7).observations == 2
    moved = box(7, (5.0, 6.0, 0.4), (0.6, 0.6, 0.8))
    elm.update(render([moved], (3.0, 6.0), 0.0, frame=5), LABELS)
    e = elm.get(7)
    assert e.observations == 1 and e.last_seen == 5
    assert _xy_error(e.position_surface, moved) < 0.05
    assert _xy_error(e.position_paper, moved) < 0.35
    sticky = EnvironmentalLanguageMemory(moved_threshold=None)
    sticky.update(render([CUBE], (3.0, 4.0), 0.0), LABELS)
    sticky.update(render([moved], (3.0, 6.0), 0.0), LABELS)
    assert sticky.get(7).observations == 2 and _xy_error(sticky.get(7).position_surface, moved) > 0.5
