"""The recorded visibility of eqa-v1, spot-checked by rendering two scenes again."""

from __future__ import annotations

from meia.eqa.visibility import MIN_PIXELS, record_visibility, visibility_summary


def test_record_covers_every_added_object_and_all_are_visible(packaged):
    vis = packaged["visibility"]
    assert vis["min_pixels"] == MIN_PIXELS
    assert set(vis["scenes"]) == {s["id"] for s in packaged["scenes"]}
    for sc in packaged["scenes"]:
        assert set(vis["scenes"][sc["id"]]) == {o["name"] for o in sc["objects"]}
    s = visibility_summary(vis)
    assert s["objects"] == 700 and s["visible"] == 700 and s["max_settle_mm"] <= 10


def test_spot_check_two_scenes_render_as_recorded(packaged):
    ids = ["scene_000", "scene_041"]
    again = record_visibility(packaged, scene_ids=ids)
    for sid in ids:
        for name, rec in packaged["visibility"]["scenes"][sid].items():
            now = again["scenes"][sid][name]
            assert now["pose"] == rec["pose"] and now["pixels"] >= MIN_PIXELS, (sid, name, now, rec)
            assert abs(now["pixels"] - rec["pixels"]) <= max(3, 0.05 * rec["pixels"]), (sid, name, now, rec)
