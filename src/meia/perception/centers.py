"""Algorithm 1 of the paper: the pixel centre of an object from its segmentation pixels.

K-Means with two clusters is fitted to the object's pixel coordinates ``(i, j)``
(column, row). When the two cluster centres are more than ``zeta`` pixels apart the
object is taken to be split in the image (two visible parts, or a part of another
object in between) and the first centre ``cluster_centers_[0]`` is the answer;
otherwise the mean of the two centres is.
"""

from __future__ import annotations

import numpy as np

from meia.errors import BadInput
from meia.perception.rows import take_rows
from meia.sim.types import NO_OBJECT

DEFAULT_ZETA = 20.0
"""Default threshold of Algorithm 1, in pixels (for 320x240 images)."""

_THREADPOOLS = None


def _one_thread():
    """A context limiting OpenMP to one thread during a K-Means fit.

    Two-cluster K-Means on a few thousand points is fastest single-threaded; scikit-learn's
    OpenMP threads spin-wait and take tens of milliseconds per fit when the cores are busy.
    The controller (library discovery is slow) is built once, after scikit-learn is loaded.
    """
    global _THREADPOOLS
    if _THREADPOOLS is None:
        from threadpoolctl import ThreadpoolController

        _THREADPOOLS = ThreadpoolController()
    return _THREADPOOLS.limit(limits=1, user_api="openmp")


def kmeans_center(
    pixels,
    zeta: float = DEFAULT_ZETA,
    *,
    random_state: int = 0,
    n_init: int = 1,
    max_points: int | None = 4000,
    backend: str = "numpy",
) -> tuple[float, float]:
    """Algorithm 1 on one object's pixel coordinates.

    Args:
        pixels: ``(N, 2)`` pixel coordinates ``(i, j)`` (column, row) of the object, N >= 1.
        zeta: the distance threshold between the two K-Means centres, in pixels. Above
            it the first centre is returned, otherwise the mean of both.
        random_state: seed of the K-Means initialisation (fixed: same input, same centre).
        n_init: number of K-Means initialisations (scikit-learn's ``n_init``).
        max_points: when the object has more pixels than this, K-Means is fitted to an
            evenly strided subset of this many (a speed bound for large objects; the
            centres barely move). ``None`` uses every pixel.
        backend: ``numpy`` (`two_means`, scikit-learn's algorithm without its per-call overhead)
            or ``sklearn`` (`sklearn.cluster.KMeans`; always used when ``n_init != 1``).

    Returns:
        ``(i, j)`` as floats. With fewer than two distinct pixels the (first) pixel itself.

    Raises:
        BadInput: ``pixels`` is empty or not ``(N, 2)``.
    """
    C = np.asarray(pixels, dtype=float)
    if C.ndim != 2 or C.shape[1] != 2 or len(C) == 0:
        raise BadInput(f"pixels must be a non-empty (N, 2) array of (i, j), got shape {C.shape}")
    if np.all(C == C[0]):
        return float(C[0, 0]), float(C[0, 1])
    if max_points is not None and len(C) > max_points:
        idx = np.linspace(0, len(C) - 1, int(max_points)).astype(np.int64)
        C = C[idx]
        if np.all(C == C[0]):  # pragma: no cover - needs a pathological ordering
            return float(C[0, 0]), float(C[0, 1])
    if backend == "sklearn" or n_init != 1:
        from sklearn.cluster import KMeans

        clf = KMeans(n_clusters=2, random_state=random_state, n_init=n_init)
        with _one_thread():
            cluster = clf.fit(C).cluster_centers_
    elif backend == "numpy":
        cluster = two_means(C, random_state)
    else:
        raise BadInput(f"unknown K-Means backend {backend!r}; use 'numpy' or 'sklearn'")
    d = float(np.sqrt(np.sum((cluster[0] - cluster[1]) ** 2)))
    c = cluster[0] if d > zeta else (cluster[0] + cluster[1]) / 2.0
    return float(c[0]), float(c[1])


_DRAWS: dict[int, np.ndarray] = {}


def _draws(seed: int) -> np.ndarray:
    """The first three doubles of ``RandomState(seed)`` (seeding one costs ~1 ms; the draws never change)."""
    if seed not in _DRAWS:
        _DRAWS[seed] = np.random.RandomState(seed).random_sample(3)
    return _DRAWS[seed]


def two_means(X: np.ndarray, random_state: int = 0, max_iter: int = 300, tol: float = 1e-4) -> np.ndarray:
    """Two-cluster K-Means as scikit-learn's ``KMeans(n_clusters=2, n_init=1, random_state=...)`` computes
    it (data centred, greedy k-means++ seeding with 2 local trials drawn from the same
    ``RandomState`` calls, Lloyd iterations until the labels stop changing or the centre shift is
    under ``tol`` x the mean variance), in plain NumPy: a few dozen microseconds where a
    scikit-learn fit costs milliseconds of per-call overhead. Returns the ``(2, 2)`` centres.

    `tests/perception/test_centers.py` checks it against scikit-learn on recorded views.
    """
    X = np.asarray(X, dtype=float)
    mean = X.mean(axis=0)
    X = X - mean
    n = len(X)
    tol_abs = float(np.mean(np.var(X, axis=0))) * tol
    u = _draws(random_state)  # the RandomState's first three doubles: choice, then uniform(size=2)
    weights = np.ones(n)
    cdf = (weights / weights.sum()).cumsum()
    cdf /= cdf[-1]
    first = int(cdf.searchsorted(u[0], side="right"))
    sq = np.einsum("ij,ij->i", X, X)
    d0 = np.maximum(sq - 2.0 * X @ X[first] + sq[first], 0.0)  # the expanded form, as scikit-learn computes it
    rand_vals = u[1:3] * float(d0 @ weights)
    cand = np.clip(np.searchsorted(np.cumsum(weights * d0), rand_vals), None, n - 1)
    dc = np.maximum(sq[None, :] - 2.0 * X[cand] @ X.T + sq[cand][:, None], 0.0)
    dc = np.minimum(d0[None, :], dc)
    centers = np.stack([X[first], X[cand[int(np.argmin(dc @ weights))]]])
    total = X.sum(axis=0)
    labels_old = None
    for _ in range(max_iter):
        c2 = np.einsum("ij,ij->i", centers, centers)
        labels = (sq - 2.0 * (X @ centers[1]) + c2[1]) < (sq - 2.0 * (X @ centers[0]) + c2[0])  # True: cluster 1
        n1 = int(labels.sum())
        new = centers.copy()
        if n1:
            s1 = labels.astype(float) @ X
            new[1] = s1 / n1
            if n1 < n:
                new[0] = (total - s1) / (n - n1)
        elif n:
            new[0] = total / n
        shift = float(np.sum((new - centers) ** 2))
        centers = new
        if labels_old is not None and np.array_equal(labels, labels_old):
            break  # strict convergence: the labels stopped changing
        if shift <= tol_abs:
            break
        labels_old = labels
    return centers + mean


def object_pixels(segmentation: np.ndarray) -> dict[int, np.ndarray]:
    """Group a segmentation image's pixels by object id.

    Args:
        segmentation: ``(H, W)`` integer ids, ``NO_OBJECT`` (-1) where there is none.

    Returns:
        ``{id: (N, 2) int array of (i, j)}`` for every id present except ``NO_OBJECT``,
        pixels in row-major order.
    """
    seg = np.asarray(segmentation)
    if seg.ndim != 2:
        raise BadInput(f"segmentation must be a 2-D (H, W) image, got shape {seg.shape}")
    flat = seg.reshape(-1)
    keep = np.flatnonzero(flat != NO_OBJECT)
    if keep.size == 0:
        return {}
    ids = flat[keep]
    order = np.argsort(ids, kind="stable")
    ids_sorted, lin = ids[order], keep[order]
    uniq, starts = np.unique(ids_sorted, return_index=True)
    ends = np.append(starts[1:], len(ids_sorted))
    width = seg.shape[1]
    out = {}
    for oid, a, b in zip(uniq.tolist(), starts.tolist(), ends.tolist()):
        rows, cols = np.divmod(lin[a:b], width)
        out[int(oid)] = np.stack([cols, rows], axis=1)
    return out


def object_centers(
    segmentation: np.ndarray,
    zeta: float = DEFAULT_ZETA,
    *,
    min_pixels: int = 10,
    random_state: int = 0,
    n_init: int = 1,
    max_points: int | None = 4000,
) -> dict[int, tuple[float, float]]:
    """Algorithm 1 for every object in a segmentation image.

    Args:
        segmentation: ``(H, W)`` integer ids, ``NO_OBJECT`` (-1) where there is none.
        zeta: Algorithm 1's threshold in pixels (see `kmeans_center`).
        min_pixels: objects covering fewer pixels are skipped (too small to locate).
        random_state, n_init, max_points: passed to `kmeans_center`.

    Returns:
        ``{object_id: (i, j)}``; empty when the image shows no object.
    """
    out = {}
    for oid, pix in object_pixels(segmentation).items():
        if len(pix) < max(1, int(min_pixels)):
            continue
        out[oid] = kmeans_center(pix, zeta, random_state=random_state, n_init=n_init, max_points=max_points)
    return out


def strided_take(sizes: np.ndarray, most: int) -> np.ndarray:
    """Indices into concatenated groups of ``sizes`` that keep at most ``most`` of each group, evenly
    strided: exactly ``np.linspace(0, n - 1, most).astype(np.int64)`` within a group of ``n > most``,
    the whole group otherwise (what the one-group-at-a-time code takes, for all groups at once)."""
    sizes = np.asarray(sizes, dtype=np.int64)
    most = int(most)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    big = sizes > most
    if not big.any():
        return np.arange(int(sizes.sum()), dtype=np.int64)
    n_out = np.where(big, most, sizes)
    g = np.repeat(np.arange(len(sizes)), n_out)
    k = np.arange(int(n_out.sum()), dtype=np.int64) - np.repeat(np.cumsum(n_out) - n_out, n_out)
    # np.linspace: k * ((n - 1) / (most - 1)), the last one exactly n - 1
    step = np.where(big, (sizes - 1) / max(most - 1, 1), 1.0)
    idx = np.where(big[g], (k * step[g]).astype(np.int64), k)
    last = big[g] & (k == most - 1)
    idx[last] = sizes[g][last] - 1
    return starts[g] + idx


def two_means_batch(groups: list, random_state: int = 0, max_iter: int = 300, tol: float = 1e-4) -> np.ndarray:
    """`two_means` for many point sets at once: ``(G, 2, 2)`` centres, one pair per set.

    The same algorithm (centring, greedy k-means++ seeding with scikit-learn's draws, Lloyd
    iterations with the same two stopping rules per set), computed with segment sums over the
    concatenated points, so a view's few dozen objects cost a handful of NumPy calls instead of
    a few dozen each. Sums run in a different order than `two_means`'s dot products, so a
    tie in the seeding can break the other way; `tests/perception/test_centers.py` checks
    how often the centres agree. Every set needs at least two distinct points.
    """
    G = len(groups)
    if G == 0:
        return np.zeros((0, 2, 2))
    sizes = np.array([len(g) for g in groups], dtype=np.int64)
    return two_means_concat(np.concatenate([np.asarray(g, dtype=float) for g in groups]), sizes, random_state,
                            max_iter, tol)


def two_means_concat(X: np.ndarray, sizes: np.ndarray, random_state: int = 0, max_iter: int = 300,
                     tol: float = 1e-4) -> np.ndarray:
    """`two_means_batch` on sets already concatenated: ``X`` (N, 2), set ``k`` has ``sizes[k]`` rows.

    Compiled (`meia.perception.kernels.two_means_sets`): per set, the centring, the seeding (its
    candidates searched in the running sum of the squared distances over all sets, as the NumPy
    batch's ``np.cumsum``) and the Lloyd iterations of `two_means`, with every sum taken in index
    order as NumPy's ``bincount`` takes it: the same centres, bit for bit, as the NumPy batch this
    replaced (checked on the 114 head views of a recorded exploration), ~15x faster.
    """
    from meia.perception.kernels import two_means_sets

    X = np.ascontiguousarray(X, dtype=float)
    sizes = np.asarray(sizes, dtype=np.int64)
    G = len(sizes)
    if G == 0:
        return np.zeros((0, 2, 2))
    if np.any(sizes < 2):
        raise BadInput("two_means_batch needs at least two points per set")
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    u = _draws(random_state)
    return two_means_sets(X, starts, sizes, float(u[0]), float(u[1]), float(u[2]), int(max_iter), float(tol))


def kmeans_centers_batch(pixel_sets: list, zeta: float = DEFAULT_ZETA, *, random_state: int = 0,
                         max_points: int | None = 4000) -> list[tuple[float, float]]:
    """Algorithm 1 for several objects of one view at once (`two_means_batch`); one ``(i, j)`` per set.

    The same rules as `kmeans_center` (subsampling of large objects, the single-pixel case,
    the ``zeta`` choice between the first centre and the mean of both).
    """
    out: list = [None] * len(pixel_sets)
    todo, data = [], []
    for k, pix in enumerate(pixel_sets):
        C = np.asarray(pix, dtype=float)
        if C.ndim != 2 or C.shape[1] != 2 or len(C) == 0:
            raise BadInput(f"pixels must be a non-empty (N, 2) array of (i, j), got shape {C.shape}")
        if max_points is not None and len(C) > max_points:
            C = C[np.linspace(0, len(C) - 1, int(max_points)).astype(np.int64)]
        if np.all(C == C[0]):
            out[k] = (float(C[0, 0]), float(C[0, 1]))
            continue
        todo.append(k)
        data.append(C)
    if todo:
        centers = two_means_batch(data, random_state)
        d = np.sqrt(np.sum((centers[:, 0] - centers[:, 1]) ** 2, axis=1))
        pick = np.where((d > zeta)[:, None], centers[:, 0], (centers[:, 0] + centers[:, 1]) / 2.0)
        for k, c in zip(todo, pick):
            out[k] = (float(c[0]), float(c[1]))
    return out


def kmeans_centers_concat(pixels: np.ndarray, sizes, zeta: float = DEFAULT_ZETA, *, random_state: int = 0,
                          max_points: int | None = 4000) -> np.ndarray:
    """`kmeans_centers_batch` on pixel sets already concatenated (``pixels`` (N, 2), set ``k`` has
    ``sizes[k]`` rows, each ``>= 1``): ``(G, 2)`` centres, the same numbers without a Python loop per set."""
    C = np.asarray(pixels, dtype=float)
    sizes = np.asarray(sizes, dtype=np.int64)
    G = len(sizes)
    if G == 0:
        return np.zeros((0, 2))
    if C.ndim != 2 or C.shape[1] != 2 or np.any(sizes < 1) or int(sizes.sum()) != len(C):
        raise BadInput(f"pixels must be (N, 2) with sets of at least one pixel, got shape {C.shape}, sizes sum "
                       f"{int(sizes.sum())}")
    if max_points is not None and np.any(sizes > max_points):
        C = take_rows(C, strided_take(sizes, int(max_points)))
        sizes = np.minimum(sizes, int(max_points))
    from meia.perception.kernels import algorithm1_sets

    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    u = _draws(random_state)
    return algorithm1_sets(np.ascontiguousarray(C), starts, sizes, float(zeta), float(u[0]), float(u[1]),
                           float(u[2]), 300, 1e-4)
