"""Floor-plane helpers of the image memory: which floor cells a view sees, and drawing.

Point samples of the floor thin out with distance (at 8 m one pixel row spans ~15 cm of
floor), so projecting points alone leaves the far floor speckled with unseen cells.
`visible_floor_cells` goes the other way: it projects each cell's floor point into the
image and calls the cell seen when the pixel there shows that cell's floor (the pixel's hit point
is at floor height and on the cell, within one pixel's footprint) - exact occlusion, no gaps.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterable

import numpy as np

UNSEEN_COLOR = (48, 48, 48)
"""Floor-plan colour of cells no point has been seen in."""
MARKER_COLOR = (255, 40, 40)
TEXT_COLOR = (255, 255, 0)
TEXT_SHADOW = (0, 0, 0)


def visible_floor_cells(depth, rgb, cam_to_world, K, origin, resolution, window, floor_z, max_depth, skip=None):
    """Cells whose floor point is visible in one RGB-D view.

    Args:
        depth: ``(H, W)`` depth image (0 / NaN / inf are holes).
        rgb: ``(H, W, 3)`` colour image.
        cam_to_world: 4x4 camera -> world transform of the view.
        K: `CameraIntrinsics` of the image.
        origin: world ``(x, y)`` of the grid's corner (cell ``(0, 0)``'s lower-left).
        resolution: metres per cell.
        window: ``(row0, row1, col0, col1)`` inclusive cell range to test (bounds the cost).
        floor_z: ``(low, high)``: a pixel whose world point has ``low <= z < high`` shows floor.
        max_depth: pixels with larger depth are ignored.
        skip: optional bool grid (the map's shape); cells set in it are not tested (the caller
            knows them already: a seen floor stays seen).

    Returns:
        ``(rows, cols, z, colours)``: the seen cells, the world height of the floor seen
        there and its colour (uint8 ``(N, 3)``).
    """
    from meia.perception import kernels  # noqa: PLC0415

    r0, r1, c0, c1 = (int(v) for v in window)
    grid = np.zeros(0, dtype=bool) if skip is None else np.ascontiguousarray(skip).reshape(-1)
    ncols = 0 if skip is None else skip.shape[1]
    rows, cols, world = kernels.floor_window(r0, r1, c0, c1, grid, ncols, float(origin[0]), float(origin[1]),
                                             float(resolution))
    M = np.asarray(cam_to_world, dtype=float)
    Rt = M[:3, :3].T
    pc = (world - M[:3, 3]) @ Rt.T  # the camera frame in NumPy; each cell's test compiled
    # the pixel must show the floor *of this cell*: its hit point lies within the cell or within
    # one pixel's floor footprint of it (which grows as depth^2 / (f * camera height)). Without
    # this, every cell behind the foot of a chair leg (a pixel at floor height) counted as seen
    # floor, in the leg's colour: the radial streaks behind every chair and table.
    return kernels.floor_seen(np.ascontiguousarray(pc), rows, cols, np.asarray(depth), np.asarray(rgb), M,
                              float(K.fx), float(K.fy), float(K.cx), float(K.cy), int(K.width), int(K.height),
                              float(max_depth), float(origin[0]), float(origin[1]), float(resolution),
                              float(floor_z[0]), float(floor_z[1]))


def _fields(obj) -> tuple[int, str, tuple[float, float, float]]:
    """``(id, name, position)`` from an `ObjectEntry`-like object or a mapping."""
    if isinstance(obj, dict):
        return int(obj["id"]), str(obj["name"]), tuple(obj["position"])
    return int(obj.id), str(obj.name), tuple(obj.position)


def draw_labels(
    image: np.ndarray,
    objects: Iterable,
    to_pixel: Callable[[np.ndarray], np.ndarray],
    scale: int,
    path,
) -> Path:
    """Scale ``image`` up, mark every object and write ``"id name"`` beside it; save PNG.

    Args:
        image: ``(H, W, 3)`` uint8 floor plan, one pixel a cell.
        objects: items with ``id``, ``name`` and world ``position`` (attributes or keys).
        to_pixel: world ``(N, 2)`` x, y -> ``(N, 2)`` pixel ``(u, v)`` of the scaled image.
        scale: pixels per cell edge in the output.
        path: PNG file to write.
    """
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(np.ascontiguousarray(image))
    scale = max(1, int(scale))
    if scale > 1:
        img = img.resize((img.width * scale, img.height * scale), Image.NEAREST)
    draw = ImageDraw.Draw(img)
    font = ImageFont.load_default()
    items = [_fields(o) for o in objects]
    if items:
        uv = to_pixel(np.array([[p[0], p[1]] for _, _, p in items], dtype=float))
        r = max(2, scale)
        for (oid, name, _), (u, v) in zip(items, uv):
            if not (np.isfinite(u) and np.isfinite(v)):
                continue
            draw.ellipse((u - r, v - r, u + r, v + r), fill=MARKER_COLOR, outline=TEXT_SHADOW)
            text = f"{oid} {name}"
            x, y = u + r + 1, v - r - 4
            for dx, dy in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                draw.text((x + dx, y + dy), text, fill=TEXT_SHADOW, font=font)
            draw.text((x, y), text, fill=TEXT_COLOR, font=font)
    img.save(path)
    return Path(path)
