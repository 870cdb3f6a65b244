"""Speed work on the memory changes no bit of what it builds.

The digests below are those of the memory built by commit 793cf4c (before the moved-test shortcut
and the per-axis quantiles) from the recorded route in ``data/replay_frames.npz``; the image memory's
was recorded again when its occupancy began to close gaps layer by layer (issue 9, the layered
closing and the lamp-shade fix of `_free_seen` change its occupancy and freed cells by design; the
compiled sixth pass, fdfb150, gives the same digest as the NumPy version of that change on 72a8a80). A change that
means to alter the memory's results must say so and record the new digests; one that only makes
the memory faster must leave them as they are.
"""

import numpy as np

from meia.perception import surface
from meia.perception.surface import SurfaceVoxels

from .replay import load_frames, memory_digests, replay

DIGESTS_793CF4C = {
    "language": "9833a3fbacc0636de4a6a6d191fd07a5819373b9c8c96638945146cd353f65a2",
    "image": "a8b63b3a62d2af3974ae74d63700e55c35e23a0dca34b13a09099aebf9f46a73",
}


def test_recorded_route_builds_the_same_memory_bit_for_bit(monkeypatch):
    frames, labels = load_frames()
    assert len(frames) == 14 and sum(o.segmentation is not None for o in frames) == 8
    calls = {True: 0, False: 0}
    original = SurfaceVoxels.surely_near

    def counted(self, *a, **k):
        r = original(self, *a, **k)
        calls[r] += 1
        return r

    monkeypatch.setattr(SurfaceVoxels, "surely_near", counted)
    memory, updated = replay(frames, labels)
    assert sum(len(u) for u in updated) == 329
    assert memory_digests(memory, updated) == DIGESTS_793CF4C
    assert calls[True] >= 50 and calls[False] >= 10, calls  # the shortcut was taken, and refused, on this route


def test_moved_shortcut_off_gives_the_same_memory(monkeypatch):
    """Without the shortcut every re-seen object's box is computed before the moved test: same memory."""
    frames, labels = load_frames()
    fast = memory_digests(*replay(frames, labels))
    monkeypatch.setattr(SurfaceVoxels, "surely_near", lambda self, *a, **k: False)
    assert memory_digests(*replay(frames, labels)) == fast


def test_surely_near_never_claims_a_point_outside_the_grown_box():
    """Random voxel sets and probe points: whenever `surely_near` says yes, the box says so too; and it
    says yes for points at the earlier centre while that centre is still inside the trimmed extent."""
    rng = np.random.default_rng(3)
    said_yes = 0
    for trial in range(300):
        s = SurfaceVoxels(0.02, 4000)
        s.add(rng.normal(0, rng.uniform(0.05, 1.0), (int(rng.integers(3, 400)), 3)) + rng.uniform(-2, 2, 3))
        s.robust_box(0.02)  # leaves the centre hint
        s.add(rng.normal(rng.uniform(-1, 1, 3), rng.uniform(0.01, 0.5), (int(rng.integers(1, 300)), 3)))
        xy = rng.uniform(-3, 3, (int(rng.integers(1, 6)), 2))
        if trial % 3 == 0:
            xy[0] = s._hint[:2]
        margin = float(rng.uniform(0.01, 0.6))
        yes = s.surely_near(xy[:, 0].copy(), xy[:, 1].copy(), margin, 0.02)
        centre, size = s.robust_box(0.02)
        lo, hi = centre[:2] - size[:2] / 2 - margin, centre[:2] + size[:2] / 2 + margin
        inside = np.all((xy >= lo) & (xy <= hi), axis=1).any()
        assert inside or not yes, trial
        said_yes += yes
    assert said_yes >= 50, said_yes


def test_quantiles_are_the_order_statistics_of_each_axis():
    rng = np.random.default_rng(5)
    for n in (1, 2, 3, 10, 57, 1000):
        c = rng.normal(size=(n, 3))
        c[rng.integers(0, n, n // 3)] = 0.5  # ties
        for t in (0.0, 0.02, 0.25, 0.49):
            lo, hi = surface._quantiles(c, t)
            srt = np.sort(c, axis=0)
            for q, got in ((t, lo), (1 - t, hi)):
                pos = q * (n - 1)
                f = int(np.floor(pos))
                a, b = srt[f], srt[min(f + 1, n - 1)]
                want = a + (b - a) * (pos - f) if pos > f else a
                assert np.array_equal(got, want), (n, t, q)
