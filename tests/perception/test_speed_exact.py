"""The shortcuts of the speed work give exactly what the plain computations give."""

import numpy as np

from meia.perception.image_memory import unique_inverse
from meia.perception.language_memory import _nearest_valid


def test_unique_inverse_is_np_unique_and_leaves_the_table_zero():
    rng = np.random.default_rng(0)
    table = np.zeros(50_000, dtype=np.int32)
    for n in (1, 2, 7, 1000, 20_000):
        keys = rng.integers(0, rng.choice([3, 500, 50_000]), n)
        u, inv = unique_inverse(keys, table)
        wu, winv = np.unique(keys, return_inverse=True)
        assert np.array_equal(u, wu) and np.array_equal(inv, winv)
        assert not table.any()


def _brute(pv, vsizes, centres, W):
    out = []
    for k, (a, n) in enumerate(zip(np.concatenate([[0], np.cumsum(vsizes)[:-1]]), vsizes)):
        p = pv[a:a + n]
        d2 = ((p % W).astype(float) - centres[k, 0]) ** 2 + ((p // W).astype(float) - centres[k, 1]) ** 2
        out.append(a + int(np.argmin(d2)))
    return np.array(out)


def test_nearest_valid_pixel_matches_the_search_over_all_pixels():
    """Random blobs, rings (the centre pixel not the object's), holes and centres on half pixels (ties)."""
    rng = np.random.default_rng(1)
    H, W = 60, 80
    checked = shortcut = 0
    for trial in range(200):
        seg = np.full(H * W, -1, dtype=np.int32)
        centres = []
        for oid in range(int(rng.integers(1, 6))):
            cy, cx = rng.uniform(5, H - 5), rng.uniform(5, W - 5)
            jj, ii = np.mgrid[0:H, 0:W]
            r = np.hypot(jj - cy, ii - cx)
            shape = r < rng.uniform(2, 12)
            if trial % 3 == 0:
                shape &= r > rng.uniform(0.5, 3)  # a ring: the centre pixel belongs to no one
            seg[shape.reshape(-1)] = oid
            c = np.array([cx, cy])
            if trial % 4 == 0:
                c = np.floor(c) + 0.5  # on a half pixel: several pixels at the same distance
            centres.append(c)
        valid = rng.random(H * W) > 0.2
        ids = [k for k in range(len(centres)) if np.count_nonzero((seg == k) & valid) >= 1]
        if not ids:
            continue
        groups = [np.flatnonzero((seg == k) & valid) for k in ids]
        pv, vsizes = np.concatenate(groups), np.array([len(g) for g in groups])
        cen = np.array([centres[k] for k in ids])
        first, ni, nj = _nearest_valid(pv, vsizes, cen, W, seg, valid, np.array(ids))
        want = _brute(pv, vsizes, cen, W)
        assert np.array_equal(first, want), trial
        assert np.array_equal(ni, (pv[want] % W).astype(float)) and np.array_equal(nj, (pv[want] // W).astype(float))
        checked += len(ids)
        q = (np.rint(cen[:, 1]) * W + np.rint(cen[:, 0])).astype(int)
        shortcut += int(np.sum((seg[q] == np.array(ids)) & valid[q]))
    assert checked > 300 and 0 < shortcut < checked  # both ways (rows searched, whole object) were taken


def test_row_gathers_and_adds_are_numpys():
    from meia.perception.rows import add_rows, take_rows

    rng = np.random.default_rng(2)
    for n in (0, 1, 5, 1000):
        for c in (2, 3, 4):
            for dt in (np.float64, np.uint8, np.int64):
                a = (rng.normal(size=(n, c)) * 100).astype(dt)
                mask = rng.random(n) > 0.5
                idx = rng.integers(0, n, 7) if n else np.zeros(0, dtype=np.int64)
                for got, want in ((take_rows(a, mask), a[mask]), (take_rows(a, idx), a[idx])):
                    assert got.dtype == want.dtype and np.array_equal(got, want)
                if dt == np.float64 and n:
                    u = np.unique(idx)
                    add = rng.normal(size=(len(u), c))
                    want = a.copy()
                    want[u] += add
                    add_rows(a, u, add)
                    assert np.array_equal(a.view(np.int64), want.view(np.int64))  # the same bits
