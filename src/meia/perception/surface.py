"""A bounded voxel set of one object's surface points, accumulated over views.

Used by the language memory's surface estimator: each voxel keeps the sum and count of
the points that fell in it, so its centroid is a running mean; every voxel weighs the
same in the robust extent, so a close view with many pixels does not outweigh a far one.
"""

from __future__ import annotations

import numpy as np

from meia.perception.kernels import merge_voxels, rebin_voxels, surely_near_counts, trimmed_quantiles

_OFFSET = 1 << 20  # voxel indices in [-2^20, 2^20) per axis fit 21 bits each
_MASK = (1 << 21) - 1
_SENTINEL = np.iinfo(np.int64).max  # above every key (keys use 63 bits)


def _keys(points: np.ndarray, voxel: float) -> np.ndarray:
    """One int64 key per point: its voxel's (ix, iy, iz) packed into 63 bits."""
    idx = np.floor(points / voxel).astype(np.int64) + _OFFSET
    idx = np.clip(idx, 0, _MASK)
    return (idx[:, 0] << 42) | (idx[:, 1] << 21) | idx[:, 2]


def _merge(keys: np.ndarray, sums: np.ndarray, counts: np.ndarray):
    """Combine rows with equal keys: sums and counts add."""
    uniq, inv = np.unique(keys, return_inverse=True)
    n = len(uniq)
    out_sums = np.stack([np.bincount(inv, weights=sums[:, c], minlength=n) for c in range(3)], axis=1)
    out_counts = np.bincount(inv, weights=counts, minlength=n)
    return uniq, out_sums, out_counts


class SurfaceVoxels:
    """Surface points of one object hashed into voxels, at most ``max_voxels`` of them.

    Args:
        voxel: voxel edge in metres. When a merge would leave more than ``max_voxels``
            voxels the edge is doubled (and points re-hashed) until it does not.
        max_voxels: the bound on the number of voxels (memory and time per update).
    """

    def __init__(self, voxel: float, max_voxels: int = 4000):
        if not voxel > 0:
            raise ValueError(f"voxel must be > 0, got {voxel}")
        self.voxel = float(voxel)
        self.max_voxels = max(8, int(max_voxels))
        # sorted keys followed by one sentinel above every key (a lookup past the end needs no bound
        # check); each voxel's (sum x, sum y, sum z, count) in one row (one gather, add and insert)
        self._k = np.full(1, _SENTINEL, dtype=np.int64)
        self._d = np.zeros((0, 4))
        self._box = None  # (trim, centre, size) of the last robust_box, until the next add
        self._hint = None  # the centre of the last robust_box computed (kept across adds; see `surely_near`)

    @property
    def keys(self) -> np.ndarray:
        """``(K,)`` sorted int64 voxel keys."""
        return self._k[:-1]

    @property
    def sums(self) -> np.ndarray:
        """``(K, 3)`` sums of the points of each voxel."""
        return self._d[:, :3]

    @property
    def counts(self) -> np.ndarray:
        """``(K,)`` number of points of each voxel (float)."""
        return self._d[:, 3]

    def _set(self, keys: np.ndarray, sums: np.ndarray, counts: np.ndarray) -> None:
        self._k = np.append(np.asarray(keys, dtype=np.int64), np.int64(_SENTINEL))
        d = np.empty((len(counts), 4))
        d[:, :3], d[:, 3] = sums, counts
        self._d = d

    def __len__(self) -> int:
        return len(self._k) - 1

    @classmethod
    def from_arrays(cls, voxel: float, max_voxels: int, sums: np.ndarray, counts: np.ndarray) -> "SurfaceVoxels":
        """Rebuild from saved per-voxel ``sums`` (K, 3) and ``counts`` (K,)."""
        s = cls(voxel, max_voxels)
        sums = np.asarray(sums, dtype=float).reshape(-1, 3)
        counts = np.asarray(counts, dtype=float).reshape(-1)
        if len(sums) != len(counts) or np.any(counts <= 0) or not np.all(np.isfinite(sums)):
            raise ValueError("surface voxel arrays are inconsistent")
        if len(counts):
            keys = _keys(sums / counts[:, None], s.voxel)
            order = np.argsort(keys, kind="stable")
            s._set(keys[order], sums[order], counts[order])
        return s

    def centroids(self) -> np.ndarray:
        """``(K, 3)`` mean point of every voxel."""
        return self.sums / self.counts[:, None]

    def add(self, points: np.ndarray) -> None:
        """Add ``(N, 3)`` finite world points."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(points) == 0:
            return
        uk, sums, counts = _merge(_keys(points, self.voxel), points, np.ones(len(points)))
        self.add_voxels(uk, sums, counts)

    def add_voxels(self, uk: np.ndarray, sums: np.ndarray, counts: np.ndarray) -> None:
        """Add points already binned at this set's voxel size: sorted unique keys ``uk`` (K,), the
        sums (K, 3) and counts (K,) of their points (what `add` computes; `kernels.bin_groups` bins
        many objects' points at once)."""
        if len(uk) == 0:
            return
        rows = np.empty((len(uk), 4))
        rows[:, :3], rows[:, 3] = sums, counts
        self.add_rows(uk, rows)

    def add_rows(self, uk: np.ndarray, rows: np.ndarray) -> None:
        """`add_voxels` with the sums and counts as one ``(K, 4)`` array ``(sum x, sum y, sum z, count)``."""
        if len(uk) == 0:
            return
        self._box = None
        # the voxel set is kept sorted by key: known voxels add in place, new ones are inserted
        # (`kernels.merge_voxels`: one compiled walk; the additions are the same float additions)
        self._k, self._d = merge_voxels(self._k, self._d, np.ascontiguousarray(uk, dtype=np.int64),
                                        np.ascontiguousarray(rows, dtype=float))
        while len(self._d) > self.max_voxels:  # re-hashed at twice the edge (`kernels.rebin_voxels`: what
            self.voxel *= 2.0                    # `_merge(_keys(centroids, voxel), sums, counts)` gives)
            self._k, self._d = rebin_voxels(self._d, self.voxel)

    def robust_box(self, trim: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
        """Centre and size of the trimmed axis-aligned extent of the voxel centroids.

        Args:
            trim: fraction of voxels ignored at each end of each axis (0 gives the full box).

        Returns:
            ``(centre (3,), size (3,))``; both zero when the set is empty. Computed once per
            state of the set (the language memory asks for it twice per view: to check whether
            the object moved, and for its new estimate).
        """
        if len(self._d) == 0:
            return np.zeros(3), np.zeros(3)
        t = min(max(float(trim), 0.0), 0.49)
        if self._box is not None and self._box[0] == t:
            return self._box[1].copy(), self._box[2].copy()
        if len(self._d) >= 2:  # the centroids and their order statistics in one compiled pass
            lo, hi = trimmed_quantiles(self._d, t, 1.0 - t)
        else:
            lo, hi = _quantiles(self.centroids(), t)
        centre, size = (lo + hi) / 2.0, hi - lo
        self._box = (t, centre, size)
        self._hint = centre
        return centre.copy(), size.copy()

    def surely_near(self, x: np.ndarray, y: np.ndarray, margin: float, trim: float = 0.02) -> bool:
        """Whether some of the points ``(x, y)`` (two (N,) arrays) certainly lies inside the horizontal
        `robust_box` grown by ``margin`` on every side, decided without computing that box.

        The point ``c`` nearest the centre of an earlier box (``m``, the likeliest to lie inside)
        is tested against the current voxels: when on an axis at least ``f + 2`` centroids lie at
        or below ``c + r`` and at least ``n - f_hi`` at or above ``c - r`` (``f``, ``f_hi``: the
        floor ranks of the trimmed quantiles; ``r``: ``margin`` less 1 micrometre for rounding),
        the lower trimmed quantile is at most ``c + r`` and the upper at least ``c - r``, so ``c``
        is inside the box grown by ``margin`` on that axis. Two counts per axis instead of a
        partition. Whenever some point lies within ``r`` of ``m`` and ``m`` between those order
        statistics (the test this one widens), it holds. ``False`` means "not certain" (the caller
        computes the box), never "outside".
        """
        if self._box is not None or self._hint is None or len(self._d) < 2 or len(x) == 0:
            return False
        m0, m1 = float(self._hint[0]), float(self._hint[1])
        r = margin - 1e-6
        n = len(self._d)
        t = min(max(float(trim), 0.0), 0.49)
        need_below = int(np.floor(t * (n - 1))) + 2
        need_above = n - int(np.floor((1.0 - t) * (n - 1)))
        # the centroids' coordinates as `centroids` computes them (sum / count), counted in one pass
        return bool(surely_near_counts(np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(y, dtype=float),
                                       m0, m1, r, self._d, need_below, need_above))


def _quantiles(c: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """``np.quantile(c, [t, 1 - t], axis=0)`` (linear interpolation): one partition per axis, of a
    contiguous column (the same order statistics as partitioning ``c`` along axis 0, faster)."""
    n = len(c)
    if n == 1:
        return c[0].copy(), c[0].copy()
    out = []
    kth = set()
    for q in (t, 1.0 - t):
        pos = q * (n - 1)
        f = int(np.floor(pos))
        kth.update({f, min(f + 1, n - 1)})
        out.append((pos, f))
    kth = sorted(kth)
    part = np.empty((len(kth), c.shape[1]))
    for a in range(c.shape[1]):
        part[:, a] = np.partition(np.ascontiguousarray(c[:, a]), kth)[kth]
    row = {k: r for r, k in enumerate(kth)}
    res = []
    for pos, f in out:
        g = pos - f
        a = part[row[f]]
        b = part[row[min(f + 1, n - 1)]]
        res.append(a + (b - a) * g if g > 0 else a.copy())
    return res[0], res[1]
