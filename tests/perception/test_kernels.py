"""The compiled perception kernels (`meia.perception.kernels`) against the NumPy they replaced.

Each reference below is the NumPy code the kernel took the place of; the kernels must give the same
numbers bit for bit (the memory digests of `test_replay_exact.py` depend on it). The K-Means of
Algorithm 1 is also checked against scikit-learn's ``KMeans`` on the recorded views.
"""

import numpy as np
import pytest
from sklearn.cluster import KMeans

from meia.perception import _jit, kernels
from meia.perception.centers import DEFAULT_ZETA, kmeans_centers_concat, object_pixels
from meia.perception.image_memory import depth_edges
from meia.perception.transforms import valid_depth_mask

from .replay import load_frames


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def test_algorithm1_batch_picks_scikit_learns_centre_on_recorded_views():
    """All objects of each recorded head view in one compiled batch (at most 500 strided pixels each, as
    the language memory fits them) against one scikit-learn ``KMeans(n_clusters=2, n_init=1,
    random_state=0)`` per object: the same centre pixel (to 1e-6 px) in at least 97% of the cases
    (459 of 465 when written), within one pixel in at least 99% (all but one). The batch searches the
    seeding's candidates in a running sum over all the view's objects, scikit-learn in one per
    object; where the two roundings straddle a candidate the seeding differs, and in one recorded
    case (89 pixels, two near clusters) Lloyd's iterations then settle 4.4 px away.
    """
    frames, _ = load_frames()
    sets = []
    for o in frames:
        if o.segmentation is not None:
            sets += [p for p in object_pixels(o.segmentation).values() if len(p) >= 20]
    sets = [p[np.linspace(0, len(p) - 1, 500).astype(np.int64)] if len(p) > 500 else p for p in sets]
    assert len(sets) >= 200, len(sets)
    got = kmeans_centers_concat(np.concatenate(sets).astype(float), [len(p) for p in sets], max_points=500)
    ref = []
    for p in sets:
        c = KMeans(n_clusters=2, random_state=0, n_init=1).fit(p.astype(float)).cluster_centers_
        d = float(np.sqrt(np.sum((c[0] - c[1]) ** 2)))
        ref.append(c[0] if d > DEFAULT_ZETA else (c[0] + c[1]) / 2.0)
    diff = np.max(np.abs(got - np.array(ref)), axis=1)
    assert (diff < 1e-6).mean() >= 0.97, (diff < 1e-6).mean()
    assert (diff <= 1.0).mean() >= 0.99, (diff <= 1.0).mean()
    assert diff.max() <= 5.0, diff.max()


def test_frame_pixels_are_the_valid_pixels_off_depth_edges():
    frames, _ = load_frames()
    rng = np.random.default_rng(0)
    depths = [np.asarray(o.depth, dtype=np.float32)[::2, ::2] for o in frames[:6]]
    holes = depths[0].copy()
    holes[rng.random(holes.shape) < 0.05] = 0.0
    holes[rng.random(holes.shape) < 0.02] = np.nan
    holes[rng.random(holes.shape) < 0.02] = 12.0  # beyond max_depth
    depths.append(holes)
    for d in depths:
        h, w = d.shape
        rays = rng.normal(size=(h * w, 3))
        for ratio in (0.0, 0.05):
            ok = valid_depth_mask(d, 10.0)
            if ratio > 0:
                ok &= ~depth_edges(d, ratio)
            at_ref = np.flatnonzero(ok)
            at, A = kernels.frame_pixels(d, rays, np.float32(10.0), ratio)
            assert np.array_equal(at, at_ref)
            assert np.array_equal(bits(A), bits(rays[at_ref] * d.reshape(-1)[at_ref].astype(np.float64)[:, None]))


def test_crop_points_and_grid_keys_are_numpys():
    rng = np.random.default_rng(1)
    pts = rng.uniform(-2, 22, (5000, 3)) * np.array([1, 0.7, 0.2])
    at = rng.permutation(6000)[:5000]
    pixel = rng.permutation(8000)[:6000]
    rgb = rng.integers(0, 256, (8000, 4), dtype=np.uint8)
    got, col = kernels.crop_points(pts, at, pixel, rgb, -1.0, 21.0, -1.0, 15.0, -0.1, 3.0, 5.0, 4.0, 0.3)
    px, py, pz = pts.T
    keep = (px >= -1) & (px < 21) & (py >= -1) & (py < 15) & (pz >= -0.1) & (pz <= 3.0)
    keep &= (px - 5.0) ** 2 + (py - 4.0) ** 2 > 0.3 ** 2
    assert np.array_equal(bits(got), bits(pts[keep]))
    assert np.array_equal(bits(col), bits(rgb[pixel[at[keep]]][:, :3].astype(np.float64) / 255.0))
    corner, edge = np.array([-1.0, -1.0, -0.1]), 0.15
    kmax = np.array([140, 100, 21])
    k = np.floor((pts - corner) / edge).astype(np.int64)
    k = np.minimum(np.maximum(k, 0), kmax)
    assert np.array_equal(kernels.grid_keys(pts, corner, edge, 141, 101, kmax), (k[:, 2] * 101 + k[:, 1]) * 141 + k[:, 0])


def test_unique_inverse_group_sums_and_kept_groups_are_numpys():
    rng = np.random.default_rng(2)
    keys = rng.integers(0, 5000, 20000)
    table = np.zeros(5000, dtype=np.int32)
    u, inv = kernels.unique_inverse(keys, table)
    u_ref, inv_ref = np.unique(keys, return_inverse=True)
    assert np.array_equal(u, u_ref) and np.array_equal(inv, inv_ref) and not table.any()
    vals = rng.normal(size=(len(keys), 3)) * np.array([1e3, 1.0, 1e-3])
    sums, cnt = kernels.group_sums(inv, len(u), vals)
    ref = np.stack([np.bincount(inv, weights=vals[:, a], minlength=len(u)) for a in range(3)], axis=1)
    assert np.array_equal(bits(sums), bits(ref))
    assert np.array_equal(cnt, np.bincount(inv, minlength=len(u)).astype(float))
    assert np.array_equal(bits(kernels.divide_rows(sums, cnt)), bits(ref / cnt[:, None]))
    keep = rng.random(len(u)) < 0.7
    p, c = kernels.keep_groups(inv, keep, vals, vals[::-1].copy())
    assert np.array_equal(bits(p), bits(vals[keep[inv]])) and np.array_equal(bits(c), bits(vals[::-1][keep[inv]]))


def test_bin_groups_is_lexsort_and_reduceat():
    """The language memory's binning as it was: keys per point, one lexsort by (object, key), sums by
    ``np.add.reduceat`` (a pairwise sum after the first row), counts by segment length."""
    rng = np.random.default_rng(3)
    sizes = rng.integers(1, 1500, 30)
    P = rng.normal(size=(int(sizes.sum()), 3)) * rng.uniform(0.005, 0.02, 3) + rng.uniform(-5, 5, 3)
    voxels = rng.choice([0.02, 0.04, 0.08], 30)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    uk, ug, rows = kernels.bin_groups(P, starts, sizes.astype(np.int64), voxels)
    g = np.repeat(np.arange(30), sizes)
    idx = np.clip(np.floor(P / voxels[g][:, None]).astype(np.int64) + (1 << 20), 0, (1 << 21) - 1)
    keys = (idx[:, 0] << 42) | (idx[:, 1] << 21) | idx[:, 2]
    order = np.lexsort((keys, g))
    gs, ks = g[order], keys[order]
    first = np.flatnonzero(np.concatenate([[True], (gs[1:] != gs[:-1]) | (ks[1:] != ks[:-1])]))
    assert np.array_equal(uk, ks[first]) and np.array_equal(ug, gs[first])
    assert np.array_equal(bits(rows[:, :3]), bits(np.add.reduceat(P[order], first, axis=0)))
    assert np.array_equal(rows[:, 3], np.diff(np.append(first, len(P))))
    assert (np.diff(np.append(first, len(P))) > 128).any()  # the pairwise sum's halving was exercised


def test_radix_order_is_a_stable_argsort_and_key_order_is_argsort():
    """`radix_order` (the sort behind `unique_inverse` and `bin_groups`) against NumPy's stable argsort on
    spans of 0 to 62 bits, few and many values, duplicates and negatives; `_key_order` (the binning's
    order of an object's distinct packed voxel keys) against ``np.argsort`` on small, large and
    clipped boxes of voxels, and on the recorded route's objects."""
    rng = np.random.default_rng(11)
    for n in (0, 1, 2, 47, 48, 49, 300, 5000):
        for span in (1, 2, 1000, 1 << 21, 1 << 40, 1 << 62):
            v = rng.integers(-span // 2, span // 2 + 1, n, dtype=np.int64)
            order = kernels.radix_order(v, n)
            assert np.array_equal(order, np.argsort(v, kind="stable")), (n, span)
            assert np.array_equal(v[order], np.sort(v))
    v = np.array([5, 9, 1, 3, 7], dtype=np.int64)  # only the first n values are sorted
    assert np.array_equal(kernels.radix_order(v, 3), [2, 0, 1])
    off, mask = 1 << 20, (1 << 21) - 1
    lk = np.empty(20000, dtype=np.int64)
    for n, scale in ((10, 5), (60, 3), (3000, 40), (3000, 400), (200, 1 << 21)):
        idx = rng.integers(-scale, scale, (n, 3)) + off + rng.integers(-1000, 1000, 3)
        idx = np.unique(np.clip(idx, 0, mask), axis=0)
        keys = rng.permutation((idx[:, 0] << 42) | (idx[:, 1] << 21) | idx[:, 2])
        assert np.array_equal(kernels._key_order(keys, len(keys), lk), np.argsort(keys)), (n, scale)
    frames, _ = load_frames()
    seen = 0
    for o in frames:
        if o.segmentation is None:
            continue
        for p in object_pixels(o.segmentation).values():
            if len(p) < 20:
                continue
            q = np.column_stack([p, np.full(len(p), 7)]).astype(float) * 0.01
            for voxel in (0.02, 0.04):
                keys = np.unique(np.floor(q / voxel).astype(np.int64) + off, axis=0)
                keys = rng.permutation((keys[:, 0] << 42) | (keys[:, 1] << 21) | keys[:, 2])
                assert np.array_equal(kernels._key_order(keys, len(keys), lk), np.argsort(keys))
                seen += 1
    assert seen >= 200, seen


def test_merge_voxels_inserts_in_order_and_adds_in_place():
    rng = np.random.default_rng(4)
    sentinel = np.iinfo(np.int64).max
    for _ in range(50):
        old = np.unique(rng.integers(0, 400, int(rng.integers(0, 200))))
        d = rng.normal(size=(len(old), 4))
        k = np.append(old, sentinel)
        uk = np.unique(rng.integers(0, 400, int(rng.integers(1, 100))))
        rows = rng.normal(size=(len(uk), 4))
        ref = {int(a): d[i].copy() for i, a in enumerate(old)}
        for i, a in enumerate(uk.tolist()):
            ref[a] = ref[a] + rows[i] if a in ref else rows[i].copy()
        nk, nd = kernels.merge_voxels(k, d.copy(), uk, rows)
        assert nk[-1] == sentinel and np.array_equal(nk[:-1], sorted(ref))
        assert np.array_equal(bits(nd), bits(np.array([ref[a] for a in sorted(ref)]).reshape(-1, 4)))
    k, d = np.array([3, 7, sentinel]), np.ones((2, 4))
    nk, nd = kernels.merge_voxels(k, d, np.array([7]), np.full((1, 4), 2.0))
    assert nk is k and nd is d and d[1, 0] == 3.0  # nothing new: added in place


def test_rebin_voxels_is_unique_and_bincount_of_the_centroids():
    """`SurfaceVoxels`' re-hash at twice the edge as it was: `surface._keys` of the centroids, ``np.unique``
    and one ``np.bincount`` per column (sums added from 0 in index order)."""
    from meia.perception.surface import _keys, _merge

    rng = np.random.default_rng(12)
    for n, spread in ((9, 0.01), (500, 0.3), (4001, 1.0), (4001, 0.05)):
        cnt = rng.integers(1, 30, n).astype(float)
        cen = rng.normal(size=(n, 3)) * spread + rng.uniform(-4, 4, 3)
        cen[: n // 10] = -cen[: n // 10] * 0.0  # some -0.0 and 0.0 sums
        d = np.column_stack([cen * cnt[:, None], cnt])
        for voxel in (0.04, 0.08, 0.32):
            nk, nd = kernels.rebin_voxels(d, voxel)
            uk, sums, counts = _merge(_keys(d[:, :3] / d[:, 3:], voxel), d[:, :3], d[:, 3])
            assert nk[-1] == np.iinfo(np.int64).max and np.array_equal(nk[:-1], uk)
            assert np.array_equal(bits(nd[:, :3]), bits(sums)) and np.array_equal(bits(nd[:, 3]), bits(counts))
            assert len(uk) < n or voxel == 0.04


def test_surely_near_counts_widens_the_centre_test_and_stays_inside_the_box():
    """The moved test's shortcut (`surely_near_counts`) against NumPy: the view's point nearest the earlier
    centre, counted against the centroids on each axis; it says yes wherever the earlier rule (some
    point within ``r`` of the centre, the centre between the trimmed order statistics) did, and only
    for points inside the box grown by the margin."""
    from meia.perception.surface import SurfaceVoxels

    rng = np.random.default_rng(13)
    yes = widened = 0
    for trial in range(400):
        s = SurfaceVoxels(0.02, 4000)
        s.add(rng.normal(0, rng.uniform(0.05, 1.0), (int(rng.integers(3, 400)), 3)) + rng.uniform(-2, 2, 3))
        m = s.robust_box(0.02)[0][:2] + rng.normal(0, 0.3, 2)
        s.add(rng.normal(rng.uniform(-1, 1, 3), rng.uniform(0.01, 0.5), (int(rng.integers(1, 300)), 3)))
        xy = rng.uniform(-3, 3, (int(rng.integers(1, 40)), 2))
        margin = float(rng.uniform(0.01, 0.6))
        r = margin - 1e-6
        d = s._d
        n, t = len(d), 0.02
        nb, na = int(np.floor(t * (n - 1))) + 2, n - int(np.floor((1 - t) * (n - 1)))
        got = kernels.surely_near_counts(xy[:, 0].copy(), xy[:, 1].copy(), m[0], m[1], r, d, nb, na)
        c = d[:, :2] / d[:, 3:]
        p = xy[np.argmin(np.abs(xy - m).max(axis=1))]
        want = all((c[:, a] <= p[a] + r).sum() >= nb and (c[:, a] >= p[a] - r).sum() >= na for a in range(2))
        assert got == want, trial
        old = bool((np.abs(xy - m) <= r).all(axis=1).any()) and all(
            (c[:, a] <= m[a]).sum() >= nb and (c[:, a] >= m[a]).sum() >= na for a in range(2))
        assert got or not old, trial
        centre, size = s.robust_box(0.02)
        lo, hi = centre[:2] - size[:2] / 2 - margin, centre[:2] + size[:2] / 2 + margin
        assert not got or bool(np.all((p >= lo) & (p <= hi))), trial
        yes += got
        widened += got and not old
    assert yes >= 100 and widened >= 20, (yes, widened)


def test_merge_top_and_obstacle_cells_are_the_numpy_updates():
    rng = np.random.default_rng(5)
    rows, cols = 40, 60
    h = np.full(rows * cols, -np.inf, dtype=np.float32)
    h[rng.random(len(h)) < 0.3] = 0.2
    c = np.zeros((rows * cols, 3), dtype=np.uint8)
    lin = rng.integers(0, rows * cols, 3000)
    z = rng.choice([0.1, 0.2, 0.5, 0.5000001, 1.0], 3000) + 0.0
    rgb = rng.integers(0, 256, (3000, 3), dtype=np.uint8)
    h_ref, c_ref = h.copy(), c.copy()
    zz = z.astype(np.float32)
    up = zz > h_ref[lin]
    np.maximum.at(h_ref, lin[up], zz[up])
    top = zz[up] == h_ref[lin[up]]
    c_ref[lin[up][top]] = rgb[up][top]
    kernels.merge_top(h, c, lin, z, rgb)
    assert np.array_equal(h, h_ref) and np.array_equal(c, c_ref)

    pts = np.column_stack([rng.uniform(-0.2, 3.2, 4000), rng.uniform(-0.2, 2.2, 4000), rng.uniform(0, 2, 4000)])
    pts[:500, :2] = np.round(pts[:500, :2] / 0.05) * 0.05 + rng.uniform(-0.002, 0.002, (500, 2))  # near edges
    hits = np.zeros(rows * cols, dtype=np.int32)
    mark = np.zeros(rows * cols, dtype=bool)
    pts[500:520, 2] = [0.05, 1.9] * 10  # the band's ends: the first and (clipped) last layer
    nl = 37  # ceil(1.85 / 0.05)
    layers = np.zeros(rows * cols, dtype=np.int64)
    u = kernels.obstacle_cells(pts, 0.05, 1.9, 0.0, 0.0, 0.05, 0.003 / 0.05, rows, cols, hits, mark, layers, 0.05, nl)
    inb = pts[(pts[:, 2] >= 0.05) & (pts[:, 2] <= 1.9)]
    f = inb[:, :2] / 0.05
    cell = np.floor(f).astype(np.int64)
    cs, rs = [cell[:, 0]], [cell[:, 1]]
    lay = np.clip(np.floor((inb[:, 2] - 0.05) / 0.05).astype(np.int64), 0, nl - 1)
    bs = [lay]
    frac, t = f - cell, 0.003 / 0.05
    for axis in (0, 1):
        for side, near in ((-1, frac[:, axis] < t), (1, frac[:, axis] > 1.0 - t)):
            cs.append(cell[near, 0] + side if axis == 0 else cell[near, 0])
            rs.append(cell[near, 1] + side if axis == 1 else cell[near, 1])
            bs.append(lay[near])
    rs, cs, bs = np.concatenate(rs), np.concatenate(cs), np.concatenate(bs)
    ok = (rs >= 0) & (rs < rows) & (cs >= 0) & (cs < cols)
    ref = np.bincount(rs[ok] * cols + cs[ok], minlength=rows * cols)
    assert np.array_equal(hits, ref) and np.array_equal(u, np.flatnonzero(ref)) and not mark.any()
    # the layer bits: the NumPy of the layered closing's first version (`np.unique` of cell * 64 + layer,
    # OR-reduced per cell)
    ref_layers = np.zeros(rows * cols, dtype=np.int64)
    key = np.unique((rs[ok] * cols + cs[ok]) * 64 + bs[ok])
    cell_, start = key >> 6, None
    start = np.flatnonzero(np.concatenate([[True], cell_[1:] != cell_[:-1]]))
    ref_layers[cell_[start]] |= np.bitwise_or.reduceat(np.left_shift(np.int64(1), key & 63), start)
    assert np.array_equal(layers, ref_layers) and (layers >> (nl - 1) & 1).any() and (layers & 1).any()
    assert not (layers >> nl).any()
    hits0, none = np.zeros(rows * cols, dtype=np.int32), np.zeros(rows * cols, dtype=np.int64)
    kernels.obstacle_cells(pts, 0.05, 1.9, 0.0, 0.0, 0.05, 0.003 / 0.05, rows, cols, hits0, mark, none, 1.0, 0)
    assert np.array_equal(hits0, ref) and not none.any()  # no layers kept: the counts alone


def test_through_candidates_layer_points_and_or_bits_are_the_numpy_of_the_layered_closing():
    """The see-through candidates (cells without evidence whose neighbours' slabs were not seen through
    there, in range), the points at the layers' middles and the bit OR, against the NumPy they replaced."""
    rng = np.random.default_rng(11)
    rows, cols, nl, lo, hi, lh = 70, 90, 37, 0.05, 1.9, 0.05
    layers = np.where(rng.random((rows, cols)) < 0.15, rng.integers(1, 1 << nl, (rows, cols)), 0)
    through = np.where(rng.random((rows, cols)) < 0.3, rng.integers(0, 1 << nl, (rows, cols)), 0)
    r0, r1, c0, c1, ox, oy, res, camx, camy, rng_m = 1, 60, 3, 89, -1.0, -2.0, 0.05, 1.1, 0.3, 1.6
    lin, xy, todo = kernels.through_candidates(layers.reshape(-1), through.reshape(-1), cols, r0, r1, c0, c1, ox, oy,
                                               res, camx, camy, rng_m)
    S = layers | (layers >> 1)
    nb = np.zeros((r1 - r0, c1 - c0), dtype=np.int64)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr or dc:
                nb |= S[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
    ref = nb & ~through[r0:r1, c0:c1]
    ref[layers[r0:r1, c0:c1] != 0] = 0
    rr, cc = np.nonzero(ref)
    exy = np.stack([ox + (cc + c0 + 0.5) * res, oy + (rr + r0 + 0.5) * res], axis=1)
    close = (exy[:, 0] - camx) ** 2 + (exy[:, 1] - camy) ** 2 <= rng_m ** 2
    assert 100 < close.sum() < len(close)
    assert np.array_equal(lin, ((rr + r0) * cols + cc + c0)[close]) and np.array_equal(xy, exy[close])
    assert np.array_equal(todo, ref[rr, cc][close])

    top_mid = 0.5 * (lo + (nl - 1) * lh + hi)
    ci, li, pw = kernels.layer_points(todo, xy, lo, lh, nl, top_mid)
    eci, eli = np.nonzero(((todo[:, None] >> np.arange(nl)[None, :]) & 1).astype(bool))
    mid = np.minimum(lo + (eli + 0.5) * lh, top_mid)
    assert np.array_equal(ci, eci) and np.array_equal(li, eli) and (li == nl - 1).any()
    assert np.array_equal(pw, np.column_stack([xy[eci], mid]))

    flat = through.reshape(-1).copy()
    keep = rng.random(len(ci)) < 0.4
    kernels.or_bits(flat, lin[ci], li, keep)
    want = through.reshape(-1).copy()
    np.bitwise_or.at(want, lin[ci][keep], np.left_shift(np.int64(1), li[keep]))
    assert np.array_equal(flat, want) and not np.array_equal(flat, through.reshape(-1))


def test_strided_take_is_linspace_per_group():
    from meia.perception.centers import strided_take

    sizes = np.array([1, 5, 500, 501, 1499, 1500, 1501, 7000])
    for most in (2, 500, 1500):
        got = kernels.strided_take(sizes, most)
        assert np.array_equal(got, strided_take(sizes, most))
        start = 0
        parts = []
        for n in sizes.tolist():
            parts.append(start + (np.linspace(0, n - 1, most).astype(np.int64) if n > most else np.arange(n)))
            start += n
        assert np.array_equal(got, np.concatenate(parts))


def test_compiled_code_is_cached_only_where_it_may_be(tmp_path, monkeypatch):
    """Kernels are cached in the package's __pycache__ or NUMBA_CACHE_DIR; when neither can be written
    they compile in memory (numba's own fallback, a cache in the user's home, is never used)."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    (tmp_path / "__pycache__").write_text("not a directory")
    monkeypatch.setattr(_jit, "_HERE", tmp_path)
    assert _jit._can_cache() is False
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    assert _jit._can_cache() is True
    monkeypatch.setattr(_jit, "_HERE", tmp_path / "pkg")
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    assert _jit._can_cache() is True and (tmp_path / "pkg" / "__pycache__").is_dir()


@pytest.mark.parametrize("n", [2, 3, 40])
def test_two_means_sets_handles_tiny_sets(n):
    rng = np.random.default_rng(n)
    X = rng.integers(0, 9, (n, 2)).astype(float)
    X[1] = X[0] + 1.0  # at least two distinct points
    c = kernels.two_means_sets(X, np.array([0]), np.array([n]), 0.5488135, 0.71518937, 0.60276338, 300, 1e-4)
    assert c.shape == (1, 2, 2) and np.isfinite(c).all()


def _visible_floor_cells_numpy(depth, rgb, M, K, origin, resolution, window, floor_z, max_depth, skip):
    """`floor_plan.visible_floor_cells` as it was written in NumPy (before its loops were compiled)."""
    r0, r1, c0, c1 = window
    rows, cols = np.mgrid[r0:r1 + 1, c0:c1 + 1]
    rows, cols = rows.reshape(-1), cols.reshape(-1)
    todo = ~skip[r0:r1 + 1, c0:c1 + 1].reshape(-1)
    rows, cols = rows[todo], cols[todo]
    world = np.stack([origin[0] + (cols + 0.5) * resolution, origin[1] + (rows + 0.5) * resolution,
                      np.zeros(len(rows))], axis=1)
    pc = (world - M[:3, 3]) @ M[:3, :3].T.T
    with np.errstate(divide="ignore", invalid="ignore"):
        front = pc[:, 2] > 1e-6
        z = np.where(front, pc[:, 2], 1.0)
        i = np.rint(pc[:, 0] / z * K.fx + K.cx)
        j = np.rint(pc[:, 1] / z * K.fy + K.cy)
    ok = front & (i >= 0) & (i < K.width) & (j >= 0) & (j < K.height)
    rows, cols, i, j = rows[ok], cols[ok], i[ok].astype(np.int64), j[ok].astype(np.int64)
    d = np.asarray(depth, dtype=float)[j, i]
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(d) & (d > 0) & (d <= max_depth)
    rows, cols, i, j, d = rows[ok], cols[ok], i[ok], j[ok], d[ok]
    xc, yc = (i - K.cx) / K.fx * d, (j - K.cy) / K.fy * d
    zw = M[2, 0] * xc + M[2, 1] * yc + M[2, 2] * d + M[2, 3]
    hx = M[0, 0] * xc + M[0, 1] * yc + M[0, 2] * d + M[0, 3]
    hy = M[1, 0] * xc + M[1, 1] * yc + M[1, 2] * d + M[1, 3]
    cx_w, cy_w = origin[0] + (cols + 0.5) * resolution, origin[1] + (rows + 0.5) * resolution
    tol = resolution + d * d / (min(K.fx, K.fy) * max(float(M[2, 3]), 0.2))
    floor = (zw >= floor_z[0]) & (zw < floor_z[1]) & ((hx - cx_w) ** 2 + (hy - cy_w) ** 2 <= tol * tol)
    return rows[floor], cols[floor], zw[floor], np.asarray(rgb)[j[floor], i[floor], :3].astype(np.uint8)


def test_visible_floor_cells_are_the_numpy_ones_on_recorded_views():
    from meia.perception.floor_plan import visible_floor_cells
    from meia.perception.transforms import camera_to_world_matrix

    frames, _ = load_frames()
    rng = np.random.default_rng(6)
    seen = 0
    for o in frames:
        M = camera_to_world_matrix(o)
        skip = rng.random((320, 440)) < 0.2
        window = (0, 319, 0, 439)
        args = (o.depth, o.rgb, M, o.intrinsics, (-1.0, -1.0), 0.05, window, (-0.1, 0.05), 10.0)
        got = visible_floor_cells(*args, skip=skip)
        ref = _visible_floor_cells_numpy(*args, skip)
        assert all(np.array_equal(a, b) for a, b in zip(got[:2] + got[3:], ref[:2] + ref[3:]))
        assert np.array_equal(bits(got[2]), bits(ref[2]))
        seen += len(got[0])
    assert seen > 1000


def test_free_space_candidates_and_test_are_the_numpy_ones():
    """The cells `_free_seen` tests (window, evidence, not beside this view's obstacles, in range) and the
    see-through test of one height, against NumPy and scipy's dilation."""
    from scipy import ndimage

    rng = np.random.default_rng(7)
    rows, cols = 60, 80
    hits = (rng.random(rows * cols) < 0.3).astype(np.int32)
    view = np.flatnonzero(rng.random(rows * cols) < 0.05)
    mark = np.zeros(rows * cols, dtype=bool)
    r0, r1, c0, c1 = 5, 50, 10, 70
    rr, cc, xy = kernels.free_candidates(hits, rows, cols, r0, r1, c0, c1, view, mark, -1.0, -1.0, 0.05, 0.6, 0.4, 1.2)
    sub = hits.reshape(rows, cols)[r0:r1, c0:c1] > 0
    seen = np.zeros((r1 - r0, c1 - c0), dtype=bool)
    vr, vc = np.divmod(view, cols)
    win = (vr >= r0) & (vr < r1) & (vc >= c0) & (vc < c1)
    seen[vr[win] - r0, vc[win] - c0] = True
    sub &= ~ndimage.binary_dilation(seen, structure=np.ones((3, 3), bool))
    er, ec = np.nonzero(sub)
    er, ec = er + r0, ec + c0
    exy = np.stack([-1.0 + (ec + 0.5) * 0.05, -1.0 + (er + 0.5) * 0.05], axis=1)
    close = (exy[:, 0] - 0.6) ** 2 + (exy[:, 1] - 0.4) ** 2 <= 1.2 ** 2
    assert np.array_equal(rr, er[close]) and np.array_equal(cc, ec[close]) and np.array_equal(xy, exy[close])
    assert not mark.any() and len(rr) > 50

    depth = rng.uniform(0.5, 6.0, (240, 320)).astype(np.float32)
    depth[rng.random(depth.shape) < 0.05] = 0.0
    pc = np.column_stack([rng.uniform(-3, 3, 2000), rng.uniform(-2, 2, 2000), rng.uniform(-1, 5, 2000)])
    empty = np.ones(2000, dtype=bool)
    kernels.seen_through(pc, depth, 277.0, 277.0, 160.0, 120.0, 320, 240, empty)
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        zs = np.where(z > 1e-6, z, 1.0)
        i = np.rint(pc[:, 0] / zs * 277.0 + 160.0)
        j = np.rint(pc[:, 1] / zs * 277.0 + 120.0)
    inside = (z > 1e-6) & (i >= 0) & (i < 320) & (j >= 0) & (j < 240)
    d = np.zeros(2000)
    d[inside] = depth[j[inside].astype(np.int64), i[inside].astype(np.int64)]
    ref = inside & np.isfinite(d) & (d > 0) & (d > z + np.maximum(0.1, 0.03 * z))
    assert np.array_equal(empty, ref) and 50 < ref.sum() < 1950


def test_brightness_counts_and_valid_pixels_by_group_are_the_device_readers_numpy():
    """The device readers' kernels against the NumPy they replaced, on the recorded views and on views
    with holes, NaN and infinite depths: the histograms of ``max(r, g, b)`` (all pixels, and those of
    `valid_depth_mask`), and each chosen id's valid pixels (``np.isin`` and a stable sort by id)."""
    frames, _ = load_frames()
    rng = np.random.default_rng(11)
    views = []
    for o in frames:
        d = np.array(o.depth, dtype=np.float32)
        views.append((o.rgb, d, o.segmentation))
        d2 = d.copy()
        d2[rng.random(d.shape) < 0.05] = 0.0
        d2[rng.random(d.shape) < 0.02] = np.nan
        d2[rng.random(d.shape) < 0.02] = np.inf
        views.append((o.rgb, d2, o.segmentation))
    checked = 0
    for rgb, d, seg in views:
        lit = np.maximum(np.maximum(rgb[..., 0], rgb[..., 1]), rgb[..., 2])
        seen = valid_depth_mask(d)
        h_all, h_seen, n = kernels.brightness_counts(rgb, d)
        assert np.array_equal(h_all, np.bincount(lit.reshape(-1), minlength=256))
        assert np.array_equal(h_seen, np.bincount(lit[seen], minlength=256)) and n == np.count_nonzero(seen)
        if seg is None:
            continue
        ids = [int(i) for i in np.unique(seg) if i >= 0]
        ids = [ids[k] for k in rng.choice(len(ids), min(6, len(ids)), replace=False)] + [10 ** 5]  # and one not in view
        slot = np.full(max(ids) + 1, -1, dtype=np.int64)
        slot[ids] = np.arange(len(ids))
        valid = valid_depth_mask(d, 15.0)
        lin, counts = kernels.valid_pixels_by_group(seg, d, 15.0, slot)
        flat = seg.reshape(-1)
        want = np.flatnonzero(np.isin(flat, ids) & valid.reshape(-1))
        order = np.argsort(np.asarray([slot[i] for i in flat[want]]), kind="stable")
        assert np.array_equal(lin, want[order])
        assert counts.tolist() == [int(np.count_nonzero((flat == i) & valid.reshape(-1))) for i in ids]
        checked += 1
    assert checked >= 16


def test_id_range_counts_is_min_max_and_bincount():
    rng = np.random.default_rng(2)
    for trial in range(40):
        flat = rng.integers(int(rng.integers(-3, 1)), int(rng.integers(1, 60)), int(rng.integers(1, 500))).astype(np.int32)
        lo, hi, counts = kernels.id_range_counts(flat, 50)
        assert (lo, hi) == (flat.min(), flat.max())
        if flat.min() >= -1 and 0 <= flat.max() < 50:
            assert np.array_equal(counts, np.bincount(flat + 1, minlength=flat.max() + 2)[1:])
        else:
            assert len(counts) == 0


def test_columns_in_view_never_drops_a_column_seen_through_would_test():
    """`columns_in_view` is a pre-test: wherever it says no, every point of the column between its two
    heights (sampled densely, moved into the camera frame as the image memory does, in NumPy) fails
    `seen_through`'s projection test; and it does say no for most columns beside and behind the camera."""
    from meia.perception.transforms import camera_to_world_matrix

    frames, _ = load_frames()
    rng = np.random.default_rng(4)
    dropped = 0
    for o in frames:
        M = camera_to_world_matrix(o)
        K = o.intrinsics
        xy = M[:2, 3] + rng.uniform(-6, 6, (400, 2))
        near = kernels.columns_in_view(xy, 0.05, 1.9, M, K.fx, K.fy, K.cx, K.cy, float(K.width), float(K.height))
        far = np.flatnonzero(~near)
        dropped += len(far)
        h = np.linspace(0.05, 1.9, 38)
        pw = np.column_stack([np.repeat(xy[far], len(h), axis=0), np.tile(h, len(far))])
        pc = (pw - M[:3, 3]) @ M[:3, :3]
        z = pc[:, 2]
        zs = np.where(z > 1e-6, z, 1.0)
        i, j = np.rint(pc[:, 0] / zs * K.fx + K.cx), np.rint(pc[:, 1] / zs * K.fy + K.cy)
        inside = (z > 1e-6) & (i >= 0) & (i < K.width) & (j >= 0) & (j < K.height)
        assert not inside.any()
    assert dropped > 0.5 * 400 * len(frames)


def test_trimmed_quantiles_are_surface_quantiles_of_the_centroids():
    from meia.perception.surface import _quantiles

    rng = np.random.default_rng(8)
    for n in (2, 3, 4, 10, 57, 400, 4000):
        for trial in range(5):
            d = np.empty((n, 4))
            d[:, 3] = rng.integers(1, 9, n).astype(float)
            d[:, :3] = rng.normal(size=(n, 3)) * d[:, 3:]
            d[rng.integers(0, n, n // 3), :3] = 0.5 * d[rng.integers(0, n, n // 3), 3:]  # ties
            for t in (0.0, 0.02, 0.25, 0.49):
                want = _quantiles(d[:, :3] / d[:, 3][:, None], t)
                got = kernels.trimmed_quantiles(d, t, 1.0 - t)
                assert np.array_equal(bits(got[0]), bits(want[0])) and np.array_equal(bits(got[1]), bits(want[1]))


def test_linear_quantile_is_numpys_bit_for_bit():
    """`linear_quantile` against ``np.quantile`` (linear), with ties, at the ends and between, and the input
    left as it was."""
    rng = np.random.default_rng(6)
    for n in (1, 2, 3, 5, 20, 101, 3000):
        for trial in range(10):
            x = rng.normal(size=n)
            x[rng.integers(0, n, n // 3)] = 0.25
            x0 = x.copy()
            for q in (0.0, 0.01, 0.25, 0.5, 0.99, 1.0, 1 / 3):
                assert np.array_equal(bits(kernels.linear_quantile(x, q)), bits(np.quantile(x, q))), (n, q)
            assert np.array_equal(x, x0)
