"""A bounded voxel set of one object's surface points, accumulated over views.

Used by the language memory's surface estimator: each voxel keeps the sum and count of
the points that fell in it, so its centroid is a running mean; every voxel weighs the
same in the robust extent, so a close view with many pixels does not outweigh a far one.
"""

from __future__ import annotations

import numpy as np

_OFFSET = 1 << 20  # voxel indices in [-2^20, 2^20) per axis fit 21 bits each
_MASK = (1 << 21) - 1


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
        self.keys = np.zeros(0, dtype=np.int64)
        self.sums = np.zeros((0, 3))
        self.counts = np.zeros(0)

    def __len__(self) -> int:
        return len(self.keys)

    @classmethod
    def from_arrays(cls, voxel: float, max_voxels: int, sums: np.ndarray, counts: np.ndarray) -> "SurfaceVoxels":
        """Rebuild from saved per-voxel ``sums`` (K, 3) and ``counts`` (K,)."""
        s = cls(voxel, max_voxels)
        sums = np.asarray(sums, dtype=float).reshape(-1, 3)
        counts = np.asarray(counts, dtype=float).reshape(-1)
        if len(sums) != len(counts) or np.any(counts <= 0) or not np.all(np.isfinite(sums)):
            raise ValueError("surface voxel arrays are inconsistent")
        s.sums, s.counts = sums, counts
        s.keys = _keys(sums / counts[:, None], s.voxel) if len(counts) else np.zeros(0, dtype=np.int64)
        return s

    def centroids(self) -> np.ndarray:
        """``(K, 3)`` mean point of every voxel."""
        return self.sums / self.counts[:, None]

    def add(self, points: np.ndarray) -> None:
        """Add ``(N, 3)`` finite world points."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(points) == 0:
            return
        keys = np.concatenate([self.keys, _keys(points, self.voxel)])
        sums = np.concatenate([self.sums, points])
        counts = np.concatenate([self.counts, np.ones(len(points))])
        self.keys, self.sums, self.counts = _merge(keys, sums, counts)
        while len(self.keys) > self.max_voxels:
            self.voxel *= 2.0
            self.keys, self.sums, self.counts = _merge(_keys(self.centroids(), self.voxel), self.sums, self.counts)

    def robust_box(self, trim: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
        """Centre and size of the trimmed axis-aligned extent of the voxel centroids.

        Args:
            trim: fraction of voxels ignored at each end of each axis (0 gives the full box).

        Returns:
            ``(centre (3,), size (3,))``; both zero when the set is empty.
        """
        if len(self.keys) == 0:
            return np.zeros(3), np.zeros(3)
        c = self.centroids()
        t = min(max(float(trim), 0.0), 0.49)
        lo, hi = np.quantile(c, [t, 1.0 - t], axis=0)
        return (lo + hi) / 2.0, hi - lo
