"""Guests as the robot perceives them: who it has seen, where, standing or seated, and which tables are taken.

`GuestSightings` is fed head-camera observations (`update`). Pixels whose semantic label has the category
``guest`` (the semantic sensor names each person, ``guest_3``) are back-projected with their depth through
the camera chain (paper Eqs. 1-6, `meia.perception.transforms`); a guest's floor position is the median x, y
of its points (a running mean over recent views while it stays within `MOVED_M`) and its height the 97th
percentile of their z in the latest view that shows its head (a guest may sit down where it stood).

Rules (the numbers are the module constants):

* A guest is **seated** when the top of what was seen of it stays below `SEATED_MAX_TOP` (a standing
  guest is 1.6-1.8 m tall, a seated one about 1.4 m). A view whose guest pixels touch the image's top row
  (the head cut off) does not change the height.
* A seated guest **occupies** the nearest table within `SEAT_RADIUS` of its position. Standing guests
  (arriving, following the robot, walking) occupy nothing.
* A table has been **looked at** when, in one or over several views, at least `CHECK_FRACTION` of the
  check points around it (`CHECK_POINTS` points on a ring of `CHECK_RING` m at seated-head height
  `CHECK_Z`) fell inside an image, within `MAX_DEPTH`, with nothing nearer in front of them (the depth
  at their pixel is no shorter than their distance less `OCCLUSION_SLACK`, or a guest within
  `SEAT_SLACK` of the point is in front of it: that seat is taken, which is what the look is for). A
  table that is not watched (`watch`) counts as looked at once its own label covers
  `TABLE_MIN_PIXELS` pixels in a view.
  `table_occupancy` gives ``None`` for a table never looked at: the robot does not know (go and look).
* A remembered guest whose spot is plainly in view again (inside the image, unoccluded, within range)
  but who is not among the guests of that view has left: it is forgotten.

Nothing here reads the simulator: only the `Observation` and the labeler (``id -> (name, category)``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Callable, Mapping

import numpy as np

from meia.perception.transforms import pixel_to_world, valid_depth_mask, world_to_pixel
from meia.sim.types import Observation

GUEST_CATEGORY = "guest"
SEATED_MAX_TOP = 1.52
"""Metres: a guest whose highest seen point stays below this is seated."""
SEAT_RADIUS = 1.6
"""Metres from a table's centre within which a seated guest belongs to it (the nearest such table)."""
MIN_PIXELS = 8
"""A guest covering fewer valid-depth pixels in a view is not located from it."""
MAX_DEPTH = 14.0
"""Pixels (and check points) farther than this are ignored."""
MOVED_M = 0.5
MEAN_VIEWS = 4
"""A guest's position is a running mean over about this many recent views (it may be walking)."""
"""A guest seen this far from where it was remembered has moved: its estimate restarts."""
TABLE_MIN_PIXELS = 12
CHECK_POINTS = 12
CHECK_RING = 0.75
CHECK_Z = 1.0
CHECK_FRACTION = 0.6
OCCLUSION_SLACK = 0.3
SEAT_SLACK = 1.0

Labeler = Callable[[int], "tuple[str, str] | None"]


@dataclass
class Sighting:
    """One guest as last seen: floor position, the highest point seen, whether seated, when."""

    name: str
    x: float
    y: float
    top: float
    seated: bool
    frame: int
    views: int = 1

    def to_dict(self) -> dict:
        return {k: (round(v, 3) if isinstance(v, float) else v) for k, v in asdict(self).items()}


def _label(labeler, oid: int):
    lab = labeler.get(oid) if isinstance(labeler, Mapping) else labeler(int(oid))
    return None if lab is None else (str(lab[0]), str(lab[1]))


class GuestSightings:
    """What the robot has seen of the guests (see the module docstring).

    Args:
        tables: ``{table name: (x, y)}`` to watch (usually the tables of MEM); see `watch`.
    """

    def __init__(self, tables: Mapping[str, tuple[float, float]] | None = None):
        self.guests: dict[str, Sighting] = {}
        self.frames = 0
        self._tables: dict[str, tuple[float, float]] = {}
        self._checked: dict[str, np.ndarray] = {}
        self.last_looked: dict[str, int] = {}
        if tables:
            self.watch(tables)

    # ------------------------------------------------------------------ input
    def watch(self, tables: Mapping[str, tuple[float, float]]) -> None:
        """Track whether these tables have been looked at (check points around each, see the module docstring)."""
        for name, xy in tables.items():
            xy = (float(xy[0]), float(xy[1]))
            if self._tables.get(name) != xy:
                self._tables[name] = xy
                self._checked[name] = np.zeros(CHECK_POINTS, dtype=bool)

    def _check_points(self, name: str) -> np.ndarray:
        x, y = self._tables[name]
        a = np.arange(CHECK_POINTS) * (2 * math.pi / CHECK_POINTS)
        return np.stack([x + CHECK_RING * np.cos(a), y + CHECK_RING * np.sin(a), np.full(CHECK_POINTS, CHECK_Z)], 1)

    def _in_view(self, obs: Observation, pts: np.ndarray, guest_mask: np.ndarray) -> np.ndarray:
        """Which world points `pts` this view plainly shows (in the image, in range, not hidden by something nearer)."""
        i, j, d = world_to_pixel(pts, obs)
        i, j, d = np.atleast_1d(i), np.atleast_1d(j), np.atleast_1d(d)
        h, w = obs.depth.shape
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(i) & np.isfinite(j) & (d > 0) & (d <= MAX_DEPTH) & (i >= 0) & (i < w) & (j >= 0) & (j < h)
        out = np.zeros(len(pts), dtype=bool)
        for k in np.nonzero(ok)[0]:
            r, c = int(j[k]), int(i[k])
            seen = float(obs.depth[r, c])
            # a guest sitting right there hides the point behind it but shows the seat is taken
            out[k] = seen <= 0 or seen >= d[k] - OCCLUSION_SLACK or (bool(guest_mask[r, c]) and seen >= d[k] - SEAT_SLACK)
        return out

    def update(self, obs: Observation, labeler: Labeler, frame: int | None = None) -> list[str]:
        """Fuse one head observation; returns the names of the guests located in it."""
        if obs.segmentation is None:
            return []
        frame = int(obs.frame if frame is None else frame)
        self.frames += 1
        seg, depth = obs.segmentation, obs.depth
        valid = valid_depth_mask(depth, MAX_DEPTH)
        ids = [int(v) for v in np.unique(seg) if v >= 0]
        labels = {oid: _label(labeler, oid) for oid in ids}
        guest_mask = np.zeros(seg.shape, dtype=bool)
        seen: list[str] = []
        present: set[str] = set()
        for oid, lab in labels.items():
            if lab is None:
                continue
            name, category = lab
            if category == "table":
                if name not in self._tables and int(((seg == oid) & valid).sum()) >= TABLE_MIN_PIXELS:
                    self.last_looked[name] = frame
                continue
            if category != GUEST_CATEGORY:
                continue
            mask = seg == oid
            guest_mask |= mask
            present.add(name)
            use = mask & valid
            if int(use.sum()) < MIN_PIXELS:
                continue
            jj, ii = np.nonzero(use)
            pts = pixel_to_world(ii.astype(float), jj.astype(float), depth[jj, ii].astype(float), obs)
            x, y = float(np.median(pts[:, 0])), float(np.median(pts[:, 1]))
            top = float(np.percentile(pts[:, 2], 97))
            censored = bool(mask[0].any())
            self._locate(name, x, y, top, censored, frame)
            seen.append(name)
        for name, s in list(self.guests.items()):  # gone from a spot in plain view
            if name not in present and s.frame < frame:
                spot = np.array([[s.x, s.y, 1.0 if s.seated else 1.3]])
                if self._in_view(obs, spot, np.zeros(seg.shape, dtype=bool))[0]:
                    del self.guests[name]
        for name in self._tables:
            hit = self._in_view(obs, self._check_points(name), guest_mask)
            if hit.any():
                self._checked[name] |= hit
                if self._checked[name].mean() >= CHECK_FRACTION:
                    self.last_looked[name] = frame
        return seen

    def _locate(self, name: str, x: float, y: float, top: float, censored: bool, frame: int) -> None:
        old = self.guests.get(name)
        if old is not None and math.hypot(x - old.x, y - old.y) < MOVED_M:
            n = min(old.views, MEAN_VIEWS)
            x, y = (old.x * n + x) / (n + 1), (old.y * n + y) / (n + 1)
            if censored:  # the head is out of the picture: this view says nothing about the height
                top = old.top
            self.guests[name] = Sighting(name, x, y, top, top < SEATED_MAX_TOP, frame, old.views + 1)
            return
        if censored:
            top = max(top, SEATED_MAX_TOP + 0.01)
        self.guests[name] = Sighting(name, x, y, top, top < SEATED_MAX_TOP, frame)

    # ------------------------------------------------------------------ views
    def positions(self) -> list[tuple[str, float, float]]:
        """``(name, x, y)`` of every guest remembered, sorted by name."""
        return [(s.name, s.x, s.y) for s in sorted(self.guests.values(), key=lambda s: s.name)]

    def seated(self) -> list[Sighting]:
        return [s for s in sorted(self.guests.values(), key=lambda s: s.name) if s.seated]

    def looked_at(self, table: str) -> bool:
        return table in self.last_looked

    def seated_at(self, tables: Mapping[str, tuple[float, float]], exclude=()) -> dict[str, list[str]]:
        """Table -> the seated guests (names) that belong to it (nearest table within `SEAT_RADIUS`)."""
        out: dict[str, list[str]] = {t: [] for t in tables}
        skip = set(exclude)
        for s in self.seated():
            if s.name in skip or not tables:
                continue
            best = min(tables, key=lambda t: math.hypot(s.x - tables[t][0], s.y - tables[t][1]))
            if math.hypot(s.x - tables[best][0], s.y - tables[best][1]) <= SEAT_RADIUS:
                out[best].append(s.name)
        return out

    def table_occupancy(self, tables: Mapping[str, tuple[float, float]], exclude=()) -> dict[str, int | None]:
        """Table -> number of seated guests seen there; ``None`` when the table was never looked at
        (and nobody was seen sitting there). `exclude`: guest names not to count (the group being led)."""
        taken = self.seated_at(tables, exclude)
        return {t: (len(taken[t]) if taken[t] or self.looked_at(t) else None) for t in tables}

    def to_dict(self) -> dict:
        return {"guests": [s.to_dict() for s in sorted(self.guests.values(), key=lambda s: s.name)],
                "looked_at": dict(sorted(self.last_looked.items())), "frames": self.frames}


__all__ = ["GUEST_CATEGORY", "GuestSightings", "SEATED_MAX_TOP", "SEAT_RADIUS", "Sighting"]
