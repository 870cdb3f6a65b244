"""Environmental Image Memory: outlier removal, occupancy from a synthetic view, floor plans, files."""

import numpy as np
import pytest
from PIL import Image

from meia.errors import BadInput
from meia.perception.image_memory import FREE, OCCUPIED, UNKNOWN, EnvironmentalImageMemory, remove_outliers

from meia.perception.synthetic import box, render

BOX = box(7, (5.0, 4.0, 0.4), (0.6, 0.6, 0.8), rgb=(220, 30, 30))


def test_statistical_outlier_removal_drops_outliers_and_keeps_inliers():
    rng = np.random.default_rng(0)
    g = np.arange(0, 1.2, 0.02)
    x, y = np.meshgrid(g, g)
    inliers = np.stack([x.ravel(), y.ravel(), 0.002 * rng.normal(size=x.size)], 1)
    inliers[:, :2] += rng.uniform(-0.004, 0.004, size=(len(inliers), 2))
    outliers = np.column_stack([rng.uniform(-1, 2.2, 40), rng.uniform(-1, 2.2, 40), rng.uniform(0.5, 2.0, 40)])
    pts = np.vstack([inliers, outliers])
    kept = remove_outliers(pts, nb_neighbors=20, std_ratio=2.0)
    n_in = len(inliers)
    assert np.sum(kept < n_in) >= 0.95 * n_in
    assert not np.any(kept >= n_in)


def test_occupancy_grid_from_a_box_on_the_floor():
    eim = EnvironmentalImageMemory()
    obs = render([BOX], (3.0, 4.0), 0.0, pitch=0.5)
    n = eim.update(obs)
    assert n > 1000
    occ = eim.occupancy()

    def at(x, y):
        r, c = eim.world_to_cell((x, y))
        return occ[r, c]

    assert at(5.0, 4.0) == OCCUPIED  # box top seen from above
    assert at(4.72, 3.9) == OCCUPIED  # its front face
    assert at(4.6, 3.9) == FREE  # the floor just in front of it
    assert at(4.4, 4.0) == FREE  # floor between robot and box
    assert at(3.8, 4.0) == UNKNOWN  # below the lower edge of the image
    assert at(4.5, 4.4) == FREE
    assert at(5.8, 4.0) == UNKNOWN  # in the box's shadow
    assert at(1.5, 4.0) == UNKNOWN  # behind the robot
    assert at(3.5, 10.0) == UNKNOWN  # outside the field of view
    assert at(3.0, 4.0) == UNKNOWN  # under the robot: its own footprint is never seen
    # every occupied cell lies on the box footprint (no phantom obstacles)
    rows, cols = np.nonzero(occ == OCCUPIED)
    xy = eim.cell_to_world(rows, cols)
    assert np.all((xy[:, 0] > 4.65) & (xy[:, 0] < 5.35) & (xy[:, 1] > 3.65) & (xy[:, 1] < 4.35))
    assert 0.0 < eim.coverage() < 0.2
    # every explored cell is known; the only known cells not explored are obstacle cells the closing
    # inferred beside observed ones (a face on a cell boundary marks both cells, see edge_tol)
    explored = eim.explored()
    assert np.all(occ[explored] != UNKNOWN)
    inferred = (occ != UNKNOWN) & ~explored
    assert np.all(occ[inferred] == OCCUPIED) and inferred.sum() <= 3
    from scipy import ndimage

    assert np.all(ndimage.binary_dilation(eim.obstacle_hits > 0, np.ones((3, 3), bool))[inferred])
    # the floor plan shows the box's colour at its cell, floor colour in front of it
    img = eim.floor_plan_image()[::-1]
    r, c = eim.world_to_cell((5.0, 4.0))
    assert tuple(img[r, c]) == (220, 30, 30)
    r, c = eim.world_to_cell((4.4, 4.0))
    assert tuple(img[r, c]) == (200, 200, 200)


def test_far_floor_is_free_without_holes_and_occlusion_is_respected():
    eim = EnvironmentalImageMemory()
    pole = box(5, (6.02, 7.02, 0.9), (0.1, 0.1, 1.8))
    eim.update(render([pole], (2.0, 7.0), 0.0))
    occ = eim.occupancy()
    xs = np.arange(4.5, 9.5, 0.05) + 0.025
    for y in (6.2, 7.6):  # far floor, sampled by few pixel rows per cell: still every cell seen
        rows, cols = eim.world_to_cell(np.stack([xs, np.full_like(xs, y)], 1))
        assert np.all(occ[rows, cols] == FREE)
    rows, cols = eim.world_to_cell(np.stack([np.arange(6.3, 8.0, 0.05), np.full(34, 7.02)], 1))
    assert np.all(occ[rows, cols] == UNKNOWN)  # the floor hidden behind the pole
    assert occ[eim.world_to_cell((5.98, 7.02))] == OCCUPIED  # its front face


def test_fusing_views_grows_explored_area_and_keeps_cloud_bounded():
    eim = EnvironmentalImageMemory()
    eim.update(render([BOX], (3.0, 4.0), 0.0))
    cov1, n1 = eim.coverage(), len(eim.point_cloud().points)
    eim.update(render([BOX], (3.0, 4.0), 0.0))  # the same view again adds no voxels
    assert len(eim.point_cloud().points) == n1
    eim.update(render([BOX], (7.0, 4.0), np.pi))
    assert eim.coverage() > cov1 + 0.05
    assert len(eim.point_cloud().points) > n1
    small = EnvironmentalImageMemory(max_cloud_points=500)
    small.update(render([BOX], (3.0, 4.0), 0.0))
    assert len(small.point_cloud().points) == 500


def test_package_exports_the_same_occupancy_values():
    import meia.perception as perception

    assert (perception.FREE, perception.OCCUPIED, perception.UNKNOWN) == (FREE, OCCUPIED, UNKNOWN)
    assert len({FREE, OCCUPIED, UNKNOWN}) == 3
    assert perception.EnvironmentalImageMemory is EnvironmentalImageMemory


def test_world_cell_conversions():
    eim = EnvironmentalImageMemory(resolution=0.1, margin=0.5)
    assert eim.shape == (150, 210)
    xy = np.array([[0.0, 0.0], [19.97, 13.02], [-0.45, 14.4]])
    rows, cols = eim.world_to_cell(xy)
    assert eim.in_grid(rows, cols).all()
    back = eim.cell_to_world(rows, cols)
    assert np.all(np.abs(back - xy) <= 0.05 + 1e-9)
    assert not eim.in_grid(*eim.world_to_cell(np.array([[-0.6, 3.0]])))[0]
    uv = eim.world_to_image(np.array([[-0.5, -0.5]]), scale=2)
    np.testing.assert_allclose(uv, [[0.0, 300.0]])


def test_holes_nan_and_inf_in_depth_do_not_reach_the_map():
    obs = render([BOX], (3.0, 4.0), 0.0)
    d = obs.depth.copy()
    rng = np.random.default_rng(0)
    d[rng.random(d.shape) < 0.2] = 0.0
    d[rng.random(d.shape) < 0.05] = np.nan
    d[rng.random(d.shape) < 0.05] = np.inf
    obs.depth = d
    eim = EnvironmentalImageMemory()
    assert eim.update(obs) > 500
    pts = np.asarray(eim.point_cloud().points)
    assert np.isfinite(pts).all() and len(pts) > 500
    assert not np.isnan(eim.height).any()
    obs.depth = np.zeros_like(d)  # nothing valid at all
    assert eim.update(obs) == 0


def test_floor_plan_pngs_and_npz_round_trip(tmp_path):
    eim = EnvironmentalImageMemory()
    eim.update(render([BOX], (3.0, 4.0), 0.0))
    plain = eim.save_floor_plan(tmp_path / "plan.png")
    objects = [{"id": 7, "name": "box_7", "position": (5.0, 4.0, 0.4)}]
    labeled = eim.save_labeled_floor_plan(tmp_path / "labeled.png", objects, scale=2)
    a = np.asarray(Image.open(plain).convert("RGB"))
    b = np.asarray(Image.open(labeled).convert("RGB"))
    assert a.shape == (*eim.shape, 3) and b.shape == (2 * eim.shape[0], 2 * eim.shape[1], 3)
    u, v = eim.world_to_image(np.array([[5.0, 4.0]]), scale=2)[0]
    assert tuple(b[int(v), int(u)]) == (255, 40, 40)  # the object's marker
    assert np.any(b[int(v) - 8:int(v) + 4, int(u) + 3:int(u) + 40] == [255, 255, 0])  # its label text
    eim.save_npz(tmp_path / "eim.npz")
    back = EnvironmentalImageMemory.load_npz(tmp_path / "eim.npz")
    for k in ("height", "color", "floor_hits", "obstacle_hits"):
        assert np.array_equal(getattr(back, k), getattr(eim, k))
    np.testing.assert_array_equal(np.asarray(back.point_cloud().points), np.asarray(eim.point_cloud().points))
    assert back.grid_info() == eim.grid_info()
    back.update(render([BOX], (7.0, 4.0), np.pi))  # a loaded map keeps fusing
    assert back.coverage() > eim.coverage()


def test_bad_npz_and_bad_grid_raise_bad_input(tmp_path):
    bad = tmp_path / "eim.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(BadInput, match="eim.npz"):
        EnvironmentalImageMemory.load_npz(bad)
    with pytest.raises(BadInput, match="not found"):
        EnvironmentalImageMemory.load_npz(tmp_path / "missing.npz")
    with pytest.raises(BadInput):
        EnvironmentalImageMemory(bounds=(5, 1, 0, 3))


def test_depth_edges_mark_the_far_side_of_a_silhouette_only():
    from meia.perception.image_memory import depth_edges

    floor_only = render([], (3.0, 4.0), 0.0)
    assert depth_edges(floor_only.depth).sum() == 0  # a plane seen at any slant has no edges
    obs = render([BOX], (3.0, 4.0), 0.0)
    edges = depth_edges(obs.depth)
    on_box = obs.segmentation == BOX.id
    assert edges.sum() > 50
    assert not np.any(edges & on_box)  # the nearer side (the box's own rim) is kept
    # every flagged pixel lies beside a box pixel (4-neighbour): the background just behind its outline
    near_box = np.zeros_like(on_box)
    near_box[1:] |= on_box[:-1]
    near_box[:-1] |= on_box[1:]
    near_box[:, 1:] |= on_box[:, :-1]
    near_box[:, :-1] |= on_box[:, 1:]
    assert np.all(near_box[edges])


def test_a_box_taken_away_frees_its_cells_and_one_still_there_stays():
    eim = EnvironmentalImageMemory()
    eim.update(render([BOX], (3.0, 4.0), 0.0))
    cell = eim.world_to_cell((5.0, 4.0))
    assert eim.occupancy()[cell] == OCCUPIED
    eim.update(render([BOX], (3.0, 4.0), 0.1))  # seen again where it is: still an obstacle
    assert eim.occupancy()[cell] == OCCUPIED and eim.freed_cells == 0
    eim.update(render([], (3.0, 4.0), 0.0))  # the box has been carried away: its floor is seen free
    occ = eim.occupancy()
    assert eim.freed_cells > 20
    assert occ[cell] == FREE and eim.freed_at[cell] == eim.frames == 3
    assert not np.any(occ == OCCUPIED)
    far = EnvironmentalImageMemory(free_range=1.0)  # too far to judge: the evidence stays
    far.update(render([BOX], (3.0, 4.0), 0.0))
    far.update(render([], (3.0, 4.0), 0.0))
    assert far.occupancy()[cell] == OCCUPIED and far.freed_cells == 0


def test_statistical_filter_drops_floating_spikes_and_judges_only_unconfirmed_voxels():
    obs = render([BOX], (3.0, 4.0), 0.0)
    clean = EnvironmentalImageMemory()
    clean.update(obs)
    d = obs.depth.copy()
    rng = np.random.default_rng(1)
    rows = rng.choice(np.arange(40, 230, 2), 12, replace=False)  # pixels on the stride-2 grid
    cols = rng.choice(np.arange(10, 310, 2), 12, replace=False)
    d[rows, cols] *= 0.45  # isolated returns in mid-air
    spiky = render([BOX], (3.0, 4.0), 0.0)
    spiky.depth = d
    eim = EnvironmentalImageMemory()
    eim.update(spiky)
    assert eim.outliers_removed >= clean.outliers_removed + 6
    assert np.array_equal(eim.obstacle_hits > 0, clean.obstacle_hits > 0)  # no spike became an obstacle
    # the same clean view again: the voxels it confirmed are not judged again, only the ones it rejected
    first, n_cloud = clean.outliers_removed, len(clean.point_cloud().points)
    clean.update(render([BOX], (3.0, 4.0), 0.0))
    assert clean.outliers_removed == 2 * first
    assert len(clean.point_cloud().points) == n_cloud


def test_occupancy_is_computed_once_per_map_state_and_returned_as_a_copy():
    eim = EnvironmentalImageMemory()
    eim.update(render([BOX], (3.0, 4.0), 0.0))
    a = eim.occupancy()
    a[:] = OCCUPIED  # the caller's copy
    b = eim.occupancy()
    assert not np.all(b == OCCUPIED)
    assert eim._occ_cache is not None
    eim.update(render([BOX], (7.0, 4.0), np.pi))
    assert eim._occ_cache is None and (eim.occupancy() != UNKNOWN).sum() > (b != UNKNOWN).sum()


def test_small_enclosed_holes_are_filled_and_open_gaps_are_not():
    from meia.perception.image_memory import fill_small_holes

    m = np.zeros((30, 30), bool)
    m[5:15, 5:15] = True
    m[8:11, 8:11] = False  # a 9-cell hole
    m[20:25, 5:25] = True
    m[22, 5:25] = False  # a slot open at both ends: not a hole
    out = fill_small_holes(m, 20)
    assert out[8:11, 8:11].all() and not out[22, 5:25].any()
    assert not fill_small_holes(m, 5)[9, 9]


def test_point_cloud_written_as_ply(tmp_path):
    import open3d as o3d

    eim = EnvironmentalImageMemory()
    eim.update(render([BOX], (3.0, 4.0), 0.0))
    path = eim.save_point_cloud(tmp_path / "cloud.ply")
    back = o3d.io.read_point_cloud(str(path))
    assert len(back.points) == len(eim.point_cloud().points) > 1000
    assert back.has_colors()


def test_a_face_on_a_cell_boundary_marks_both_cells():
    """The box's side faces at y = 3.7 and y = 4.3 lie on cell edges: with ``edge_tol`` the cells on both sides
    get obstacle evidence (the layout's cells touching the box), without it only the side the points
    rounded into."""
    obs = render([BOX], (3.0, 4.0), 0.0, pitch=0.5)
    on, off = EnvironmentalImageMemory(), EnvironmentalImageMemory(edge_tol=0.0)
    on.update(obs)
    off.update(obs)
    assert on.config()["edge_tol"] > 0
    for y in (3.675, 4.325):  # the rows of cells beyond the side faces y = 3.7 and y = 4.3
        r, _ = on.world_to_cell((5.0, y))
        assert on.obstacle_hits[r].sum() > 0 and off.obstacle_hits[r].sum() == 0
    assert (on.obstacle_hits > 0).sum() > (off.obstacle_hits > 0).sum()
    # nothing farther than the tolerance from the box is marked
    rows, cols = np.nonzero(on.obstacle_hits > 0)
    xy = on.cell_to_world(rows, cols)
    assert np.all((xy[:, 0] > 4.6) & (xy[:, 0] < 5.4) & (xy[:, 1] > 3.6) & (xy[:, 1] < 4.4))


def test_outlier_removal_drops_far_points_and_keeps_the_cluster():
    rng = np.random.default_rng(3)
    cluster, far = rng.normal(0, 0.3, (400, 3)), rng.uniform(-5, 5, (12, 3))
    far = far[np.linalg.norm(far, axis=1) > 3.0]
    kept = remove_outliers(np.concatenate([cluster, far]), 20, 2.0)
    assert not np.isin(np.arange(400, 400 + len(far)), kept).any()  # every far point goes
    assert np.isin(np.arange(400), kept).mean() > 0.95
    assert np.array_equal(remove_outliers(cluster[:15], 20, 2.0), np.arange(15))  # too few to judge: all kept


def test_layered_closing_needs_a_shared_layer_and_spares_what_a_view_saw_through():
    """The one-cell closing works slab by slab (two 5 cm layers): a seat (0.45-0.50 m) beside a table top
    (0.71-0.75 m) one cell apart shares no slab and the cell between stays free; two samples of one layer
    close it, unless a view saw through there. The bit arithmetic equals scipy's closing slab by slab."""
    from scipy import ndimage

    eim = EnvironmentalImageMemory()
    r, c = eim.world_to_cell((5.0, 4.0))
    eim.floor_hits[r - 5:r + 6, c - 5:c + 6] = 1
    seat, top = eim._layer_of(np.array([0.48, 0.73]))
    eim.obstacle_hits[r, c - 1] = eim.obstacle_hits[r, c + 1] = 1
    eim.layers[r, c - 1], eim.layers[r, c + 1] = 1 << int(seat), 1 << int(top)
    assert eim.occupancy()[r, c] == FREE
    eim.layers[r, c - 1] |= 1 << int(top)  # the seat's cell also holds something at the table's height
    eim._occ_cache = None
    assert eim.occupancy()[r, c] == OCCUPIED
    eim.through[r, c] = (1 << int(top)) | (1 << int(top - 1))  # ... and a view saw through the gap there
    eim._occ_cache = None
    assert eim.occupancy()[r, c] == FREE
    eim.layers[r + 3, c - 1] = eim.layers[r + 3, c + 1] = 1 << int(top)  # the same, nobody saw through
    eim._occ_cache = None
    assert eim.occupancy()[r + 3, c] == OCCUPIED
    ref = np.zeros(eim.shape, bool)
    slabs = eim.layers | (eim.layers >> 1)
    for b in range(eim.n_layers):
        m = ((slabs >> b) & 1).astype(bool)
        ref |= ndimage.binary_closing(m, np.ones((3, 3), bool)) & ~m & ~((eim.through >> b) & 1).astype(bool)
    assert np.array_equal(ref, eim._layer_closing())


def test_a_gap_seen_through_stays_open_and_one_never_seen_through_closes():
    """Two boxes 8 cm apart (a one-cell gap, its cell clear of both faces) seen along the gap: the view
    sees through the gap's column, so the closing leaves it free; without that evidence it closes."""
    boxes = [box(1, (4.835, 4.0, 0.25), (0.3, 0.6, 0.5)), box(2, (5.215, 4.0, 0.25), (0.3, 0.6, 0.5))]
    obs = render(boxes, (5.025, 2.0), np.pi / 2, pitch=0.5)
    seen, blind = EnvironmentalImageMemory(), EnvironmentalImageMemory(through_range=0.0)
    seen.update(obs)
    blind.update(obs)
    r, c = seen.world_to_cell((5.025, 4.0))
    for m in (seen, blind):
        assert m.obstacle_hits[r, c] == 0 and m.obstacle_hits[r, c - 1] > 0 and m.obstacle_hits[r, c + 1] > 0
    assert seen.through[r, c] != 0
    assert seen.occupancy()[r, c] != OCCUPIED
    assert blind.occupancy()[r, c] == OCCUPIED


def test_a_lamp_shade_above_the_fixed_test_heights_is_not_cleared():
    """`_free_seen` must see through a cell where its evidence lies too: a shade at 1.45-1.75 m on a thin
    pole is above every fixed test height; a close view pitched down (the shade above its image) sees the
    column below it clear, and cleared the shade's cells before the layers were kept."""
    shade = box(3, (5.0, 4.0, 1.6), (0.35, 0.35, 0.3))
    scene = [shade, box(4, (6.5, 4.0, 1.25), (0.1, 4.0, 2.5)), box(5, (5.0, 4.0, 0.75), (0.03, 0.03, 1.5))]
    far, near = render(scene, (1.0, 4.0), 0.0, pitch=0.0), render(scene, (3.4, 4.0), 0.0, pitch=0.5)
    assert 3 not in np.unique(near.segmentation)  # the near view does not see the shade
    kept, old = EnvironmentalImageMemory(), EnvironmentalImageMemory(layer_height=0.0)
    for m in (kept, old):
        m.update(far)
    r, c = kept.world_to_cell((5.0, 4.0))
    before = (kept.obstacle_hits[r - 4:r + 5, c - 4:c + 5] > 0).sum()
    assert before > 10
    for m in (kept, old):
        m.update(near)
    assert kept.freed_cells == 0 and (kept.obstacle_hits[r - 4:r + 5, c - 4:c + 5] > 0).sum() >= before
    assert old.freed_cells > 10  # the fixed heights alone call the shade's column empty
