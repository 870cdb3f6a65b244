"""The language memory's per-object surface voxels: the sorted in-place merge and the cached robust box."""

import numpy as np

from meia.perception.surface import SurfaceVoxels, _keys, _merge, _quantiles


def test_sorted_merge_equals_merging_all_points_at_once():
    rng = np.random.default_rng(0)
    s = SurfaceVoxels(0.02, 100_000)
    parts = [rng.normal(size=(300, 3)) * 0.2 + k * 0.01 for k in range(12)]
    for p in parts:
        s.add(p)
    allp = np.concatenate(parts)
    keys, sums, counts = _merge(_keys(allp, s.voxel), allp, np.ones(len(allp)))
    assert np.array_equal(s.keys, keys) and np.array_equal(s.counts, counts)
    np.testing.assert_allclose(s.sums, sums, rtol=1e-12, atol=1e-12)
    assert np.all(np.diff(s.keys) > 0)


def test_voxels_double_when_the_bound_is_exceeded():
    rng = np.random.default_rng(1)
    s = SurfaceVoxels(0.01, 200)
    s.add(rng.uniform(0, 1, size=(5000, 3)))
    assert len(s) <= 200 and s.voxel > 0.01
    assert s.counts.sum() == 5000


def test_robust_box_matches_numpy_quantiles_and_is_cached_until_the_next_add():
    rng = np.random.default_rng(2)
    for n in (1, 2, 3, 17, 1000):
        c = rng.normal(size=(n, 3))
        lo, hi = _quantiles(c, 0.02)
        ref = np.quantile(c, [0.02, 0.98], axis=0)
        np.testing.assert_allclose(lo, ref[0], atol=1e-12)
        np.testing.assert_allclose(hi, ref[1], atol=1e-12)
    s = SurfaceVoxels(0.02)
    s.add(rng.normal(size=(500, 3)))
    a = s.robust_box(0.02)
    a[0][:] = 99.0  # the caller's copy
    assert s._box is not None and not np.any(s.robust_box(0.02)[0] == 99.0)
    s.add(rng.normal(size=(50, 3)) + 5.0)
    assert s._box is None
    assert s.robust_box(0.0)[1][0] > 5.0
