"""Environmental Image Memory (EIM): fused coloured point cloud and its floor-plane projection.

For each RGB-D `Observation` (paper, "Environmental Image Memory"):

1. pixels on the far side of a depth discontinuity (`depth_edges`: the background just behind
   an object's outline, where real sensors return mixed depths) are dropped; the others are
   back-projected with the intrinsics (Eq. 1) and moved into the world with the camera pose
   (`camera_to_world_matrix`);
2. the points are cropped to the map (grid bounds, a height range, not the robot's own body);
3. statistical outlier removal (Open3D's ``remove_statistical_outlier`` rule, `remove_outliers`: a point whose mean
   distance to its ``nb_neighbors`` nearest neighbours exceeds the global mean of those
   distances by more than ``std_ratio`` standard deviations) runs where new points land: on
   the centroids of the view's ``outlier_voxel`` voxels, judged among all of them, decided for
   the voxels no earlier view confirmed; the points of rejected voxels are dropped;
4. the surviving points are fused into the global map, voxel down-sampled (``voxel_size``).

Everything in steps 1-3 is per frame, and the global map is updated incrementally (dense
voxel slots, floor cells already seen are not tested again), so one update costs the same
however large the map has grown. The map is:

* 2-D floor-plane grids (``resolution`` metres a cell): the height and colour of the
  highest point per cell up to the top of ``obstacle_band`` (the top-down floor plan; a
  ceiling would otherwise hide the room), counts of obstacle points (points in
  ``obstacle_band`` above the floor), and the views that first saw the cell's floor (each
  cell of the view's floor area is projected into the image and counts as seen where the
  pixel there shows that cell's floor, see `visible_floor_cells`, so the sparse far floor
  leaves no holes and a chair leg's foot paints no streak behind it); from them the occupancy
  grid (cached per map state) and the explored mask;
* the heights of the evidence: per cell, which ``layer_height`` layers of the obstacle band hold
  obstacle points (``layers``, bits) and which layers a view saw through (``through``, bits,
  `_see_through`): the one-cell closing of `occupancy` closes a gap only between samples of one
  layer and only where no view saw through that layer;
* obstacle evidence is not only added: a close view that sees through a cell's column clears
  it (`_free_seen`), so a chair carried away stops being an obstacle where it stood;
* a voxel-hashed colour cloud (dense voxel -> slot table), at most ``max_cloud_points``
  voxels, from which `point_cloud` builds an Open3D cloud on demand (`save_point_cloud`: PLY).

Grid indexing: ``grid[row, col]`` with ``col`` along world x and ``row`` along world y
(row 0 at the smallest y). Saved images are flipped so world +y points up.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from meia.errors import BadInput
from meia.perception import kernels as _k
from meia.perception.kernels import unique_inverse
from meia.perception.rows import add_rows, take_rows
from meia.perception.floor_plan import UNSEEN_COLOR, draw_labels, visible_floor_cells
from meia.perception.transforms import camera_to_world_matrix
from meia.sim.types import Observation

FREE, OCCUPIED, UNKNOWN = 0, 1, -1
"""Occupancy values (int8): floor seen and no obstacle / obstacle points seen / neither."""
EIM_FORMAT, EIM_VERSION = "meia-eim", 1
FREE_TEST_HEIGHTS = (0.15, 0.45, 0.75, 1.05)
"""Heights (m) of a cell's column that a view must see through to call the cell empty (`_free_seen`):
chair seats, table tops, chair backs and counters all cross one of them."""


def fill_small_holes(mask: np.ndarray, max_cells: int) -> np.ndarray:
    """``mask`` with every hole of at most ``max_cells`` cells filled: a region of non-mask cells
    (4-connected) enclosed by the mask and not touching the grid's border. Under a table the top
    hides the floor between the legs from the head camera, and the waist camera sees that floor:
    the enclosed patch is still not passable."""
    from scipy import ndimage

    lab, n = ndimage.label(~mask)
    if n == 0:
        return mask
    sizes = np.bincount(lab.reshape(-1), minlength=n + 1)
    small = sizes <= max_cells
    small[0] = False
    small[np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))] = False
    return mask | small[lab]


def depth_edges(depth: np.ndarray, ratio: float = 0.05) -> np.ndarray:
    """Pixels on the far side of a depth discontinuity, ``(H, W)`` bool.

    On a plane, inverse depth is an affine function of the pixel coordinates, so its second
    difference along a row or a column is zero whatever the plane's slant (a floor seen at a
    grazing angle is no edge). Where a pixel lies just behind a nearer surface (the
    background beside an object's silhouette, where a real sensor returns mixed depths and
    the colour of the one surface lands on the other) that second difference is large and
    positive: ``z[-1] + z[+1] - 2 z > ratio * z`` with ``z = 1 / depth``. The nearer side of
    the same jump has a negative second difference and is kept (thin chair legs survive).
    Holes (depth 0, NaN, inf) count as infinitely far. Border pixels are never edges.
    """
    d = np.asarray(depth, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(np.isfinite(d) & (d > 0), 1.0 / d, 0.0)
    out = np.zeros(z.shape, dtype=bool)
    if z.shape[0] >= 3:
        c = z[1:-1, :]
        out[1:-1, :] |= z[:-2, :] + z[2:, :] - 2.0 * c > ratio * c
    if z.shape[1] >= 3:
        c = z[:, 1:-1]
        out[:, 1:-1] |= z[:, :-2] + z[:, 2:] - 2.0 * c > ratio * c
    out &= z > 0
    return out


def remove_outliers(points: np.ndarray, nb_neighbors: int = 20, std_ratio: float = 2.0) -> np.ndarray:
    """Indices of the points kept by Open3D's statistical outlier removal, sorted.

    A point is kept when its mean distance to its ``nb_neighbors`` nearest points lies below
    the mean of those means plus ``std_ratio`` standard deviations.

    Args:
        points: ``(N, 3)`` points.
        nb_neighbors: ``n``, the number of nearest neighbours whose mean distance is taken.
        std_ratio: ``std_r``, the multiple of the global standard deviation allowed above
            the global mean distance. Lower removes more.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(pts) <= nb_neighbors:
        return np.arange(len(pts))
    import open3d as o3d  # noqa: PLC0415

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    _, ind = pcd.remove_statistical_outlier(nb_neighbors=int(nb_neighbors), std_ratio=float(std_ratio))
    return np.sort(np.asarray(ind, dtype=np.int64))


class EnvironmentalImageMemory:
    """The fused point cloud, floor plan and occupancy grid of the explored cafe.

    Args:
        bounds: ``(x_min, x_max, y_min, y_max)`` of the world the grid must cover, metres.
        margin: extra metres added on every side of ``bounds``.
        resolution: metres per grid cell.
        voxel_size: edge (metres) of the per-frame down-sampling and of the global cloud's voxels.
        nb_neighbors, std_ratio: statistical outlier removal (see `remove_outliers`).
        obstacle_band: ``(low, high)`` heights above the floor; points inside are obstacles,
            points below ``low`` are floor. Raise ``low`` if a bumpy floor shows up as obstacles.
        floor_min_z, cloud_max_z: points below / above these heights are dropped (noise
            under the floor, the ceiling).
        max_depth: depths beyond this (metres) are ignored.
        pixel_stride: use every n-th pixel in both directions (2 keeps a quarter; the
            voxel grid is usually coarser than the pixels anyway).
        self_radius: points within this horizontal distance of the robot's base centre are
            the robot itself and are dropped (0 keeps them).
        occupied_min_hits: obstacle points a cell needs to be `OCCUPIED` (raise it for noisy depth).
        close_gaps: fill one-cell gaps between obstacle cells (morphological closing) in
            `occupancy`, layer by layer when ``layer_height`` > 0 (`_layer_closing`); turn off to see
            the raw evidence.
        max_cloud_points: bound on the global cloud's voxels; new voxels beyond it are dropped.
        edge_ratio: threshold of `depth_edges` (pixels behind a nearer surface are dropped); 0 keeps all.
        free_range: a view clears the obstacle evidence of cells within this distance (metres)
            that it sees empty (`_free_seen`); 0 never clears (evidence only accumulates).
        outlier_voxel: edge (metres) of the coarse voxels the statistical filter judges.
        fill_holes: enclosed non-obstacle patches of at most this many cells count as obstacle
            in `occupancy` (`fill_small_holes`); 0 turns it off.
        edge_tol: an obstacle point this close (metres) to a cell edge counts in both cells (a face
            on a cell boundary touches both); 0 counts it in its own cell only.
        layer_height: thickness (metres) of the layers of the obstacle band whose evidence is kept
            per cell (at most 63 layers); 0 keeps none (the plain 2-D closing, fixed test heights only).
        through_range: cells within this distance (metres) of the camera are tested for
            free-space evidence at their neighbours' layers (`_see_through`); 0 never tests.
    """

    def __init__(
        self,
        bounds=(0.0, 20.0, 0.0, 14.0),
        *,
        margin: float = 1.0,
        resolution: float = 0.05,
        voxel_size: float = 0.05,
        nb_neighbors: int = 20,
        std_ratio: float = 2.0,
        obstacle_band=(0.05, 1.9),
        floor_min_z: float = -0.1,
        cloud_max_z: float = 3.0,
        max_depth: float = 10.0,
        pixel_stride: int = 2,
        self_radius: float = 0.3,
        occupied_min_hits: int = 1,
        close_gaps: bool = True,
        max_cloud_points: int = 2_000_000,
        edge_ratio: float = 0.05,
        free_range: float = 3.5,
        outlier_voxel: float = 0.15,
        fill_holes: int = 200,
        edge_tol: float = 0.003,
        layer_height: float = 0.05,
        through_range: float = 6.0,
    ):
        b = tuple(float(v) for v in bounds)
        if len(b) != 4 or not (b[0] < b[1] and b[2] < b[3]) or not resolution > 0 or not voxel_size > 0:
            raise BadInput(f"bad grid: bounds {bounds} (need x_min < x_max, y_min < y_max), resolution {resolution}")
        self.bounds, self.margin, self.resolution = b, float(margin), float(resolution)
        self.voxel_size, self.nb_neighbors, self.std_ratio = float(voxel_size), int(nb_neighbors), float(std_ratio)
        self.obstacle_band = (float(obstacle_band[0]), float(obstacle_band[1]))
        self.floor_min_z, self.cloud_max_z, self.max_depth = float(floor_min_z), float(cloud_max_z), float(max_depth)
        self.pixel_stride, self.self_radius = max(1, int(pixel_stride)), float(self_radius)
        self.occupied_min_hits, self.max_cloud_points = max(1, int(occupied_min_hits)), int(max_cloud_points)
        self.close_gaps = bool(close_gaps)
        self.edge_ratio, self.free_range = float(edge_ratio), float(free_range)
        if not outlier_voxel > 0:
            raise BadInput(f"outlier_voxel must be > 0, got {outlier_voxel}")
        self.outlier_voxel = float(outlier_voxel)
        self.fill_holes = max(0, int(fill_holes))
        self.edge_tol = max(0.0, float(edge_tol))
        self.layer_height, self.through_range = max(0.0, float(layer_height)), float(through_range)
        band = self.obstacle_band[1] - self.obstacle_band[0]
        self.n_layers = int(np.ceil(band / self.layer_height - 1e-9)) if self.layer_height > 0 else 0
        if self.n_layers > 63:
            raise BadInput(f"layer_height {layer_height} gives {self.n_layers} layers in the obstacle band (at most 63)")
        self.origin = (b[0] - self.margin, b[2] - self.margin)
        self.shape = (int(np.ceil((b[3] - b[2] + 2 * self.margin) / self.resolution)),
                      int(np.ceil((b[1] - b[0] + 2 * self.margin) / self.resolution)))
        v = self.voxel_size
        self._vshape = (int(np.ceil(self.shape[1] * self.resolution / v)) + 1,
                        int(np.ceil(self.shape[0] * self.resolution / v)) + 1,
                        int(np.ceil((self.cloud_max_z - self.floor_min_z) / v)) + 1)
        c = self.outlier_voxel
        self._cshape = (int(np.ceil(self.shape[1] * self.resolution / c)) + 1,
                        int(np.ceil(self.shape[0] * self.resolution / c)) + 1,
                        int(np.ceil((self.cloud_max_z - self.floor_min_z) / c)) + 1)
        self._corner = np.array([self.origin[0], self.origin[1], self.floor_min_z])
        self._vmax = np.array(self._vshape, dtype=np.int64) - 1
        self._cmax = np.array(self._cshape, dtype=np.int64) - 1
        self._pix_cache: dict = {}
        self._scratch = self._cscratch = None  # `unique_inverse`'s tables: voxel keys, coarse voxel keys
        self._mark = None  # `kernels.obstacle_cells`' scratch, one flag a cell
        self._dense = np.zeros((0, 3))
        self.clear()

    # --- state ---------------------------------------------------------------------------

    def clear(self) -> None:
        """Empty the map."""
        ny, nx = self.shape
        self.height = np.full((ny, nx), -np.inf, dtype=np.float32)
        self.color = np.zeros((ny, nx, 3), dtype=np.uint8)
        self.floor_hits = np.zeros((ny, nx), dtype=np.int32)
        self.obstacle_hits = np.zeros((ny, nx), dtype=np.int32)
        self.freed_at = np.full((ny, nx), -1, dtype=np.int32)  # `frames` when a view last saw the cell empty
        self.layers = np.zeros((ny, nx), dtype=np.int64)  # bit b: obstacle points at layer b of the cell's column
        self.through = np.zeros((ny, nx), dtype=np.int64)  # bit b: a view saw through layer b of the column
        self._slot_grid = np.full(int(np.prod(self._vshape)), -1, dtype=np.int32)  # voxel key -> slot
        self._size = 0
        self._confirmed = np.zeros(int(np.prod(self._cshape)), dtype=bool)  # coarse voxels past the filter
        self._keys = np.zeros(0, dtype=np.int64)
        self._xyz = np.zeros((0, 3))
        self._rgb = np.zeros((0, 3))
        self._n = np.zeros(0, dtype=np.int64)
        self.frames = 0
        self.freed_cells = 0
        self.outliers_removed = 0
        self._occ_cache = None

    def config(self) -> dict:
        """Constructor arguments (JSON-ready)."""
        return {"bounds": list(self.bounds), "margin": self.margin, "resolution": self.resolution,
                "voxel_size": self.voxel_size, "nb_neighbors": self.nb_neighbors, "std_ratio": self.std_ratio,
                "obstacle_band": list(self.obstacle_band), "floor_min_z": self.floor_min_z,
                "cloud_max_z": self.cloud_max_z, "max_depth": self.max_depth, "pixel_stride": self.pixel_stride,
                "self_radius": self.self_radius, "occupied_min_hits": self.occupied_min_hits,
                "close_gaps": self.close_gaps, "max_cloud_points": self.max_cloud_points,
                "edge_ratio": self.edge_ratio, "free_range": self.free_range, "outlier_voxel": self.outlier_voxel, "fill_holes": self.fill_holes,
                "edge_tol": self.edge_tol, "layer_height": self.layer_height, "through_range": self.through_range}

    def grid_info(self) -> dict:
        """Grid geometry and summary counts, for ``memory.json``."""
        return {"format": EIM_FORMAT, "version": EIM_VERSION, "config": self.config(),
                "origin": list(self.origin), "shape": list(self.shape), "frames": self.frames,
                "cloud_points": self._size, "coverage": self.coverage()}

    # --- geometry ------------------------------------------------------------------------

    def world_to_cell(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """World ``(N, 2)`` (or ``(2,)``) x, y to integer ``(rows, cols)``; may fall outside the grid."""
        xy = np.asarray(xy, dtype=float)
        single = xy.ndim == 1
        xy = xy.reshape(-1, 2)
        cols = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        rows = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        return (rows[0], cols[0]) if single else (rows, cols)

    def cell_to_world(self, rows, cols) -> np.ndarray:
        """Centres of cells ``(rows, cols)`` as world x, y: ``(N, 2)`` (``(2,)`` for scalars)."""
        r, c = np.asarray(rows, dtype=float), np.asarray(cols, dtype=float)
        xy = np.stack([self.origin[0] + (c.reshape(-1) + 0.5) * self.resolution,
                       self.origin[1] + (r.reshape(-1) + 0.5) * self.resolution], axis=1)
        return xy[0] if r.ndim == 0 else xy

    def in_grid(self, rows, cols) -> np.ndarray:
        """Whether cells lie inside the grid."""
        rows, cols = np.asarray(rows), np.asarray(cols)
        return (rows >= 0) & (rows < self.shape[0]) & (cols >= 0) & (cols < self.shape[1])

    def world_to_image(self, xy, scale: int = 1) -> np.ndarray:
        """World x, y to ``(u, v)`` pixel coordinates of the (flipped, scaled) floor-plan image."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        u = (xy[:, 0] - self.origin[0]) / self.resolution * scale
        v = (self.shape[0] - (xy[:, 1] - self.origin[1]) / self.resolution) * scale
        return np.stack([u, v], axis=1)

    # --- update --------------------------------------------------------------------------

    def frame_cloud(self, obs: Observation):
        """Steps 1-3 for one view as an Open3D cloud: the cropped, down-sampled, outlier-free world
        cloud (`frame_arrays` as ``open3d.geometry.PointCloud``)."""
        import open3d as o3d  # noqa: PLC0415

        pts, cols = self.frame_arrays(obs)
        pcd = o3d.geometry.PointCloud()
        if len(pts):
            pcd.points = o3d.utility.Vector3dVector(pts)
            pcd.colors = o3d.utility.Vector3dVector(cols)
        return pcd

    def frame_arrays(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Steps 1-3 for one view: the cropped, down-sampled, outlier-free world points and colours.

        Pixels on the far side of a depth discontinuity (`depth_edges`) are dropped before
        projection. The statistical filter then runs where new points land, at the cost its
        data deserves: the view's points are binned into ``outlier_voxel`` voxels; voxels that
        passed the filter in an earlier view are kept as they are, and the statistical filter
        (`remove_outliers`) judges the centroids of the others (a few hundred, not the ~19,000
        points of the view). The points of the rejected voxels are dropped; the rest, at pixel
        density, are the view's obstacle evidence (``self._dense``) and, voxel down-sampled to
        ``voxel_size``, its cloud: ``(points (N, 3), colours (N, 3) in 0..1)``.
        """
        pts, colors = self._frame_points(obs)
        self._dense = np.zeros((0, 3))
        self._frame_keys = None
        empty = (np.zeros((0, 3)), np.zeros((0, 3)))
        if len(pts) == 0:
            return empty
        pts, colors = self._filter_new(pts, colors)
        self._dense = pts
        if len(pts) == 0:
            return empty
        keys, inv = self._unique_voxels(self._voxel_keys(pts))
        n = len(keys)
        sums, cnt = _k.group_sums(inv, n, pts)
        cxyz = _k.divide_rows(sums, cnt)
        crgb = _k.divide_rows(_k.group_sums(inv, n, colors)[0], cnt)
        self._frame_keys = keys
        return cxyz, crgb

    def _unique_voxels(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``np.unique(keys, return_inverse=True)`` of a view's voxel keys (`unique_inverse` with a table
        the size of the voxel -> slot table; its untouched pages stay unmapped)."""
        if self._scratch is None:
            self._scratch = np.zeros(len(self._slot_grid), dtype=np.int32)
        return unique_inverse(keys, self._scratch)

    def _coarse_keys(self, pts: np.ndarray) -> np.ndarray:
        nx, ny, _ = self._cshape
        return _k.grid_keys(np.ascontiguousarray(pts, dtype=float), self._corner, self.outlier_voxel, nx, ny,
                            self._cmax)

    def _filter_new(self, pts: np.ndarray, colors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Statistical outlier removal for the view's coarse voxels not confirmed before (see `frame_cloud`)."""
        ck = self._coarse_keys(pts)
        if _k.all_set(self._confirmed, ck):
            return pts, colors  # every point lands where an earlier view confirmed the surface
        if self._cscratch is None:
            self._cscratch = np.zeros(len(self._confirmed), dtype=np.int32)
        keys, inv = unique_inverse(ck, self._cscratch)
        new = ~self._confirmed[keys]
        n_new = int(new.sum())
        n = len(keys)
        if n <= self.nb_neighbors:
            return pts, colors
        sums, cnt = _k.group_sums(inv, n, pts)
        cxyz = _k.divide_rows(sums, cnt)
        # judged among all the view's coarse voxels (the context), decided for the new ones only
        passed = np.zeros(n, dtype=bool)
        passed[remove_outliers(cxyz, self.nb_neighbors, self.std_ratio)] = True
        kept = np.flatnonzero(new & passed)
        keep_voxel = ~new
        keep_voxel[kept] = True
        self._confirmed[keys[kept]] = True
        self.outliers_removed += int(n_new - len(kept))
        return _k.keep_groups(inv, keep_voxel, pts, colors)

    def _frame_points(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Steps 1-2: the view's world points (edge pixels dropped, cropped to the map) and colours (0..1)."""
        depth = np.asarray(obs.depth, dtype=np.float32)
        rgb = np.asarray(obs.rgb)
        if depth.ndim != 2 or rgb.ndim != 3 or rgb.shape[:2] != depth.shape or rgb.shape[2] < 3:
            raise BadInput(f"rgb {rgb.shape} and depth {depth.shape} must be (H, W, 3) and (H, W)")
        M = camera_to_world_matrix(obs)
        s = self.pixel_stride
        K = obs.intrinsics
        key = (depth.shape, s, K.fx, K.fy, K.cx, K.cy)
        if key not in self._pix_cache:
            jj, ii = np.mgrid[0:depth.shape[0]:s, 0:depth.shape[1]:s]
            rays = np.stack([(ii - K.cx) / K.fx, (jj - K.cy) / K.fy, np.ones(ii.shape)], axis=-1)  # Eq. 1 per unit depth
            # per sampled pixel: its ray and its index in the full-size image (for the colour)
            self._pix_cache[key] = (rays.reshape(-1, 3), (jj * depth.shape[1] + ii).reshape(-1))
        rays, pixel = self._pix_cache[key]
        # the valid pixels off depth edges, times their rays (compiled); the pose's product in NumPy
        at, A = _k.frame_pixels(depth[::s, ::s], rays, np.float32(self.max_depth), float(self.edge_ratio))
        pts = A @ M[:3, :3].T + M[:3, 3]
        x0, y0 = self.origin
        x1, y1 = x0 + self.shape[1] * self.resolution, y0 + self.shape[0] * self.resolution
        base = np.asarray(obs.robot_T, dtype=float).reshape(3)
        return _k.crop_points(pts, at, pixel, rgb.reshape(-1, rgb.shape[2]), x0, x1, y0, y1, self.floor_min_z,
                              self.cloud_max_z, float(base[0]), float(base[1]), float(self.self_radius))

    def update(self, obs: Observation) -> int:
        """Fuse one RGB-D view into the map; returns the number of points fused."""
        pts, cols = self.frame_arrays(obs)
        self.frames += 1
        self._occ_cache = None
        if len(pts):
            self._fuse_floor(obs, pts)
            self._fuse_points(pts, cols)
            view_obstacles = self._fuse_obstacles(self._dense)
            self._free_seen(obs, view_obstacles)
            self._see_through(obs)
            self._fuse_cloud(pts, cols, self._frame_keys)
        return int(len(pts))

    def _fuse_floor(self, obs: Observation, pts: np.ndarray) -> None:
        """Floor evidence: every cell of the view's floor window whose floor the image shows."""
        floor = take_rows(pts, pts[:, 2] < self.obstacle_band[0])
        if len(floor) == 0:
            return
        rows, cols = self.world_to_cell(floor[:, :2])
        window = (max(int(rows.min()) - 2, 0), min(int(rows.max()) + 2, self.shape[0] - 1),
                  max(int(cols.min()) - 2, 0), min(int(cols.max()) + 2, self.shape[1] - 1))
        r, c, z, rgb = visible_floor_cells(obs.depth, obs.rgb, camera_to_world_matrix(obs), obs.intrinsics,
                                           self.origin, self.resolution, window,
                                           (self.floor_min_z, self.obstacle_band[0]), self.max_depth,
                                           skip=self.floor_hits > 0)
        if self.self_radius > 0 and len(r):
            xy = self.cell_to_world(r, c).reshape(-1, 2)
            far = np.hypot(xy[:, 0] - obs.robot_T[0], xy[:, 1] - obs.robot_T[1]) > self.self_radius
            r, c, z, rgb = r[far], c[far], z[far], rgb[far]
        lin = r * self.shape[1] + c
        self.floor_hits.reshape(-1)[lin] += 1
        self._merge_top(lin, z, rgb)

    def _fuse_points(self, pts: np.ndarray, cols: np.ndarray) -> None:
        """The top-down colour from the view's filtered points (those inside the grid, up to the top of the band)."""
        lin, z, rgb = _k.plan_samples(pts, cols, self.origin[0], self.origin[1], self.resolution, self.shape[0],
                                      self.shape[1], self.obstacle_band[1])
        self._merge_top(lin, z, rgb)

    def _fuse_obstacles(self, pts: np.ndarray) -> np.ndarray:
        """Obstacle evidence: outlier-free points (before down-sampling) inside the obstacle band.

        A point within ``edge_tol`` of a cell's edge counts in the cell across that edge too: a
        face that lies on a cell boundary (a wall, a table side aligned with the grid) touches both
        cells, and its points fall on either side of the boundary only by the depth's rounding.
        Counted in one compiled pass (`kernels.obstacle_cells`), which also sets the bit of each point's
        layer (`_layer_of`) in ``layers`` of every cell it counts in.

        Returns the linear indices of the cells this view put obstacle points in (ascending).
        """
        if len(pts) == 0:
            return np.zeros(0, dtype=np.int64)
        if self._mark is None:
            self._mark = np.zeros(self.shape[0] * self.shape[1], dtype=bool)
        lo, hi = self.obstacle_band
        return _k.obstacle_cells(np.ascontiguousarray(pts, dtype=float), lo, hi, self.origin[0], self.origin[1],
                                 self.resolution, self.edge_tol / self.resolution, self.shape[0], self.shape[1],
                                 self.obstacle_hits.reshape(-1), self._mark, self.layers.reshape(-1),
                                 self.layer_height if self.n_layers else 1.0, self.n_layers)

    def _layer_of(self, z: np.ndarray) -> np.ndarray:
        """Layer index (0 .. n_layers - 1) of heights in the obstacle band (the rule `kernels.obstacle_cells`
        applies to each obstacle point)."""
        b = np.floor((np.asarray(z) - self.obstacle_band[0]) / self.layer_height).astype(np.int64)
        return np.clip(b, 0, self.n_layers - 1)

    def _layer_points(self, bits: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(k, b, point)`` for every set bit ``b`` of ``bits[k]``, in order of ``k`` then ``b``: the point of
        cell ``k``'s column (centre ``xy[k]``) at the middle of layer ``b``, the top layer's middle kept inside
        the band (`kernels.layer_points`)."""
        lo, hi = self.obstacle_band
        top = lo + (self.n_layers - 1) * self.layer_height
        return _k.layer_points(np.ascontiguousarray(bits, dtype=np.int64), np.ascontiguousarray(xy, dtype=float),
                               float(lo), self.layer_height, self.n_layers, 0.5 * (top + hi))

    def _see_through(self, obs: Observation) -> None:
        """Free-space evidence for the gaps `occupancy` would close: for each cell next to obstacle
        evidence without evidence of its own, the slabs (`_slabs`) its neighbours hold are tested (the
        point of the cell's column at the layer's mid-height projected into the image and the depth
        there beyond it, as in `_free_seen`); a layer seen through is recorded in ``through`` and is not
        closed. The candidates, their points and the test are compiled (`kernels.through_candidates`,
        `kernels.layer_points`, `kernels.seen_through`); the camera-frame product stays in NumPy."""
        if not self.n_layers or self.through_range <= 0:
            return
        M = camera_to_world_matrix(obs)
        cam = M[:3, 3]
        r, c = self.world_to_cell(cam[:2])
        k = int(np.ceil(self.through_range / self.resolution))
        r0, r1 = max(r - k, 1), min(r + k + 1, self.shape[0] - 1)
        c0, c1 = max(c - k, 1), min(c + k + 1, self.shape[1] - 1)
        if r0 >= r1 or c0 >= c1:
            return
        lin, xy, todo = _k.through_candidates(self.layers.reshape(-1), self.through.reshape(-1), self.shape[1],
                                              int(r0), int(r1), int(c0), int(c1), self.origin[0], self.origin[1],
                                              self.resolution, float(cam[0]), float(cam[1]), self.through_range)
        if len(lin) == 0:
            return
        K = obs.intrinsics
        # only the columns the view may see (most candidates lie beside or behind the camera: none of
        # their points would pass `seen_through`, so leaving them out changes nothing)
        lin, xy, todo = self._in_view(M, K, xy, lin, xy, todo)
        if len(lin) == 0:
            return
        ci, li, pw = self._layer_points(todo, xy)
        ok = np.ones(len(ci), dtype=bool)
        pc = (pw - M[:3, 3]) @ M[:3, :3]
        _k.seen_through(np.ascontiguousarray(pc), np.asarray(obs.depth), K.fx, K.fy, K.cx, K.cy, K.width, K.height, ok)
        _k.or_bits(self.through.reshape(-1), lin[ci], li, ok)

    def _in_view(self, M: np.ndarray, K, xy: np.ndarray, *arrays: np.ndarray) -> tuple[np.ndarray, ...]:
        """`arrays` (one row per candidate cell at `xy`) cut to the cells whose obstacle-band column may
        project into the view of camera-to-world `M` with intrinsics `K` (`kernels.columns_in_view`)."""
        near = _k.columns_in_view(xy, self.obstacle_band[0], self.obstacle_band[1], M, K.fx, K.fy, K.cx, K.cy,
                                  float(K.width), float(K.height))
        return arrays if near.all() else tuple(a[near] for a in arrays)

    def _free_seen(self, obs: Observation, view_obstacles: np.ndarray) -> None:
        """Clear the obstacle evidence of cells this view sees empty (a moved chair's old place).

        Only cells that hold obstacle evidence, lie within ``free_range`` of the camera and are
        not next to a cell this view saw an obstacle in are tested. A cell is seen empty when
        the points of its column at every height of ``FREE_TEST_HEIGHTS``, and at the middle of
        every layer its evidence lies in (a lamp shade at 1.45-1.75 m is above all the fixed
        heights), project into the image and the depth there lies beyond them (the ray passes
        through the column and hits something farther): nothing stands in the cell as far as
        this view can tell.
        """
        if self.free_range <= 0:
            return
        M = camera_to_world_matrix(obs)
        cam = M[:3, 3]
        r, c = self.world_to_cell(cam[:2])
        k = int(np.ceil(self.free_range / self.resolution))
        r0, r1 = max(r - k, 0), min(r + k + 1, self.shape[0])
        c0, c1 = max(c - k, 0), min(c + k + 1, self.shape[1])
        if r0 >= r1 or c0 >= c1:
            return
        if self._mark is None:
            self._mark = np.zeros(self.shape[0] * self.shape[1], dtype=bool)
        # the candidate cells in one compiled pass (evidence, not next to this view's obstacles, in range)
        rows, cols, xy = _k.free_candidates(self.obstacle_hits.reshape(-1), self.shape[0], self.shape[1], int(r0),
                                            int(r1), int(c0), int(c1), np.asarray(view_obstacles, dtype=np.int64), self._mark,
                                            self.origin[0], self.origin[1], self.resolution, float(cam[0]),
                                            float(cam[1]), self.free_range)
        if len(rows) == 0:
            return
        K = obs.intrinsics
        # the columns out of the view's sight stay as they are (no test height of theirs would pass)
        rows, cols, xy = self._in_view(M, K, xy, rows, cols, xy)
        if len(rows) == 0:
            return
        depth = np.asarray(obs.depth)
        Rt, t = M[:3, :3].T, M[:3, 3]
        empty = np.ones(len(rows), dtype=bool)
        for h in FREE_TEST_HEIGHTS:
            pw = np.column_stack([xy, np.full(len(xy), h)])
            pc = (pw - t) @ Rt.T  # the camera frame in NumPy; the projection and depth test compiled
            _k.seen_through(np.ascontiguousarray(pc), depth, K.fx, K.fy, K.cx, K.cy, K.width, K.height, empty)
        if self.n_layers and empty.any():
            # and through every layer where the cell's evidence lies (a lamp shade at 1.6 m is above
            # all of FREE_TEST_HEIGHTS)
            e = np.flatnonzero(empty)
            ci, li, pw = self._layer_points(self.layers[rows[e], cols[e]], xy[e])
            if len(ci):
                ok = np.ones(len(ci), dtype=bool)
                _k.seen_through(np.ascontiguousarray((pw - t) @ Rt.T), depth, K.fx, K.fy, K.cx, K.cy, K.width,
                                K.height, ok)
                bad = np.zeros(len(e), dtype=bool)
                bad[ci[~ok]] = True
                empty[e[bad]] = False
        if empty.any():
            lin = rows[empty] * self.shape[1] + cols[empty]
            self.obstacle_hits.reshape(-1)[lin] = 0
            self.layers.reshape(-1)[lin] = 0
            self.freed_at.reshape(-1)[lin] = self.frames
            self.freed_cells += int(len(lin))

    def _merge_top(self, lin: np.ndarray, z: np.ndarray, rgb: np.ndarray) -> None:
        """Keep, per cell, the height and colour of the highest sample seen so far (`kernels.merge_top`)."""
        if len(lin) == 0:
            return
        _k.merge_top(self.height.reshape(-1), self.color.reshape(-1, 3), np.ascontiguousarray(lin, dtype=np.int64),
                     np.ascontiguousarray(z, dtype=float), np.ascontiguousarray(rgb, dtype=np.uint8))

    def _voxel_keys(self, pts: np.ndarray) -> np.ndarray:
        nx, ny, _ = self._vshape
        return _k.grid_keys(np.ascontiguousarray(pts, dtype=float), self._corner, self.voxel_size, nx, ny, self._vmax)

    def _fuse_cloud(self, pts: np.ndarray, cols: np.ndarray, keys: np.ndarray | None = None) -> None:
        """Add points to the global voxel cloud; ``keys``: their voxel keys when known to be one point a voxel."""
        if keys is not None and len(keys) == len(pts):
            xyz, rgb, cnt = pts, cols, np.ones(len(keys), dtype=np.int64)
        else:
            keys, inv = np.unique(self._voxel_keys(pts), return_inverse=True)
            n = len(keys)
            xyz = np.stack([np.bincount(inv, weights=pts[:, a], minlength=n) for a in range(3)], axis=1)
            rgb = np.stack([np.bincount(inv, weights=cols[:, a], minlength=n) for a in range(3)], axis=1)
            cnt = np.bincount(inv, minlength=n)
        need = min(self._size + len(keys), self.max_cloud_points)
        if need > len(self._n):
            cap = max(need, 2 * len(self._n), 4096)
            self._keys, self._xyz, self._rgb, self._n = (
                np.concatenate([a, np.zeros((cap - len(a),) + a.shape[1:], a.dtype)])
                for a in (self._keys, self._xyz, self._rgb, self._n))
        self._size = int(_k.cloud_add(self._slot_grid, np.asarray(keys, dtype=np.int64), np.ascontiguousarray(xyz),
                                      np.ascontiguousarray(rgb, dtype=float), np.asarray(cnt, dtype=np.int64), self._keys,
                                      self._xyz, self._rgb,
                                      self._n, self._size, self.max_cloud_points))

    # --- views ---------------------------------------------------------------------------

    def occupancy(self) -> np.ndarray:
        """``(rows, cols)`` int8 grid of `FREE`, `OCCUPIED`, `UNKNOWN` (a copy; computed once per map state)."""
        if self._occ_cache is None:
            occ = np.full(self.shape, UNKNOWN, dtype=np.int8)
            occ[self.floor_hits > 0] = FREE
            obstacle = self.obstacle_hits >= self.occupied_min_hits
            if self.close_gaps and self.n_layers:
                obstacle = obstacle | self._layer_closing()
            elif self.close_gaps:
                # fill one-cell gaps between obstacle samples (under a table top the floor shows
                # between sparse top points, but the space is not passable)
                from scipy import ndimage

                obstacle = ndimage.binary_closing(obstacle, structure=np.ones((3, 3), bool)) | obstacle
            if self.fill_holes:
                obstacle = fill_small_holes(obstacle, self.fill_holes)
            occ[obstacle] = OCCUPIED
            self._occ_cache = occ
        return self._occ_cache.copy()

    def _slabs(self) -> np.ndarray:
        """Per cell, bit ``b`` set when the cell holds evidence at layer ``b`` or ``b + 1``: the slabs
        two layers thick (overlapping) that `_layer_closing` closes in."""
        return self.layers | (self.layers >> 1)

    def _layer_closing(self) -> np.ndarray:
        """Cells a one-cell closing (3x3) adds slab by slab (`_slabs`: two layers, 10 cm by default), less
        the slabs a view saw through (bit ``b`` of ``through``: the middle of layer ``b``).

        Two samples of the same slab one cell apart (a table top seen sparsely from afar, the
        holes its plates and cups shade) close the cell between them; a chair seat (0.45-0.50 m)
        and the table top beside it (0.71-0.75 m) share no slab, so the gap between a tucked
        chair and its table stays open, and so does a gap between two chairs once a view has
        seen through it at the seats' height (`_see_through`). All layers at once, as bits: the
        dilation is the OR of the nine shifted masks, the erosion the AND (outside the grid
        counts as empty, as in ``scipy.ndimage.binary_closing``)."""
        L = self._slabs()
        ny, nx = self.shape
        pad = np.zeros((ny + 4, nx + 4), dtype=np.int64)
        pad[2:-2, 2:-2] = L
        dil = np.zeros((ny + 2, nx + 2), dtype=np.int64)
        for dr in (0, 1, 2):
            for dc in (0, 1, 2):
                dil |= pad[dr:dr + ny + 2, dc:dc + nx + 2]
        dil[0, :] = dil[-1, :] = 0  # the grid's border rows and columns erode against the outside
        dil[:, 0] = dil[:, -1] = 0
        ero = np.full((ny, nx), -1, dtype=np.int64)
        for dr in (0, 1, 2):
            for dc in (0, 1, 2):
                ero &= dil[dr:dr + ny, dc:dc + nx]
        return (ero & ~L & ~self.through) != 0

    def explored(self) -> np.ndarray:
        """Cells whose floor or obstacles have been seen (bool)."""
        return (self.floor_hits > 0) | (self.obstacle_hits > 0)

    def coverage(self) -> float:
        """Fraction of the cells inside ``bounds`` (margin excluded) that are explored."""
        m = int(round(self.margin / self.resolution))
        inner = self.explored()[m:self.shape[0] - m, m:self.shape[1] - m]
        return float(inner.mean()) if inner.size else 0.0

    def floor_plan_image(self) -> np.ndarray:
        """Top-down colour image ``(rows, cols, 3)`` uint8, world +y up; unseen cells `UNSEEN_COLOR`."""
        img = self.color.copy()
        img[~np.isfinite(self.height)] = UNSEEN_COLOR
        return img[::-1]

    def save_floor_plan(self, path, scale: int = 1) -> Path:
        """Write the floor plan as PNG, each cell ``scale`` x ``scale`` pixels."""
        from PIL import Image

        img = Image.fromarray(self.floor_plan_image())
        if scale > 1:
            img = img.resize((img.width * scale, img.height * scale), Image.NEAREST)
        img.save(path)
        return Path(path)

    def save_labeled_floor_plan(self, path, objects, scale: int = 2) -> Path:
        """Write the floor plan with each object's id and name drawn at its position.

        Args:
            path: PNG file to write.
            objects: `ObjectEntry` items (or mappings with ``id``, ``name``, ``position``).
            scale: pixels per cell edge (labels need room).
        """
        return draw_labels(self.floor_plan_image(), objects, lambda xy: self.world_to_image(xy, scale), scale, path)

    def point_cloud(self):
        """The fused global cloud (voxel centroids with mean colours) as a new ``open3d.geometry.PointCloud``."""
        import open3d as o3d  # noqa: PLC0415

        n = self._size
        pcd = o3d.geometry.PointCloud()
        if n:
            cnt = self._n[:n, None].astype(float)
            pcd.points = o3d.utility.Vector3dVector(self._xyz[:n] / cnt)
            pcd.colors = o3d.utility.Vector3dVector(np.clip(self._rgb[:n] / cnt, 0.0, 1.0))
        return pcd

    def save_point_cloud(self, path) -> Path:
        """Write the fused cloud as a binary PLY (Open3D), for Open3D's viewer, MeshLab or CloudCompare."""
        import open3d as o3d  # noqa: PLC0415

        path = Path(path)
        if not o3d.io.write_point_cloud(str(path), self.point_cloud(), write_ascii=False):
            raise BadInput(f"cannot write point cloud {path}")
        return path

    # --- persistence ---------------------------------------------------------------------

    def save_npz(self, path) -> Path:
        """Write grids, cloud and config to a compressed ``.npz``."""
        n = self._size
        np.savez_compressed(path, config=np.array(json.dumps(self.config())), frames=np.array(self.frames),
                            height=self.height, color=self.color, floor_hits=self.floor_hits,
                            obstacle_hits=self.obstacle_hits, layers=self.layers, through=self.through,
                            keys=self._keys[:n], xyz=self._xyz[:n],
                            rgb=self._rgb[:n], n=self._n[:n])
        return Path(path)

    @classmethod
    def load_npz(cls, path) -> "EnvironmentalImageMemory":
        """Read a file written by `save_npz`; missing or corrupt files raise `BadInput`."""
        path = Path(path)
        if not path.is_file():
            raise BadInput(f"image memory file not found: {path}")
        try:
            with np.load(path, allow_pickle=False) as z:
                mem = cls(**json.loads(str(z["config"])))
                grids = {k: z[k] for k in ("height", "color", "floor_hits", "obstacle_hits")}
                for k, g in grids.items():
                    if g.shape[:2] != mem.shape:
                        raise ValueError(f"{k} has shape {g.shape}, grid is {mem.shape}")
                    setattr(mem, k, g.astype(getattr(mem, k).dtype))
                if "layers" in z.files and "through" in z.files:
                    for k in ("layers", "through"):
                        if z[k].shape != mem.shape:
                            raise ValueError(f"{k} has shape {z[k].shape}, grid is {mem.shape}")
                        setattr(mem, k, z[k].astype(np.int64))
                else:  # written before the layers were kept: the plain closing, as then
                    mem.layer_height, mem.n_layers = 0.0, 0
                mem.frames = int(z["frames"])
                mem._occ_cache = None
                mem._keys, mem._xyz, mem._rgb, mem._n = z["keys"], z["xyz"], z["rgb"], z["n"]
        except BadInput:
            raise
        except Exception as exc:  # zip, pickle, json, key and shape errors all mean a bad file
            raise BadInput(f"cannot read image memory {path}: {type(exc).__name__}: {exc}") from None
        if not (len(mem._keys) == len(mem._xyz) == len(mem._rgb) == len(mem._n)):
            raise BadInput(f"cannot read image memory {path}: cloud arrays differ in length")
        mem._size = len(mem._keys)
        mem._slot_grid[mem._keys] = np.arange(mem._size, dtype=np.int32)
        if mem._size:
            cnt = mem._n[:, None].astype(float)
            mem._confirmed[mem._coarse_keys(mem._xyz / np.maximum(cnt, 1))] = True
        return mem
