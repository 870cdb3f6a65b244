"""Device states read from the robot's own camera images (the paper's VQA sub-task, built in).

Everything here is a pure function of an `Observation` (RGB, depth, segmentation ids, calibration)
and the semantic sensor ``labeler(id) -> (name, category) | None`` (``CafeWorld.describe_id``): what
the robot perceives, never the simulator's records.

* `read_ac_panel`: the AC panel's display. Its pixels come from the segmentation label
  ``ac_display``; a dark display (against the panel plate around it, ``ac_panel``, so that the room
  lights do not matter) is an unit that is off; otherwise the display's quadrilateral is rectified to
  its face's shape and the set temperature's two digits and the mode word are recognised by
  template matching against glyphs rendered with the display's font (PIL's default font: the robot
  "knows the font", as a 7-segment reader knows its segments). The layout of the face is the
  panel's published design (`meia.common.ac_display.AC_DISPLAY_LAYOUT`), not its state.
* `read_lights`: the room lights, from the lamps' colour where lamps are in view (a lit shade is
  yellow, an unlit one grey, whatever the exposure) and otherwise from the brightness of the
  brightest surfaces in the image.
* `read_curtains`: the curtains, from how much window glass is seen beside the curtain panels and
  from the panels' positions along their wall (from depth): closed panels meet in front of their
  window, open ones hang apart beside it.

Each reader returns None when what it needs is not (sufficiently) in view.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np

from meia.errors import BadInput
from meia.perception.transforms import pixel_to_world, valid_depth_mask
from meia.common.ac_display import (
    AC_DISPLAY_FONT_PX, AC_DISPLAY_LAYOUT, AC_DISPLAY_STROKE_PX, AC_DISPLAY_TEXTURE, AC_MODE_WORDS, draw_centred,
)
from meia.domain.vocabulary import TEMP_MAX as AC_MAX, TEMP_MIN as AC_MIN
from meia.sim.types import Observation

Labeler = Callable[[int], "tuple[str, str] | None"]

WORK_SCALE = 0.5
"""The rectified display is read at this fraction of its face's design size (100 x 40 pixels)."""
SEARCH_PX = 4
"""Each glyph is looked for within this many (work-scale) pixels of its place on the face."""
MIN_DISPLAY_PX = 120
"""Fewer display pixels than this: the display is not (sufficiently) in view."""
MIN_FILL = 0.85
"""The display's pixels must fill this share of their quadrilateral (less: partly hidden)."""
OFF_RATIO = 0.3
"""A display darker than this fraction of the panel plate around it is off."""


@dataclass(frozen=True)
class ACReading:
    """What the robot read on the AC display: ``power`` on/off, ``temperature`` and ``mode`` (None when off).

    ``confidence`` in [0, 1]: for a lit display, the weakest glyph match (normalised cross-correlation);
    for a dark one, how far below the off threshold it is. ``pixels``: display pixels used.
    """

    power: str
    temperature: int | None
    mode: str | None
    confidence: float
    pixels: int
    scores: dict = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict:
        return {"power": self.power, "temperature": self.temperature, "mode": self.mode,
                "confidence": round(self.confidence, 4), "pixels": self.pixels}


# ----------------------------------------------------------------------------- labels
def _check_obs(obs, need_seg: bool = True) -> None:
    if not isinstance(obs, Observation):
        raise BadInput(f"expected an Observation, got {type(obs).__name__}")
    if obs.rgb is None or obs.rgb.ndim != 3 or obs.rgb.shape[2] != 3:
        raise BadInput("the observation needs an HxWx3 rgb image")
    if need_seg and obs.segmentation is None:
        raise BadInput(f"the {obs.camera} camera gives no segmentation; device states are read from the head camera")


def pixel_counts(segmentation: np.ndarray) -> dict[int, int]:
    """``id -> pixels`` for every object id (>= 0) in a segmentation image (one `np.bincount` when the
    ids are small, as the simulator's are)."""
    seg = np.asarray(segmentation).reshape(-1)
    if seg.size == 0:
        return {}
    if seg.dtype.kind in "iu":  # the range and the counts in one compiled pass each
        from meia.perception import kernels as _k  # noqa: PLC0415

        lo, hi, counts = _k.id_range_counts(seg, 1 << 20)
        if hi < 0:
            return {}
        if len(counts):
            ids = np.flatnonzero(counts)
            return dict(zip(ids.tolist(), counts[ids].tolist()))
    lo, hi = int(seg.min()), int(seg.max())
    if hi < 0:
        return {}
    if lo >= -1 and hi < 1 << 20:
        counts = np.bincount(seg + 1, minlength=hi + 2)[1:]
        ids = np.flatnonzero(counts)
        return dict(zip(ids.tolist(), counts[ids].tolist()))
    u, c = np.unique(seg, return_counts=True)
    return {int(i): int(n) for i, n in zip(u.tolist(), c.tolist()) if i >= 0}


def labels_in_view(obs: Observation, labeler: Labeler, counts: dict[int, int] | None = None) -> dict[int, tuple[str, str]]:
    """``id -> (name, category)`` for every labelled object in the observation's segmentation
    (``counts``: its `pixel_counts`, when the caller has them)."""
    if obs.segmentation is None:
        return {}
    out = {}
    for oid in (pixel_counts(obs.segmentation) if counts is None else counts):
        label = labeler(int(oid))
        if label is not None:
            out[int(oid)] = (str(label[0]), str(label[1]))
    return out


def _mask_of(obs, labels, pred) -> np.ndarray:
    ids = [i for i, lab in labels.items() if pred(*lab)]
    if not ids:
        return np.zeros(obs.segmentation.shape, dtype=bool)
    return np.isin(obs.segmentation, ids)


# ----------------------------------------------------------------------------- AC display
def read_ac_panel(obs: Observation, labeler: Labeler, min_pixels: int = MIN_DISPLAY_PX,
                  labels: dict[int, tuple[str, str]] | None = None) -> ACReading | None:
    """Read the AC display in `obs`; None when the display (or the plate around it) is not well in view.

    ``labels``: the view's `labels_in_view`, when the caller has them (several readers share one)."""
    _check_obs(obs)
    labels = labels_in_view(obs, labeler) if labels is None else labels
    mask = _mask_of(obs, labels, lambda n, c: n == "ac_display")
    count = int(mask.sum())
    if count < min_pixels:
        return None
    if mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any():
        return None  # cut by the image border
    corners = display_corners(mask)
    if count < MIN_FILL * _quad_area(corners):
        return None  # partly hidden (an arm, a guest) or not a clean view
    ratio = _dark_ratio(obs, labels, mask)
    if ratio is None:
        return None
    if ratio < OFF_RATIO:
        return ACReading("off", None, None, float(np.clip(1.0 - ratio / OFF_RATIO, 0.0, 1.0)), count, {"ratio": ratio})
    face = rectify(obs.rgb, corners)
    return _read_face(face, count, ratio)


def _dark_ratio(obs, labels, mask) -> float | None:
    """The display's brightness (mean of each pixel's largest channel) over the panel plate's; None without a plate."""
    plate = _mask_of(obs, labels, lambda n, c: n == "ac_panel")
    if plate.sum() < 30:
        return None
    display = float(obs.rgb[mask].max(axis=1).astype(np.float32).mean())
    return display / max(float(obs.rgb[plate].max(axis=1).astype(np.float32).mean()), 1.0)


def read_ac_power(obs: Observation, labeler: Labeler, min_pixels: int = 20) -> str | None:
    """Just on/off from the display's darkness, for views where only part of it is seen; None without display or plate."""
    _check_obs(obs)
    labels = labels_in_view(obs, labeler)
    mask = _mask_of(obs, labels, lambda n, c: n == "ac_display")
    if mask.sum() < min_pixels:
        return None
    ratio = _dark_ratio(obs, labels, mask)
    return None if ratio is None else ("off" if ratio < OFF_RATIO else "on")


def display_corners(mask: np.ndarray) -> np.ndarray:
    """Corners (top-left, top-right, bottom-right, bottom-left) of a quadrilateral mask, as (x, y) image coordinates.

    The extremes of x + y and x - y; each is moved from its pixel's centre to the pixel's outer corner.
    """
    j, i = np.nonzero(mask)
    s, d = i + j, i - j
    tl, br, tr, bl = np.argmin(s), np.argmax(s), np.argmax(d), np.argmin(d)
    return np.array([[i[tl], j[tl]], [i[tr] + 1, j[tr]], [i[br] + 1, j[br] + 1], [i[bl], j[bl] + 1]], dtype=float)


def _quad_area(c: np.ndarray) -> float:
    x, y = c[:, 0], c[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def work_size() -> tuple[int, int]:
    return int(round(AC_DISPLAY_TEXTURE[0] * WORK_SCALE)), int(round(AC_DISPLAY_TEXTURE[1] * WORK_SCALE))


def homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 3x3 projective map taking the four points `src` to `dst` (both (4, 2))."""
    a, b = [], []
    for (x, y), (u, v) in zip(np.asarray(src, float), np.asarray(dst, float)):
        a.append([x, y, 1, 0, 0, 0, -u * x, -u * y])
        a.append([0, 0, 0, x, y, 1, -v * x, -v * y])
        b += [u, v]
    try:
        h = np.linalg.solve(np.array(a), np.array(b))
    except np.linalg.LinAlgError:
        raise BadInput("the display's corners are degenerate (collinear)") from None
    return np.append(h, 1.0).reshape(3, 3)


def rectify(rgb: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """The display's quadrilateral `corners` (tl, tr, br, bl) warped to the work-size face, float RGB.

    A projective warp (the display is a plane rectangle seen in perspective).
    """
    from PIL import Image  # noqa: PLC0415

    w, h = work_size()
    face = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=float)
    H = homography(face, corners)  # output face coordinates -> image coordinates
    img = Image.fromarray(np.ascontiguousarray(rgb)).transform(
        (w, h), Image.Transform.PERSPECTIVE, data=tuple(float(v) for v in H.ravel()[:8]),
        resample=Image.Resampling.BILINEAR)
    return np.asarray(img, dtype=np.float32)


def ink(face: np.ndarray) -> np.ndarray:
    """Where the display's white text is: the smallest colour channel (the coloured background is low in one)."""
    return face.min(axis=2) if face.ndim == 3 else face


@lru_cache(maxsize=None)
def glyph_template(field_name: str, text: str) -> np.ndarray:
    """The ink of `text` drawn in its field's box as the display draws it, at work scale (float, 0..1)."""
    from PIL import Image, ImageDraw  # noqa: PLC0415

    img = Image.new("L", AC_DISPLAY_TEXTURE, 0)
    draw_centred(ImageDraw.Draw(img), text, AC_DISPLAY_LAYOUT[field_name], AC_DISPLAY_FONT_PX[field_name],
                 AC_DISPLAY_STROKE_PX[field_name], fill=255)
    small = img.resize(work_size(), Image.Resampling.BOX)
    x0, y0, x1, y1 = _work_box(field_name)
    return np.asarray(small, dtype=np.float32)[y0:y1, x0:x1] / 255.0


def _work_box(field_name: str) -> tuple[int, int, int, int]:
    return tuple(int(round(v * WORK_SCALE)) for v in AC_DISPLAY_LAYOUT[field_name])


def _ncc_best(region: np.ndarray, templates: np.ndarray) -> np.ndarray:
    """For each of `templates` (k, th, tw), its best zero-mean normalised cross-correlation over every
    placement in `region` (shape (k,))."""
    k, th, tw = templates.shape
    t = templates - templates.mean(axis=(1, 2), keepdims=True)
    tn = np.sqrt((t * t).sum(axis=(1, 2)))
    win = np.lib.stride_tricks.sliding_window_view(region, (th, tw))  # (sy, sx, th, tw)
    n = th * tw
    s1 = win.sum(axis=(2, 3))
    rn = np.sqrt(np.maximum((win * win).sum(axis=(2, 3)) - s1 * s1 / n, 0.0))
    # (sy, sx, k); t is zero-mean, so the window's own mean drops out of the product
    num = np.tensordot(win, t, axes=([2, 3], [1, 2]))
    ncc = num / np.maximum(rn[..., None] * tn[None, None, :], 1e-6)
    return ncc.reshape(-1, k).max(axis=0)


def _field_scores(face_ink: np.ndarray, field_name: str, candidates) -> dict[str, float]:
    """Match field `field_name`'s candidate texts within `SEARCH_PX` of their place on the face."""
    x0, y0, x1, y1 = _work_box(field_name)
    h, w = face_ink.shape
    s = SEARCH_PX
    region = np.full((y1 - y0 + 2 * s, x1 - x0 + 2 * s), float(np.median(face_ink)), dtype=np.float32)
    ry0, rx0 = y0 - s, x0 - s
    sy0, sy1, sx0, sx1 = max(ry0, 0), min(y1 + s, h), max(rx0, 0), min(x1 + s, w)
    region[sy0 - ry0:sy1 - ry0, sx0 - rx0:sx1 - rx0] = face_ink[sy0:sy1, sx0:sx1]
    scores = _ncc_best(region, np.stack([glyph_template(field_name, c) for c in candidates]))
    return {c: float(v) for c, v in zip(candidates, scores)}


def _read_face(face: np.ndarray, pixels: int, ratio: float) -> ACReading:
    fi = ink(face)
    digits = [str(d) for d in range(10)]
    tens = _field_scores(fi, "tens", digits)
    units = _field_scores(fi, "units", digits)
    words = _field_scores(fi, "mode", list(AC_MODE_WORDS.values()))
    # the panel's range is part of its design: decode the best valid two-digit temperature
    combined = sorted(((tens[f"{t:02d}"[0]] + units[f"{t:02d}"[1]], t) for t in range(AC_MIN, AC_MAX + 1)),
                      reverse=True)
    temp = combined[0][1]
    word = max(words, key=words.get)
    mode = next(m for m, wd in AC_MODE_WORDS.items() if wd == word)
    conf = min(tens[f"{temp:02d}"[0]], units[f"{temp:02d}"[1]], words[word])
    margin = (combined[0][0] - combined[1][0]) / 2 if len(combined) > 1 else 1.0
    return ACReading("on", temp, mode, float(np.clip(conf, 0.0, 1.0)), pixels,
                     {"ratio": ratio, "margin": float(margin), "mode": words})


# ----------------------------------------------------------------------------- lights
LAMP_MIN_PX = 40
LAMP_BLUE_RED_ON = 0.8
"""A lit lamp shade is yellow: blue/red well below 1; an unlit one is grey (about 1 or more)."""
BRIGHT_ON, BRIGHT_OFF = 105.0, 80.0
"""The 95th brightness percentile (0..255) above/below which the room is lit/dark; between: unsure."""


def read_lights(obs: Observation, labeler: Labeler | None = None) -> str | None:
    """``"on"`` / ``"off"`` for the room lights from one image; None when the image cannot tell.

    With a `labeler` and lamps in view (category ``lamp``), their colour decides; otherwise the
    brightness of the brightest surfaces in view (lighting changes every camera's image).
    """
    _check_obs(obs, need_seg=False)
    rgb = obs.rgb
    if labeler is not None and obs.segmentation is not None:
        lamps = _mask_of(obs, labels_in_view(obs, labeler), lambda n, c: c == "lamp")
        if lamps.sum() >= LAMP_MIN_PX:
            px = rgb[lamps].astype(np.float32)
            ratio = float(np.median(px[:, 2] / np.maximum(px[:, 0], 1.0)))
            return "on" if ratio < LAMP_BLUE_RED_ON else "off"
    depth = None if obs.depth is None else np.asarray(obs.depth)
    if rgb.dtype == np.uint8 and depth is not None and depth.shape == rgb.shape[:2] and depth.dtype.kind == "f":
        # the histograms of the brightness in one compiled pass (`kernels.brightness_counts`): the same
        # order statistics as below
        from meia.perception import kernels as _k  # noqa: PLC0415 (numba only when a view is read)

        h_all, h_seen, seen = _k.brightness_counts(rgb, depth)
        hist, size = (h_seen, seen) if seen > 0.2 * depth.size else (h_all, depth.size)
        p95 = _percentile_of_counts(np.cumsum(hist), size, 95.0)
    else:
        lit = np.maximum(np.maximum(rgb[..., 0], rgb[..., 1]), rgb[..., 2])
        if depth is not None:
            seen = valid_depth_mask(depth)
            if np.count_nonzero(seen) > 0.2 * seen.size:
                lit = lit[seen]
        p95 = _percentile(lit, 95.0)
    if p95 >= BRIGHT_ON:
        return "on"
    if p95 <= BRIGHT_OFF:
        return "off"
    return None


def _percentile(values: np.ndarray, q: float) -> float:
    """``np.percentile(values, q)`` (linear interpolation) of small non-negative integers (uint8 brightness)
    from their histogram: the two order statistics around the position, no sort of the image."""
    v = np.asarray(values).reshape(-1)
    if v.dtype.kind not in "ui" or v.size == 0:
        return float(np.percentile(v, q))
    return _percentile_of_counts(np.cumsum(np.bincount(v)), v.size, q)


def _percentile_of_counts(cum: np.ndarray, size: int, q: float) -> float:
    """`_percentile` of ``size`` values ``0, 1, ...`` from the running sum ``cum`` of their histogram."""
    pos = q / 100.0 * (size - 1)
    f = int(np.floor(pos))
    a = float(np.searchsorted(cum, f, side="right"))  # the f-th smallest value (0-based)
    b = float(np.searchsorted(cum, min(f + 1, size - 1), side="right"))
    t = pos - f
    return a + (b - a) * t if t < 0.5 else b - (b - a) * (1.0 - t)


# ----------------------------------------------------------------------------- curtains
CLOSED_RUN_M = 1.3
"""Panels meeting along their wall over this length (one panel is 1 m wide) are a closed pair."""
OPEN_GLASS_M = 0.3
"""Window glass seen over this length of wall clear of every panel: the curtains are open."""
MEET_GAP_M = 0.06
BIN_M = 0.02


def _floor_points(obs: Observation, oid: int, valid: np.ndarray, min_px: int = 20, most: int = 3000,
                 pixels: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray | None:
    """Floor-plane world points of object `oid`'s valid pixels (an even subsample of at most `most`);
    ``pixels``: those pixels' ``(rows, cols)`` in row-major order, when the caller has them."""
    if pixels is None:
        j, i = np.nonzero((obs.segmentation == oid) & valid)
    else:
        j, i = pixels
    if len(j) < min_px:
        return None
    if len(j) > most:
        keep = np.linspace(0, len(j) - 1, most).astype(int)
        j, i = j[keep], i[keep]
    return pixel_to_world(i.astype(float), j.astype(float), obs.depth[j, i].astype(float), obs)[:, :2]


def _floor_points_of(obs: Observation, pixels: dict, min_px: int = 20, most: int = 3000) -> dict:
    """`_floor_points` of every object of ``pixels`` (``id -> (rows, cols)``), the pixels of all of them moved
    into the world in one chain (`pixel_to_world` works point by point: the same numbers as one call each)."""
    out, sel = {}, []
    for oid, (j, i) in pixels.items():
        if len(j) < min_px:
            out[oid] = None
            continue
        if len(j) > most:
            keep = np.linspace(0, len(j) - 1, most).astype(int)
            j, i = j[keep], i[keep]
        sel.append((oid, j, i))
    if sel:
        j = np.concatenate([s[1] for s in sel])
        i = np.concatenate([s[2] for s in sel])
        xy = pixel_to_world(i.astype(float), j.astype(float), obs.depth[j, i].astype(float), obs)[:, :2]
        at = 0
        for oid, jj, _ in sel:
            out[oid] = xy[at:at + len(jj)]
            at += len(jj)
    return out


def _valid_pixels_of(obs: Observation, ids: list[int], valid: np.ndarray | None = None,
                     max_depth: float | None = None) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``id -> (rows, cols)`` of the valid pixels of each of `ids` (row-major), in one pass over the image:
    those of the mask ``valid``, or (``max_depth`` given) those `valid_depth_mask(depth, max_depth)` keeps."""
    if not ids:
        return {}
    seg = np.asarray(obs.segmentation)
    if max_depth is not None and seg.dtype.kind in "iu" and 0 <= min(ids) and max(ids) < 1 << 20:
        # one compiled pass, the depth test inline (`kernels.valid_pixels_by_group`)
        from meia.perception import kernels as _k  # noqa: PLC0415

        slot = np.full(max(ids) + 1, -1, dtype=np.int64)
        slot[np.asarray(ids, dtype=np.int64)] = np.arange(len(ids))
        lin, counts = _k.valid_pixels_by_group(seg, np.asarray(obs.depth), float(max_depth), slot)
        ends = np.cumsum(counts).tolist()
        width = seg.shape[1]
        return {oid: np.divmod(lin[e - c:e], width) for oid, c, e in zip(ids, counts.tolist(), ends)}
    if valid is None:
        valid = valid_depth_mask(obs.depth, max_depth if max_depth is not None else np.inf)
    flat = obs.segmentation.reshape(-1)
    lin = np.flatnonzero(np.isin(flat, ids) & valid.reshape(-1))
    pid = flat[lin]
    order = np.argsort(pid, kind="stable")
    lin, pid = lin[order], pid[order]
    width = obs.segmentation.shape[1]
    out = {}
    for oid in ids:
        a, b = np.searchsorted(pid, oid, side="left"), np.searchsorted(pid, oid, side="right")
        out[oid] = np.divmod(lin[a:b], width)
    return out


def _direction(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The wall direction (unit, sign fixed) of a flat object's floor-plane points, and its normal."""
    _, _, vt = np.linalg.svd(pts - pts.mean(axis=0), full_matrices=False)
    u = vt[0] if vt[0][0] + 1e-3 * vt[0][1] > 0 else -vt[0]
    return u, np.array([-u[1], u[0]])


def read_curtains(obs: Observation, labeler: Labeler, labels: dict[int, tuple[str, str]] | None = None) -> str | None:
    """``"open"`` / ``"closed"`` from the curtain panels (``curtain_*``) and windows (``window_*``) in view.

    From depth, each panel and each window becomes a stretch of its wall. Closed: two panels meet
    in a run longer than one panel (they close in front of their window). Open: window glass is seen
    over a stretch of its wall that no panel covers (the glass seen through the gap behind a closed
    panel lies within that panel's stretch). Otherwise None. ``labels``: the view's `labels_in_view`,
    when the caller has them.
    """
    _check_obs(obs)
    labels = labels_in_view(obs, labeler) if labels is None else labels
    if not any(n.startswith(("curtain_", "window")) for n, _ in labels.values()):
        return None  # neither a panel nor a window in view
    panel_ids = [i for i, (n, c) in labels.items() if n.startswith("curtain_") and c == "decor"]
    window_ids = [i for i, (n, c) in labels.items() if n.startswith("window")]
    px = _valid_pixels_of(obs, panel_ids + window_ids, max_depth=15.0)
    floor = _floor_points_of(obs, px)
    panels = [floor[i] for i in panel_ids if floor[i] is not None]
    windows = [floor[i] for i in window_ids if floor[i] is not None]
    walls: dict = {}  # each panel's wall direction and mean, computed once for both tests
    if _longest_run(panels, walls) >= CLOSED_RUN_M:
        return "closed"
    if any(_clear_glass(win, panels, walls) >= OPEN_GLASS_M for win in windows):
        return "open"
    return None


def _wall_of(pts: np.ndarray, walls: dict | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(direction, normal, mean)`` of a flat object's floor-plane points (`_direction`), remembered in
    ``walls`` (keyed by the array's identity, for one reading) when given."""
    if walls is not None and id(pts) in walls:
        return walls[id(pts)]
    u, n = _direction(pts)
    out = (u, n, pts.mean(axis=0))
    if walls is not None:
        walls[id(pts)] = out
    return out


def _same_wall(u, n, off, pts, tol: float = 0.2, walls: dict | None = None) -> bool:
    u2, _, mean = _wall_of(pts, walls)
    return abs(float(u @ u2)) > 0.95 and abs(float(mean @ n) - off) < tol


def _clear_glass(glass: np.ndarray, panels: list[np.ndarray], walls: dict | None = None) -> float:
    """Metres of the window's wall where glass is seen and no panel hangs."""
    u, n = _direction(glass)
    off = float(glass.mean(axis=0) @ n)
    a = glass @ u
    lo = float(a.min())
    bins = np.zeros(int((float(a.max()) - lo) / BIN_M) + 1, dtype=bool)
    bins[((a - lo) / BIN_M).astype(int)] = True
    for pts in panels:
        if _same_wall(u, n, off, pts, walls=walls):
            p1, p99 = _span(pts @ u)
            b0, b1 = int(np.floor((p1 - lo) / BIN_M)), int(np.ceil((p99 - lo) / BIN_M))
            bins[max(b0, 0):max(b1 + 1, 0)] = False
    return float(bins.sum()) * BIN_M


def _span(a: np.ndarray) -> tuple[float, float]:
    """``np.percentile(a, (1, 99))`` of positions along a wall, compiled (`kernels.linear_quantile`, the
    same numbers) when they are finite."""
    a = np.ascontiguousarray(a, dtype=float)
    if len(a) == 0 or not np.isfinite(a).all():
        return tuple(np.percentile(a, (1, 99)).tolist())
    from meia.perception import kernels as _k  # noqa: PLC0415

    return _k.linear_quantile(a, 1 / 100), _k.linear_quantile(a, 99 / 100)


def _longest_run(panels: list[np.ndarray], walls: dict | None = None) -> float:
    """The longest stretch (metres) of curtain panels seen meeting each other along one wall."""
    best, used = 0.0, [False] * len(panels)
    for k, pts in enumerate(panels):
        if used[k]:
            continue
        u, n, mean = _wall_of(pts, walls)
        off = float(mean @ n)
        group = [pts] + [panels[m] for m in range(k + 1, len(panels))
                         if not used[m] and _same_wall(u, n, off, panels[m], 0.1, walls)]
        for m in range(k + 1, len(panels)):
            if any(panels[m] is g for g in group):
                used[m] = True
        spans = sorted(_span(q @ u) for q in group)
        run_lo, run_hi = spans[0]
        for lo, hi in spans[1:]:
            if lo - run_hi > MEET_GAP_M:
                best = max(best, run_hi - run_lo)
                run_lo = lo
            run_hi = max(run_hi, hi)
        best = max(best, run_hi - run_lo)
    return best


__all__ = ["ACReading", "display_corners", "glyph_template", "homography", "labels_in_view", "pixel_counts", "read_ac_panel",
           "read_ac_power", "read_curtains", "read_lights", "rectify"]
