"""The visibility record of a dataset: can the robot see each added object from somewhere it can stand?

For every scene the default cafe gets the scene's objects (`meia.sim.scenes.build_scene`), each object is let
fall for a second of physics (`settle_drift`: does it rest where it was put?) and looked for with the robot's
head camera from reachable poses round it (`object_views`: the base on a free floor cell connected to the door,
facing the object, the neck pitched to aim at it; segmentation pixels of that object counted). This reads the
simulator's truth (where the object is, where the floor is free): it is a check of the data, the way the paper
inspected its dataset by hand, never something the answering agent gets.

One world serves all scenes (objects are added and removed again), so the record costs about a second a scene.
"""

from __future__ import annotations

from meia.errors import BadInput

MIN_PIXELS = 20
"""An object counts as visible when at least this many head-camera pixels (320 x 240) show it."""


def record_visibility(data: dict, min_pixels: int = MIN_PIXELS, progress=None, scene_ids=None) -> dict:
    """The ``visibility`` section for `data`'s scenes (or only `scene_ids`).

    Returns ``{"min_pixels", "camera", "scenes": {scene_id: {name: {"pixels", "pose", "neck_pitch",
    "settle_mm"}}}}``. `progress(done, total)` is called after each scene.
    """
    from meia.sim.scenes import StandingFloor, WORLD_SEED, build_scene, clear_scene, object_views, settle_drift  # noqa: PLC0415
    from meia.sim.world import CafeWorld  # noqa: PLC0415

    scenes = [s for s in data["scenes"] if scene_ids is None or s["id"] in scene_ids]
    if scene_ids is not None and len(scenes) != len(set(scene_ids)):
        missing = sorted(set(scene_ids) - {s["id"] for s in scenes})
        raise BadInput(f"no scene {', '.join(missing)} in the dataset")
    out = {}
    with CafeWorld(WORLD_SEED) as world:
        floor = StandingFloor(world)
        for k, sc in enumerate(scenes):
            build_scene(sc, world=world)
            try:
                names = [o["name"] for o in world.scene["objects"]]
                drift = settle_drift(world, names)
                views = object_views(world, names, floor, min_pixels=min_pixels)
            finally:
                clear_scene(world)
            out[sc["id"]] = {n: {"pixels": views[n]["pixels"], "pose": views[n]["pose"],
                                 "neck_pitch": views[n]["neck_pitch"], "settle_mm": round(drift[n] * 1000, 1)}
                             for n in names}
            if progress is not None:
                progress(k + 1, len(scenes))
    return {"min_pixels": min_pixels, "camera": "head 320x240", "scenes": out}


def visibility_summary(vis: dict) -> dict:
    """Objects recorded, how many are visible, the fewest pixels, the largest settle drift."""
    recs = [r for sc in vis["scenes"].values() for r in sc.values()]
    px = [r["pixels"] for r in recs]
    return {"objects": len(recs), "visible": sum(p >= vis["min_pixels"] for p in px),
            "min_pixels_seen": min(px) if px else None,
            "median_pixels": sorted(px)[len(px) // 2] if px else None,
            "max_settle_mm": max((r["settle_mm"] for r in recs), default=None)}
