"""Algorithm 1 (K-Means centre) and per-id grouping of segmentation pixels."""

import warnings

import numpy as np
import pytest
from sklearn.cluster import KMeans

from meia.errors import BadInput
from meia.perception.centers import kmeans_center, object_centers, object_pixels
from meia.sim.types import NO_OBJECT


def _blob(center, n, spread, rng):
    return np.asarray(center, float) + rng.uniform(-spread, spread, size=(n, 2))


def test_far_blobs_give_first_kmeans_centre_inside_one_blob():
    rng = np.random.default_rng(0)
    a, b = (40.0, 50.0), (250.0, 180.0)
    pix = np.vstack([_blob(a, 300, 6, rng), _blob(b, 200, 6, rng)])
    c = np.array(kmeans_center(pix, zeta=20))
    ref = KMeans(n_clusters=2, random_state=0, n_init=1).fit(pix).cluster_centers_[0]
    np.testing.assert_allclose(c, ref)
    assert min(np.linalg.norm(c - a), np.linalg.norm(c - b)) < 3.0
    assert np.linalg.norm(c - pix.mean(axis=0)) > 50.0  # not the mean of the two blobs


def test_close_blobs_give_mean_of_centres():
    rng = np.random.default_rng(1)
    pix = np.vstack([_blob((100, 100), 200, 3, rng), _blob((112, 100), 200, 3, rng)])
    c = np.array(kmeans_center(pix, zeta=20))
    np.testing.assert_allclose(c, [106.0, 100.0], atol=1.0)


def test_zeta_decides_between_the_two_rules():
    rng = np.random.default_rng(2)
    pix = np.vstack([_blob((100, 100), 200, 3, rng), _blob((140, 100), 200, 3, rng)])
    merged = np.array(kmeans_center(pix, zeta=100))
    split = np.array(kmeans_center(pix, zeta=10))
    np.testing.assert_allclose(merged, [120.0, 100.0], atol=1.0)
    assert abs(split[0] - 120.0) > 15.0


@pytest.mark.parametrize("pix", [[[7, 9]], [[3, 4]] * 25])
def test_degenerate_inputs_return_the_point_without_warnings(pix):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert kmeans_center(pix) == (float(pix[0][0]), float(pix[0][1]))


def test_empty_or_malformed_pixels_raise_bad_input():
    with pytest.raises(BadInput):
        kmeans_center(np.zeros((0, 2)))
    with pytest.raises(BadInput):
        kmeans_center(np.zeros((5, 3)))


def test_large_objects_are_subsampled_deterministically():
    rng = np.random.default_rng(3)
    pix = _blob((160, 120), 20000, 8, rng)
    full = np.array(kmeans_center(pix, max_points=None))
    sub = np.array(kmeans_center(pix, max_points=2000))
    assert kmeans_center(pix, max_points=2000) == tuple(sub)
    assert np.linalg.norm(full - sub) < 1.0


def test_object_pixels_and_centers_per_id():
    seg = np.full((60, 80), NO_OBJECT, dtype=np.int32)
    seg[10:20, 5:15] = 3  # 100 pixels, centre (9.5, 14.5)
    seg[40:50, 60:70] = 8
    seg[0, 0] = 5  # a single pixel: below min_pixels
    groups = object_pixels(seg)
    assert sorted(groups) == [3, 5, 8]
    assert len(groups[3]) == 100 and np.all(seg[groups[3][:, 1], groups[3][:, 0]] == 3)
    centers = object_centers(seg, min_pixels=10)
    assert sorted(centers) == [3, 8]
    np.testing.assert_allclose(centers[3], (9.5, 14.5), atol=0.6)
    np.testing.assert_allclose(centers[8], (64.5, 44.5), atol=0.6)


def test_empty_segmentation_gives_no_centres():
    seg = np.full((24, 32), NO_OBJECT, dtype=np.int32)
    assert object_pixels(seg) == {}
    assert object_centers(seg) == {}


def test_numpy_two_means_matches_scikit_learn_on_recorded_views(world):
    """The NumPy K-Means picks the same Algorithm 1 centre as scikit-learn's KMeans on real head-camera views:
    identical (to 1e-6 px) in nearly every case, never more than one pixel apart (summation order differs)."""
    import numpy as np

    from meia.perception.centers import kmeans_center, object_pixels

    rng = np.random.default_rng(7)
    cases = []
    for _ in range(8):
        world.robot.set_base_pose(float(rng.uniform(2, 18)), float(rng.uniform(2, 12)), float(rng.uniform(-3, 3)))
        seg = world.robot.observe("head").segmentation
        cases += [pix for pix in object_pixels(seg).values() if len(pix) >= 20]
    assert len(cases) >= 200
    diff = np.array([np.max(np.abs(np.subtract(kmeans_center(p, backend="numpy"), kmeans_center(p, backend="sklearn"))))
                     for p in cases])
    assert diff.max() <= 1.0, diff.max()
    assert (diff < 1e-6).mean() >= 0.97, (diff < 1e-6).mean()


def test_batched_kmeans_picks_the_same_centres_as_one_object_at_a_time(world):
    """All objects of a view in one `two_means_batch`: the same Algorithm 1 centre as `kmeans_center`
    (NumPy, one object a call) in nearly every recorded case, never more than one pixel apart
    (segment sums run in another order, so a seeding tie can break the other way)."""
    from meia.perception.centers import kmeans_centers_batch

    rng = np.random.default_rng(11)
    diffs = []
    for _ in range(8):
        world.robot.set_base_pose(float(rng.uniform(2, 18)), float(rng.uniform(2, 12)), float(rng.uniform(-3, 3)))
        sets = [p for p in object_pixels(world.robot.observe("head").segmentation).values() if len(p) >= 20]
        for mp in (4000, 500):
            one = [kmeans_center(p, max_points=mp) for p in sets]
            batch = kmeans_centers_batch(sets, max_points=mp)
            diffs += [max(abs(a[0] - b[0]), abs(a[1] - b[1])) for a, b in zip(one, batch)]
    diffs = np.array(diffs)
    assert len(diffs) >= 400
    assert diffs.max() <= 1.0, diffs.max()
    assert (diffs < 1e-6).mean() >= 0.97, (diffs < 1e-6).mean()


def test_batched_kmeans_handles_single_pixel_objects_and_bad_input():
    from meia.perception.centers import kmeans_centers_batch

    rng = np.random.default_rng(4)
    sets = [np.array([[3, 4]] * 5), _blob((40, 50), 100, 5, rng), np.array([[7, 9]])]
    out = kmeans_centers_batch(sets)
    assert out[0] == (3.0, 4.0) and out[2] == (7.0, 9.0)
    np.testing.assert_allclose(out[1], kmeans_center(sets[1]))
    assert kmeans_centers_batch([]) == []
    with pytest.raises(BadInput):
        kmeans_centers_batch([np.zeros((0, 2))])
