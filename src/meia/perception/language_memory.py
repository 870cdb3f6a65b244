"""Environmental Language Memory (ELM): the names and world coordinates of the key items seen.

Each object keeps two position estimates, merged over every view that shows it:

* ``position_paper`` - the paper's method: Algorithm 1's pixel centre, that pixel's depth,
  Eqs. 1-6; averaged over views. Depth hits the object's *front* surface, so this estimate
  is biased toward the camera by about half the object's depth.
* ``position_surface`` (the default ``position``) - every valid pixel of the object is
  back-projected to the world and kept in a bounded per-object voxel set of surface points
  accumulated over views; the centre of the robust (trimmed) extent of those points is the
  estimate. One view sees one side; as more sides are seen the extent closes around the
  object and the centre converges to the true centre of its bounding box.

Pixels with depth 0, NaN or inf are skipped; objects with too few valid pixels are skipped;
no NaN ever reaches the memory.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from meia.errors import BadInput
from meia.perception.centers import (
    DEFAULT_ZETA, kmeans_center, kmeans_centers_batch, kmeans_centers_concat,
)
from meia.perception.kernels import bin_groups, box_hits, finite_groups, group_pixels, id_counts, nearest_valid, ray_points
from meia.perception.kernels import strided_take as strided_take_k
from meia.perception.surface import SurfaceVoxels
from meia.perception.transforms import (
    camera_to_world_matrix, pixel_to_camera, valid_depth_mask,
)
from meia.sim.types import NO_OBJECT, Observation

ELM_FORMAT = "meia-elm"
ELM_VERSION = 1
ESTIMATORS = ("surface", "paper")

Labeler = Callable[[int], "tuple[str, str] | None"]
"""``labeler(object_id) -> (name, category)``, or ``None`` for ids not to remember."""


@dataclass
class ObjectEntry:
    """One remembered object.

    Attributes:
        id: the segmentation id.
        name, category: from the labeler (the world's semantic sensor).
        position: world ``(x, y, z)``, the memory's chosen estimator.
        position_paper: the paper's estimate (Algorithm 1 centre pixel + its depth), mean over views.
        position_surface: centre of the robust extent of the accumulated surface points.
        size: robust extent ``(dx, dy, dz)`` of those points, metres.
        observations: number of views that located the object (since it last moved).
        last_seen: ``frame`` of the last such view.
    """

    id: int
    name: str
    category: str
    position: tuple[float, float, float]
    position_paper: tuple[float, float, float]
    position_surface: tuple[float, float, float]
    size: tuple[float, float, float]
    observations: int
    last_seen: int

    def to_dict(self) -> dict:
        d = asdict(self)
        for k in ("position", "position_paper", "position_surface", "size"):
            d[k] = [float(v) for v in d[k]]
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> "ObjectEntry":
        def vec(key):
            v = [float(x) for x in d[key]]
            if len(v) != 3 or not all(np.isfinite(v)):
                raise ValueError(f"{key} must be 3 finite numbers")
            return tuple(v)

        return cls(
            id=int(d["id"]), name=str(d["name"]), category=str(d["category"]),
            position=vec("position"), position_paper=vec("position_paper"),
            position_surface=vec("position_surface"), size=vec("size"),
            observations=int(d["observations"]), last_seen=int(d["last_seen"]),
        )


def _label(labeler, oid: int):
    lab = labeler.get(oid) if isinstance(labeler, Mapping) else labeler(oid)
    if lab is None:
        return None
    name, category = lab
    return str(name), str(category)


def _nearest_valid(pv: np.ndarray, vsizes: np.ndarray, centres: np.ndarray, W: int, seg: np.ndarray,
                   valid: np.ndarray, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each object ``k`` (its valid pixels ``pv``, linear indices ascending, ``vsizes[k]`` of them,
    objects one after the other), the valid pixel nearest ``centres[k]`` (the first of equals in
    row-major order, as ``np.argmin`` over all of them): its index into ``pv`` and its ``(i, j)``.

    Only the rows that can hold it are searched: when the pixel under the rounded centre is a
    valid pixel of the object, its squared distance ``D`` bounds the minimum, and every pixel more
    than ``sqrt(D) + 1`` rows away is strictly farther (so neither the minimum nor the first of
    equals changes). Objects without that pixel are searched whole. The same squared distances as
    over all pixels, on a few rows of each object instead of all of them (compiled:
    `kernels.nearest_valid`).
    """
    centres = np.asarray(centres, dtype=float)
    return nearest_valid(np.asarray(pv, dtype=np.int64), np.asarray(vsizes, dtype=np.int64),
                         np.ascontiguousarray(centres[:, 0]), np.ascontiguousarray(centres[:, 1]), int(W),
                         int(len(seg) // W), seg, valid, np.asarray(ids, dtype=np.int64))


class EnvironmentalLanguageMemory:
    """Object names, categories and world coordinates, updated from segmented RGB-D views.

    Args:
        estimator: ``"surface"`` (default, robust surface-point centre) or ``"paper"``
            (Algorithm 1 + centre depth); picks which estimate ``position`` reports.
        zeta: Algorithm 1's threshold between the two K-Means centres, pixels.
        min_pixels: objects with fewer valid-depth pixels in a view are not updated from it.
        max_depth: pixels farther than this (metres) are ignored (depth unreliable far away).
        voxel_size: initial voxel edge (metres) of each object's surface-point set.
        max_voxels: bound of each object's set; when exceeded its voxels are doubled in size.
        trim: fraction of surface points ignored at each end of each axis for the robust extent.
        moved_threshold: when every point of a new view lies farther than this (metres, on
            the floor plane) from the object's remembered extent, the object has been moved
            (a straightened chair, a carried cup): its estimates restart from this view.
            ``None`` never restarts.
        random_state, n_init: K-Means seed and restarts (Algorithm 1).
        max_view_points: at most this many of an object's valid pixels (evenly strided) feed
            its surface set from one view (a close table fills thousands of pixels, and 2 cm
            voxels need far fewer to cover it).
        kmeans_points: Algorithm 1's K-Means is fitted to at most this many of an object's pixels
            (an evenly strided subset, as `kmeans_center`'s ``max_points``; the centres move by
            a fraction of a pixel).
    """

    def __init__(
        self,
        estimator: str = "surface",
        *,
        zeta: float = DEFAULT_ZETA,
        min_pixels: int = 20,
        max_depth: float = 10.0,
        voxel_size: float = 0.02,
        max_voxels: int = 4000,
        trim: float = 0.02,
        moved_threshold: float | None = 0.5,
        random_state: int = 0,
        n_init: int = 1,
        max_view_points: int = 1500,
        kmeans_points: int = 500,
    ):
        if estimator not in ESTIMATORS:
            raise BadInput(f"unknown estimator {estimator!r}; choose one of {', '.join(ESTIMATORS)}")
        self.estimator = estimator
        self.zeta = float(zeta)
        self.min_pixels = int(min_pixels)
        self.max_depth = float(max_depth)
        self.voxel_size = float(voxel_size)
        self.max_voxels = int(max_voxels)
        self.trim = float(trim)
        self.moved_threshold = None if moved_threshold is None else float(moved_threshold)
        self.random_state = int(random_state)
        self.n_init = int(n_init)
        self.max_view_points = max(1, int(max_view_points))
        self.kmeans_points = max(2, int(kmeans_points))
        self._entries: dict[int, ObjectEntry] = {}
        self._surfaces: dict[int, SurfaceVoxels] = {}
        self._stale: set[int] = set()  # entries whose surface estimate awaits its robust box (`_refresh`)
        self._rays = None

    # --- queries -----------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self._entries)

    def __iter__(self):
        return iter(self.entries())

    def __contains__(self, name: str) -> bool:
        return self.find(name) is not None

    def entries(self) -> list[ObjectEntry]:
        """All entries, sorted by id."""
        self._refresh()
        return [self._entries[k] for k in sorted(self._entries)]

    def get(self, object_id: int) -> ObjectEntry | None:
        """The entry of a segmentation id, or ``None``."""
        self._refresh()
        return self._entries.get(int(object_id))

    def _refresh(self) -> None:
        """Bring the surface estimates of the entries changed since the last read up to date.

        An update merges an object's surface points at once but leaves the robust box of its
        voxel set (the ``position_surface`` and ``size``) to the first read after it: an object
        seen in several views before anyone asks costs one box, not one per view. Every query
        goes through here, so a reader never sees a stale entry.
        """
        if not self._stale:
            return
        for oid in sorted(self._stale):
            e, surf = self._entries.get(oid), self._surfaces.get(oid)
            if e is None or surf is None:
                continue
            centre, size = surf.robust_box(self.trim)
            e.position_surface = tuple(float(v) for v in centre)
            e.size = tuple(float(v) for v in size)
            if self.estimator == "surface":
                e.position = e.position_surface
        self._stale.clear()

    def find(self, name: str) -> ObjectEntry | None:
        """The entry named ``name`` (names are unique in the cafe), or ``None``."""
        for e in self.entries():
            if e.name == name:
                return e
        return None

    def by_category(self, category: str) -> list[ObjectEntry]:
        """Entries of one category, sorted by id."""
        return [e for e in self.entries() if e.category == category]

    def forget(self, name: str) -> bool:
        """Drop the entry `name` (the robot looked where it was and it is gone); returns whether it was there."""
        e = self.find(name)
        if e is None:
            return False
        self._entries.pop(e.id, None)
        self._surfaces.pop(e.id, None)
        return True

    def clear(self) -> None:
        """Forget everything (single-round EQA empties memory before each question)."""
        self._entries.clear()
        self._surfaces.clear()
        self._stale.clear()

    def object_table(self, decimals: int = 2) -> str:
        """A plain-text table ``id name category x y z`` (one object a line) for prompts."""
        rows = [("id", "name", "category", "x", "y", "z")]
        for e in self.entries():
            rows.append((str(e.id), e.name, e.category, *(f"{v:.{decimals}f}" for v in e.position)))
        widths = [max(len(r[c]) for r in rows) for c in range(6)]
        lines = ["  ".join(r[c].rjust(widths[c]) if c >= 3 else r[c].ljust(widths[c]) for c in range(6)).rstrip()
                 for r in rows]
        return "\n".join(lines)

    # --- update ------------------------------------------------------------------------

    def update(self, obs: Observation, labeler) -> list[int]:
        """Merge one view into the memory.

        Args:
            obs: an `Observation`; views without ``segmentation`` change nothing.
            labeler: ``labeler(object_id) -> (name, category)`` or ``None`` to ignore that id
                (the world's semantic sensor); a mapping ``{id: (name, category)}`` works too.

        Returns:
            The ids whose entries were created or updated, sorted.
        """
        if obs.segmentation is None:
            return []
        seg, depth = np.asarray(obs.segmentation), np.asarray(obs.depth, dtype=float)
        if seg.shape != depth.shape:
            raise BadInput(f"segmentation shape {seg.shape} differs from depth shape {depth.shape}")
        valid = valid_depth_mask(depth, self.max_depth)
        M = camera_to_world_matrix(obs)
        g = self._view_groups(seg, valid, labeler)
        if g is None:
            return []
        oids, labs, lin, sizes, pv, vsizes = g
        H, W = depth.shape
        K = obs.intrinsics
        # the surface points: at most max_view_points of each object's valid pixels, evenly strided
        # (only those pixels are moved into the world: one transform per view, not one per object)
        take = strided_take_k(vsizes.astype(np.int64), self.max_view_points)
        sub = pv[take]
        ssizes = np.minimum(vsizes, self.max_view_points)
        key = (H, W, K.fx, K.fy, K.cx, K.cy)
        if self._rays is None or self._rays[0] != key:
            jj, ii = np.mgrid[0:H, 0:W]
            self._rays = (key, np.stack([(ii - K.cx) / K.fx, (jj - K.cy) / K.fy, np.ones((H, W))],
                                        axis=-1).reshape(-1, 3))
        dflat = depth.reshape(-1)
        P = ray_points(self._rays[1], dflat, sub) @ M[:3, :3].T + M[:3, 3]
        finite = finite_groups(P, ssizes.astype(np.int64))
        if not finite.all():
            gs = np.repeat(np.arange(len(oids)), ssizes)  # drop the objects with a non-finite point (and redo the grouping's arrays)
            keep_o = np.flatnonzero(finite)
            if len(keep_o) == 0:
                return []
            P = P[finite[gs]]
            lin = lin[np.repeat(finite, sizes)]
            pv = pv[np.repeat(finite, vsizes)]
            oids, labs = [oids[k] for k in keep_o], [labs[k] for k in keep_o]
            sizes, vsizes, ssizes = sizes[keep_o], vsizes[keep_o], ssizes[keep_o]
        G = len(oids)
        # Algorithm 1 on each object's pixels (as (i, j) = (column, row)); the batched K-Means sees at
        # most kmeans_points of them, evenly strided: taken here, before the pixels become coordinates
        # (the same subset `kmeans_centers_concat` would take, so it takes none)
        if self.n_init == 1:
            klin = lin[strided_take_k(sizes.astype(np.int64), self.kmeans_points)]
            centres = kmeans_centers_concat(np.stack([klin % W, klin // W], axis=1),
                                            np.minimum(sizes, self.kmeans_points), self.zeta,
                                            random_state=self.random_state, max_points=self.kmeans_points)
        else:
            pix = np.stack([lin % W, lin // W], axis=1)
            centres = np.array(self._centres(np.split(pix, np.cumsum(sizes)[:-1])))
        # the valid pixel nearest the centre (the first of equals, as np.argmin)
        first, ni, nj = _nearest_valid(pv, vsizes, centres, W, seg.reshape(-1), valid.reshape(-1),
                                       np.asarray(oids))
        on = (np.abs(ni - centres[:, 0]) <= 0.5) & (np.abs(nj - centres[:, 1]) <= 0.5)
        i = np.where(on, centres[:, 0], ni)
        j = np.where(on, centres[:, 1], nj)
        d = dflat[pv[first]].astype(float)
        paper = pixel_to_camera(i, j, d, K) @ M[:3, :3].T + M[:3, 3]
        ok = np.all(np.isfinite(paper), axis=1)
        if not ok.all():
            P = P[np.repeat(ok, ssizes)]
            keep_o = np.flatnonzero(ok).tolist()
            oids, labs, paper, ssizes = [oids[k] for k in keep_o], [labs[k] for k in keep_o], paper[ok], ssizes[ok]
        self._merge_view(oids, labs, paper, P, ssizes, int(obs.frame))
        return sorted(oids)

    def _view_groups(self, seg: np.ndarray, valid: np.ndarray, labeler):
        """The objects of one view worth an update, with their pixels grouped in one sort.

        Returns ``None`` when there are none, else ``(ids, labels, lin, sizes, pv, vsizes)``: the
        object ids (ascending) and their ``(name, category)``, every pixel of each object as a
        linear index (row-major within the object, objects one after the other) and the group
        sizes, the same for the valid-depth pixels only. An object needs ``min_pixels`` pixels and
        as many valid ones, and a label.
        """
        flat = seg.reshape(-1)
        vflat = valid.reshape(-1)
        if flat.size == 0:
            return None
        lo, hi = int(flat.min()), int(flat.max())
        if hi < 0:
            return None
        small = lo >= -1 and hi < 1 << 20  # segmentation ids: small non-negative integers (and -1)
        if small:
            total, nvalid = id_counts(flat, vflat, hi)
            cand = np.flatnonzero((total >= self.min_pixels) & (nvalid >= self.min_pixels))
            offset = None
        else:  # arbitrary ids: the same through np.unique
            u, inv = np.unique(flat, return_inverse=True)
            total = np.bincount(inv, minlength=len(u))
            nvalid = np.bincount(inv[vflat], minlength=len(u))
            good = (u != NO_OBJECT) & (total >= self.min_pixels) & (nvalid >= self.min_pixels)
            cand, offset = np.flatnonzero(good), u
        oids, labs, picked = [], [], []
        for c in cand.tolist():
            oid = int(c) if offset is None else int(offset[c])
            lab = _label(labeler, oid)
            if lab is not None:
                oids.append(oid)
                labs.append(lab)
                picked.append(c)
        if not oids:
            return None
        sizes, vsizes = total[picked], nvalid[picked]  # every pixel of a chosen id is in `lin`
        if small:  # one compiled pass groups the chosen ids' pixels (a stable counting sort by id)
            slot = np.full(hi + 2, -1, dtype=np.int64)
            slot[np.asarray(oids, dtype=np.int64) + 1] = np.arange(len(oids))
            lin, pv = group_pixels(flat, vflat, slot, sizes.astype(np.int64), vsizes.astype(np.int64))
        else:
            ids = np.asarray(oids, dtype=flat.dtype)
            lin = np.flatnonzero(np.isin(flat, ids))
            lin = lin[np.argsort(flat[lin], kind="stable")]
            pv = lin[vflat[lin]]
        return oids, labs, lin, sizes, pv, vsizes

    def _merge_all(self, ready: list, frame: int) -> None:
        """Merge ``(id, label, paper estimate, surface points)`` items of one view (`_merge_view`)."""
        if not ready:
            return
        self._merge_view([r[0] for r in ready], [r[1] for r in ready], np.array([r[2] for r in ready]),
                         np.concatenate([r[3] for r in ready]), np.array([len(r[3]) for r in ready]), frame)

    def _merge_view(self, oids: list, labs: list, paper: np.ndarray, P: np.ndarray, sizes: np.ndarray,
                    frame: int) -> None:
        """Merge every object of one view (object ``k``: ``sizes[k]`` rows of ``P``, one after the other):
        the moved test and the binning of the surface points done for all objects together, then each
        object's voxel set takes its part."""
        G = len(oids)
        if G == 0:
            return
        P = np.ascontiguousarray(P, dtype=float)
        sizes = np.asarray(sizes, dtype=np.int64)
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        surfs = [self._surfaces.get(oid) for oid in oids]
        moved = self._moved_all(surfs, P, starts, sizes)
        sets = []
        for k, oid in enumerate(oids):
            surf, old = surfs[k], self._entries.get(oid)
            if moved[k]:
                surf, old = None, None
            if surf is None:
                surf = self._surfaces[oid] = SurfaceVoxels(self.voxel_size, self.max_voxels)
            sets.append((surf, old))
        # every object's points binned at its set's voxel edge, in one compiled pass (the keys sorted
        # within each object, the sums in `np.add.reduceat`'s order: `kernels.bin_groups`)
        uk, ug, rows = bin_groups(P, starts, sizes, np.array([s.voxel for s, _ in sets]))
        bounds = np.searchsorted(ug, np.arange(G + 1)).tolist()
        # the paper estimates' running means, for all objects together (`_set_entry`'s arithmetic per row)
        means = self._paper_means([old for _, old in sets], paper)
        for k, (surf, old) in enumerate(sets):
            a, b = bounds[k], bounds[k + 1]
            surf.add_rows(uk[a:b], rows[a:b])
            self._set_entry(oids[k], labs[k], None, surf, old, frame, paper_t=means[k])

    @staticmethod
    def _paper_means(olds: list, paper: np.ndarray) -> list:
        """Per object, ``tuple((old.position_paper * n + paper[k]) / (n + 1))`` with ``n`` its earlier
        views (``paper[k]`` itself for a new entry): the same float operations row by row."""
        paper = np.asarray(paper, dtype=float)
        has = [k for k, o in enumerate(olds) if o is not None]
        if not has:
            return [tuple(r) for r in paper.tolist()]
        out = paper.copy()
        n = np.array([olds[k].observations for k in has], dtype=np.int64)[:, None]
        prev = np.array([olds[k].position_paper for k in has], dtype=float)
        out[has] = (prev * n + paper[has]) / (n + 1)
        return [tuple(r) for r in out.tolist()]

    def _moved_all(self, surfs: list, P: np.ndarray, starts: np.ndarray, sizes: np.ndarray) -> np.ndarray:
        """`_moved` for every object of a view at once (``P``: their points, object ``k`` has ``sizes[k]``
        rows from ``starts[k]``)."""
        G = len(sizes)
        moved = np.zeros(G, dtype=bool)
        if self.moved_threshold is None:
            return moved
        known = [k for k, s in enumerate(surfs) if s is not None and len(s)]
        if not known:
            return moved
        ends = (starts + sizes).tolist()
        px, py = np.ascontiguousarray(P[:, 0]), np.ascontiguousarray(P[:, 1])
        # certainly not moved (a point near an earlier box centre that still lies inside the trimmed
        # extent): no box needed now, the next read computes it
        known = [k for k in known if not surfs[k].surely_near(px[starts[k]:ends[k]], py[starts[k]:ends[k]],
                                                              self.moved_threshold, self.trim)]
        if not known:
            return moved
        lo = np.empty((len(known), 2))
        hi = np.empty((len(known), 2))
        for t, k in enumerate(known):
            centre, size = surfs[k].robust_box(self.trim)
            lo[t] = centre[:2] - size[:2] / 2 - self.moved_threshold
            hi[t] = centre[:2] + size[:2] / 2 + self.moved_threshold
        # only the points of the objects still in question (the shortcut settled the others)
        hit = box_hits(px, py, starts, sizes, np.asarray(known, dtype=np.int64), lo, hi)
        moved[known] = ~hit
        return moved

    def _centres(self, pixel_sets: list) -> list[tuple[float, float]]:
        """Algorithm 1 for all the view's objects together (`kmeans_centers_batch`), or one by one
        with scikit-learn when ``n_init != 1``."""
        if self.n_init == 1:
            return kmeans_centers_batch(pixel_sets, self.zeta, random_state=self.random_state,
                                        max_points=self.kmeans_points)
        return [kmeans_center(p, self.zeta, random_state=self.random_state, n_init=self.n_init,
                              max_points=self.kmeans_points) for p in pixel_sets]

    def _merge(self, oid: int, lab: tuple[str, str], paper: np.ndarray, pts: np.ndarray, frame: int) -> None:
        """Merge one object's view (its paper estimate and surface points)."""
        self._merge_all([(oid, lab, paper, pts)], frame)

    def _set_entry(self, oid: int, lab, paper: np.ndarray | None, surf: SurfaceVoxels, old, frame: int,
                   paper_t: tuple | None = None) -> None:
        """The entry after one more view: the paper's estimate now, the surface estimate at the next
        read (`_refresh`; until then it keeps the previous one). ``paper_t``: the new mean of the paper
        estimates when already computed (`_paper_means`), else from ``paper``."""
        self._stale.add(oid)
        if old is None:
            n, surface_t, size_t = 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        else:  # the surface estimate and size stay the previous entry's (tuples of floats) until `_refresh`
            n, surface_t, size_t = old.observations, old.position_surface, old.size
        if paper_t is None:
            paper_t = self._paper_means([old], np.asarray(paper, dtype=float).reshape(1, 3))[0]
        self._entries[oid] = ObjectEntry(
            id=oid, name=lab[0], category=lab[1],
            position=surface_t if self.estimator == "surface" else paper_t,
            position_paper=paper_t, position_surface=surface_t,
            size=size_t, observations=n + 1,
            last_seen=max(frame, -1 if old is None else old.last_seen),
        )

    def _moved(self, surf: SurfaceVoxels, pts: np.ndarray) -> bool:
        """Whether all of a view's points lie off the remembered extent by > ``moved_threshold``."""
        if self.moved_threshold is None or len(surf) == 0:
            return False
        centre, size = surf.robust_box(self.trim)
        lo = centre[:2] - size[:2] / 2 - self.moved_threshold
        hi = centre[:2] + size[:2] / 2 + self.moved_threshold
        inside = np.all((pts[:, :2] >= lo) & (pts[:, :2] <= hi), axis=1)
        return not bool(inside.any())

    # --- persistence -------------------------------------------------------------------

    def config(self) -> dict:
        """The constructor arguments, for saving."""
        return {"estimator": self.estimator, "zeta": self.zeta, "min_pixels": self.min_pixels,
                "max_depth": self.max_depth, "voxel_size": self.voxel_size, "max_voxels": self.max_voxels,
                "trim": self.trim, "moved_threshold": self.moved_threshold,
                "random_state": self.random_state, "n_init": self.n_init,
                "max_view_points": self.max_view_points, "kmeans_points": self.kmeans_points}

    def to_dict(self) -> dict:
        """JSON-ready ``{"format", "version", "config", "objects"}`` (surface points excluded)."""
        return {"format": ELM_FORMAT, "version": ELM_VERSION, "config": self.config(),
                "objects": [e.to_dict() for e in self.entries()]}

    @classmethod
    def from_dict(cls, d: Mapping, source: str = "language memory") -> "EnvironmentalLanguageMemory":
        """Rebuild from `to_dict` output; raises `BadInput` naming ``source`` when malformed."""
        try:
            if d.get("format") != ELM_FORMAT or int(d.get("version", -1)) != ELM_VERSION:
                raise ValueError(f"expected format {ELM_FORMAT!r} version {ELM_VERSION}")
            mem = cls(**d["config"])
            for item in d["objects"]:
                e = ObjectEntry.from_dict(item)
                mem._entries[e.id] = e
        except BadInput:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise BadInput(f"{source}: not a valid language memory ({type(exc).__name__}: {exc})") from None
        return mem

    def save(self, path) -> Path:
        """Write `to_dict` as JSON to ``path``."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        return path

    @classmethod
    def load(cls, path) -> "EnvironmentalLanguageMemory":
        """Read a file written by `save`; a missing or corrupt file raises `BadInput`."""
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise BadInput(f"language memory file not found: {path}") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise BadInput(f"cannot read language memory {path}: {exc}") from None
        if not isinstance(data, dict):
            raise BadInput(f"{path}: not a valid language memory (top level is not an object)")
        return cls.from_dict(data, source=str(path))

    def surface_arrays(self) -> dict[str, np.ndarray]:
        """Every object's surface voxels as flat arrays (for ``np.savez``)."""
        ids = sorted(self._surfaces)
        parts = [self._surfaces[i] for i in ids]
        return {
            "ids": np.asarray(ids, dtype=np.int64),
            "voxel": np.asarray([p.voxel for p in parts], dtype=float),
            "lengths": np.asarray([len(p) for p in parts], dtype=np.int64),
            "sums": np.concatenate([p.sums for p in parts]) if parts else np.zeros((0, 3)),
            "counts": np.concatenate([p.counts for p in parts]) if parts else np.zeros(0),
        }

    def load_surface_arrays(self, arrays: Mapping[str, np.ndarray]) -> None:
        """Restore what `surface_arrays` returned (entries without surface data start afresh)."""
        ids, voxel, lengths = arrays["ids"], arrays["voxel"], arrays["lengths"]
        sums, counts = arrays["sums"], arrays["counts"]
        n = int(np.sum(lengths))
        if not (len(ids) == len(voxel) == len(lengths)) or n != len(sums) or len(sums) != len(counts):
            raise ValueError("inconsistent surface arrays")
        offsets = np.concatenate([[0], np.cumsum(lengths)])
        self._surfaces = {}
        for k, oid in enumerate(ids.tolist()):
            a, b = int(offsets[k]), int(offsets[k + 1])
            self._surfaces[int(oid)] = SurfaceVoxels.from_arrays(
                float(voxel[k]), self.max_voxels, sums[a:b], counts[a:b])
