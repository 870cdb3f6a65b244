"""Compiled per-point loops of the perception (numba, `meia.perception._jit.njit`).

Each kernel computes what the NumPy code it replaces computed, with the same float operations in
the same order (NumPy's ``bincount`` / ``cumsum`` sums run in index order, and so do these loops),
so the memory they build is the same bit for bit; `tests/perception/test_kernels.py` checks each one
against the NumPy expression it replaces.
"""

from __future__ import annotations

import math

import numpy as np

from meia.perception._jit import njit


# --- Algorithm 1: two-cluster K-Means for all objects of a view ---------------------------------


@njit
def two_means_sets(X, starts, sizes, u0, u1, u2, max_iter, tol):
    """`meia.perception.centers.two_means_concat` per set, in one compiled pass: ``(G, 2, 2)`` centres.

    ``X`` (N, 2) float64, set ``g`` is ``X[starts[g]:starts[g] + sizes[g]]`` (sets one after the
    other, each with at least two distinct points); ``u0, u1, u2``: the seeding draws. The same
    steps as the NumPy batch: centring by the set's mean, greedy k-means++ seeding (the candidates
    searched in the running sum of the squared distances over all sets, as ``np.cumsum`` gives it),
    Lloyd iterations until the labels stop changing or the centre shift is at most ``tol`` x the
    mean variance.
    """
    N = X.shape[0]
    G = sizes.shape[0]
    out = np.empty((G, 2, 2))
    Xc = np.empty((N, 2))
    sq = np.empty(N)
    d0 = np.empty(N)
    cum = np.empty(N)
    mean = np.empty((G, 2))
    tot = np.empty((G, 2))
    tol_abs = np.empty(G)
    firsts = np.empty(G, np.int64)
    run = 0.0
    for g in range(G):  # centring, the first centre, its squared distances, their running sum
        a, n = starts[g], sizes[g]
        s0 = 0.0
        s1 = 0.0
        for p in range(a, a + n):
            s0 += X[p, 0]
            s1 += X[p, 1]
        m0, m1 = s0 / n, s1 / n
        mean[g, 0], mean[g, 1] = m0, m1
        q0 = 0.0
        q1 = 0.0
        t0 = 0.0
        t1 = 0.0
        for p in range(a, a + n):
            x0 = X[p, 0] - m0
            x1 = X[p, 1] - m1
            Xc[p, 0], Xc[p, 1] = x0, x1
            q0 += x0 * x0
            q1 += x1 * x1
            t0 += x0
            t1 += x1
            sq[p] = x0 * x0 + x1 * x1
        tot[g, 0], tot[g, 1] = t0, t1
        v0 = q0 / n - (t0 / n) ** 2
        v1 = q1 / n - (t1 / n) ** 2
        tol_abs[g] = (v0 + v1) / 2.0 * tol
        f = np.int64(math.floor(u0 * n))
        if f > n - 1:
            f = n - 1
        first = a + f
        firsts[g] = first
        f0, f1, sf = Xc[first, 0], Xc[first, 1], sq[first]
        for p in range(a, a + n):
            v = sq[p] - 2.0 * (Xc[p, 0] * f0 + Xc[p, 1] * f1) + sf
            if v < 0.0:
                v = 0.0
            d0[p] = v
            run += v
            cum[p] = run
    for g in range(G):
        a, n = starts[g], sizes[g]
        base = 0.0 if a == 0 else cum[a - 1]
        pot = 0.0
        for p in range(a, a + n):
            pot += d0[p]
        best = -1
        best_pot = 0.0
        for r in (u1, u2):
            target = base + r * pot
            c = a + n - 1
            for p in range(a, a + n):  # the first index whose running sum reaches the target
                if cum[p] >= target:
                    c = p
                    break
            c0, c1, sc = Xc[c, 0], Xc[c, 1], sq[c]
            cp = 0.0
            for p in range(a, a + n):
                v = sq[p] - 2.0 * (Xc[p, 0] * c0 + Xc[p, 1] * c1) + sc
                if v < 0.0:
                    v = 0.0
                cp += d0[p] if d0[p] < v else v
            if best < 0 or cp < best_pot:
                best, best_pot = c, cp
        first = firsts[g]
        a00, a01 = Xc[first, 0], Xc[first, 1]
        a10, a11 = Xc[best, 0], Xc[best, 1]
        t0, t1 = tot[g, 0], tot[g, 1]
        labels = np.zeros(n, np.bool_)
        have_old = False
        for _ in range(max_iter):
            w0 = 2.0 * (a00 - a10)
            w1 = 2.0 * (a01 - a11)
            b = (a00 * a00 + a01 * a01) - (a10 * a10 + a11 * a11)
            n1 = 0
            s0 = 0.0
            s1 = 0.0
            changed = False
            for k in range(n):
                p = a + k
                lab = Xc[p, 0] * w0 + Xc[p, 1] * w1 < b
                if lab != labels[k]:
                    changed = True
                    labels[k] = lab
                if lab:
                    n1 += 1
                    s0 += Xc[p, 0]
                    s1 += Xc[p, 1]
            b00, b01, b10, b11 = a00, a01, a10, a11
            if n1 > 0:
                b10, b11 = s0 / n1, s1 / n1
                if n1 < n:
                    b00, b01 = (t0 - s0) / (n - n1), (t1 - s1) / (n - n1)
            else:
                b00, b01 = t0 / n, t1 / n
            e0, e1, e2, e3 = (b00 - a00) ** 2, (b01 - a01) ** 2, (b10 - a10) ** 2, (b11 - a11) ** 2
            shift = e0 + ((e1 + e2) + e3)  # NumPy's reduction of four: the first, then the rest
            a00, a01, a10, a11 = b00, b01, b10, b11
            if (have_old and not changed) or shift <= tol_abs[g]:
                break
            have_old = True
        out[g, 0, 0], out[g, 0, 1] = a00 + mean[g, 0], a01 + mean[g, 1]
        out[g, 1, 0], out[g, 1, 1] = a10 + mean[g, 0], a11 + mean[g, 1]
    return out


@njit
def algorithm1_sets(C, starts, sizes, zeta, u0, u1, u2, max_iter, tol):
    """Algorithm 1's centre for each set of ``C`` (N, 2): the set's pixel when all its pixels are one,
    else the first K-Means centre when the two lie more than ``zeta`` apart, else their mean."""
    G = sizes.shape[0]
    out = np.empty((G, 2))
    todo = np.zeros(G, np.bool_)
    m = 0
    nt = 0
    for g in range(G):
        a, n = starts[g], sizes[g]
        same = True
        for p in range(a + 1, a + n):
            if C[p, 0] != C[a, 0] or C[p, 1] != C[a, 1]:
                same = False
                break
        out[g, 0], out[g, 1] = C[a, 0], C[a, 1]
        if not same:
            todo[g] = True
            m += n
            nt += 1
    if nt == 0:
        return out
    X = np.empty((m, 2))
    st = np.empty(nt, np.int64)
    sz = np.empty(nt, np.int64)
    q = 0
    t = 0
    for g in range(G):
        if todo[g]:
            st[t], sz[t] = q, sizes[g]
            for p in range(starts[g], starts[g] + sizes[g]):
                X[q, 0], X[q, 1] = C[p, 0], C[p, 1]
                q += 1
            t += 1
    cen = two_means_sets(X, st, sz, u0, u1, u2, max_iter, tol)
    t = 0
    for g in range(G):
        if todo[g]:
            dx = cen[t, 0, 0] - cen[t, 1, 0]
            dy = cen[t, 0, 1] - cen[t, 1, 1]
            if math.sqrt(dx * dx + dy * dy) > zeta:
                out[g, 0], out[g, 1] = cen[t, 0, 0], cen[t, 0, 1]
            else:
                out[g, 0] = (cen[t, 0, 0] + cen[t, 1, 0]) / 2.0
                out[g, 1] = (cen[t, 0, 1] + cen[t, 1, 1]) / 2.0
            t += 1
    return out


# --- sums in NumPy's order ----------------------------------------------------------------------


@njit
def _pairwise(a, lo, n, col):
    """NumPy's pairwise sum of ``a[lo:lo + n, col]`` (``pairwise_sum`` of its float loops: sequential
    below 8 items, eight running sums up to 128, halves above)."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i, col]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[lo, col], a[lo + 1, col], a[lo + 2, col], a[lo + 3, col]
        r4, r5, r6, r7 = a[lo + 4, col], a[lo + 5, col], a[lo + 6, col], a[lo + 7, col]
        i = 8
        stop = n - n % 8
        while i < stop:
            p = lo + i
            r0 += a[p, col]
            r1 += a[p + 1, col]
            r2 += a[p + 2, col]
            r3 += a[p + 3, col]
            r4 += a[p + 4, col]
            r5 += a[p + 5, col]
            r6 += a[p + 6, col]
            r7 += a[p + 7, col]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[lo + i, col]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise(a, lo, n2, col) + _pairwise(a, lo + n2, n - n2, col)


@njit
def _reduce_rows(a, lo, n, col):
    """``np.add.reduce(a[lo:lo + n, col])`` as ``np.add.reduceat`` computes a segment: the first item,
    plus the pairwise sum of the others."""
    if n == 1:
        return a[lo, col]
    return a[lo, col] + _pairwise(a, lo + 1, n - 1, col)


# --- sorting integer keys ----------------------------------------------------------------------


@njit
def radix_order(vals, n):
    """The indices ``0..n-1`` ordered by ``vals[:n]`` (int64): a stable LSD radix sort of ``vals - min``
    (at most 11-bit digits, as few passes as the span needs; an insertion sort below 48 values). The
    same order as ``np.argsort(vals[:n], kind="stable")``, hence as ``np.argsort`` when the values are
    distinct, and ``vals[order]`` is ``np.sort(vals[:n])``."""
    order = np.arange(n)
    if n < 48:
        for i in range(1, n):
            o = order[i]
            v = vals[o]
            j = i - 1
            while j >= 0 and vals[order[j]] > v:
                order[j + 1] = order[j]
                j -= 1
            order[j + 1] = o
        return order
    lo = vals[0]
    hi = vals[0]
    for i in range(1, n):
        v = vals[i]
        if v < lo:
            lo = v
        elif v > hi:
            hi = v
    span = hi - lo
    bits = 0
    while bits < 63 and (span >> bits) > 0:
        bits += 1
    passes = (bits + 10) // 11
    if passes == 0:
        return order
    w = (bits + passes - 1) // passes
    mask = (np.int64(1) << w) - 1
    tmp = np.empty(n, np.int64)
    hist = np.empty((np.int64(1) << w) + 1, np.int64)
    shift = 0
    for _ in range(passes):
        hist[:] = 0
        for i in range(n):
            hist[((vals[order[i]] - lo) >> shift & mask) + 1] += 1
        for b in range(hist.shape[0] - 1):
            hist[b + 1] += hist[b]
        for i in range(n):
            o = order[i]
            d = (vals[o] - lo) >> shift & mask
            tmp[hist[d]] = o
            hist[d] += 1
        order, tmp = tmp, order
        shift += w
    return order


# --- the language memory's surface voxels --------------------------------------------------------

_OFFSET = 1 << 20
_MASK = (1 << 21) - 1


@njit
def _voxel_key(x, y, z, w, v):
    """`surface._keys` of the point ``(x, y, z) / w`` (``w`` 1 for a point itself, a voxel's count for its
    centroid ``sums / count``) at voxel edge ``v``: ``floor(p / v)`` per axis, offset, clipped, packed
    in 63 bits."""
    k = np.int64(0)
    for a in range(3):
        c = x if a == 0 else (y if a == 1 else z)
        if w != 1.0:
            c = c / w
        i = np.int64(math.floor(c / v)) + _OFFSET
        if i < 0:
            i = 0
        elif i > _MASK:
            i = _MASK
        k = (k << 21) | i
    return k


@njit
def _key_order(ukeys, u, lkeys):
    """``np.argsort(ukeys[:u])`` for distinct packed voxel keys: the keys order their voxels' (ix, iy, iz)
    lexicographically, and so does the compact index ``((ix - x0) * ny + (iy - y0)) * nz + (iz - z0)``
    over their bounding box, which `radix_order` sorts in a few passes (``np.argsort`` itself when
    the box is too large for that index)."""
    if u < 48:
        return radix_order(ukeys, u)
    x0 = y0 = z0 = _MASK
    x1 = y1 = z1 = 0
    for i in range(u):
        k = ukeys[i]
        x, y, z = k >> 42, (k >> 21) & _MASK, k & _MASK
        x0, x1 = min(x0, x), max(x1, x)
        y0, y1 = min(y0, y), max(y1, y)
        z0, z1 = min(z0, z), max(z1, z)
    ny, nz = y1 - y0 + 1, z1 - z0 + 1
    if (x1 - x0 + 1) * ny * nz > (np.int64(1) << 44):
        return np.argsort(ukeys[:u])
    for i in range(u):
        k = ukeys[i]
        lkeys[i] = ((k >> 42) - x0) * ny * nz + (((k >> 21) & _MASK) - y0) * nz + ((k & _MASK) - z0)
    return radix_order(lkeys, u)


@njit
def bin_groups(P, starts, sizes, voxels):
    """Each group's points (``P[starts[g]:starts[g] + sizes[g]]``) binned into voxels of edge ``voxels[g]``:
    ``(keys, groups, rows)``, the distinct keys of each group ascending (groups one after the other),
    and per voxel ``(sum x, sum y, sum z, count)``.

    What `meia.perception.language_memory` computed with NumPy (the keys of `surface._keys`, ``np.lexsort((keys, g))``
    and ``np.add.reduceat``): the same keys (``floor(p / voxel)`` per axis, offset, clipped, packed in
    63 bits), the points of a voxel in their original order (the sort is stable) and their sums in
    ``reduceat``'s order.
    """
    N = P.shape[0]
    G = sizes.shape[0]
    keys = np.empty(N, np.int64)
    for g in range(G):
        v = voxels[g]
        for p in range(starts[g], starts[g] + sizes[g]):
            keys[p] = _voxel_key(P[p, 0], P[p, 1], P[p, 2], 1.0, v)
    out_k = np.empty(N, np.int64)
    out_g = np.empty(N, np.int64)
    rows = np.empty((N, 4))
    cap = 16
    bits = 4
    while cap < 2 * (sizes.max() if G else 1):
        cap *= 2
        bits += 1
    shift = np.uint64(64 - bits)
    table_k = np.empty(cap, np.int64)
    table_s = np.full(cap, -1, np.int64)
    slot = np.empty(N, np.int64)
    ukeys = np.empty(N, np.int64)
    cnt = np.empty(N + 1, np.int64)
    member = np.empty(N, np.int64)
    pts = np.empty((N, 3))
    lkeys = np.empty(N, np.int64)
    m = 0
    for g in range(G):
        a, n = starts[g], sizes[g]
        if n == 0:
            continue
        # the group's distinct keys, in order of first appearance (an open-addressing hash table)
        u = 0
        for p in range(a, a + n):
            k = keys[p]
            h = np.int64((np.uint64(k) * np.uint64(11400714819323198485)) >> shift)  # Fibonacci hashing
            while table_s[h] >= 0 and table_k[h] != k:
                h = (h + 1) & (cap - 1)
            if table_s[h] < 0:
                table_k[h], table_s[h] = k, u
                ukeys[u] = k
                u += 1
            slot[p] = table_s[h]
        for p in range(a, a + n):  # empty the table for the next group
            k = keys[p]
            h = np.int64((np.uint64(k) * np.uint64(11400714819323198485)) >> shift)
            while table_k[h] != k:
                h = (h + 1) & (cap - 1)
            table_s[h] = -1
        # each voxel's points in their original order (a counting sort by slot: stable)
        cnt[:u + 1] = 0
        for p in range(a, a + n):
            cnt[slot[p] + 1] += 1
        for i in range(u):
            cnt[i + 1] += cnt[i]
        for p in range(a, a + n):
            i = slot[p]
            member[cnt[i]] = p
            cnt[i] += 1
        # now cnt[i] is the end of voxel i's run; the voxels in key order (`_key_order`: the order
        # np.argsort gives these distinct keys)
        order = _key_order(ukeys, u, lkeys)
        for i in order:
            e = cnt[i]
            b0 = cnt[i - 1] if i > 0 else 0
            k = e - b0
            out_k[m] = ukeys[i]
            out_g[m] = g
            rows[m, 3] = float(k)
            q0 = member[b0]
            if k < 9:  # the first point plus the others in order (the pairwise sum of fewer than 8)
                for c in range(3):
                    v = 0.0
                    for t in range(b0 + 1, e):
                        v += P[member[t], c]
                    rows[m, c] = P[q0, c] + v if k > 1 else P[q0, c]
            else:
                for t in range(b0, e):
                    q = member[t]
                    pts[t - b0, 0], pts[t - b0, 1], pts[t - b0, 2] = P[q, 0], P[q, 1], P[q, 2]
                for c in range(3):
                    rows[m, c] = _reduce_rows(pts, 0, k, c)
            m += 1
    return out_k[:m], out_g[:m], rows[:m]


@njit
def rebin_voxels(d, voxel):
    """A voxel set (rows ``(sum x, sum y, sum z, count)``) re-hashed at edge ``voxel``: what
    `surface.SurfaceVoxels` did with NumPy (the keys of its centroids ``sums / counts`` as `surface._keys`,
    ``np.unique`` of them and ``np.bincount`` of the sums and counts: the rows of a key added from 0 in
    index order). Returns ``(keys, rows)``: the distinct keys ascending followed by the sentinel, and
    their rows."""
    K = d.shape[0]
    keys = np.empty(K, np.int64)
    for q in range(K):
        keys[q] = _voxel_key(d[q, 0], d[q, 1], d[q, 2], d[q, 3], voxel)
    order = radix_order(keys, K)  # stable: a key's rows in index order
    nk = np.empty(K + 1, np.int64)
    nd = np.empty((K, 4))
    m = -1
    for t in range(K):
        q = order[t]
        if m < 0 or keys[q] != nk[m]:
            m += 1
            nk[m] = keys[q]
            for c in range(4):
                nd[m, c] = 0.0
        for c in range(4):
            nd[m, c] += d[q, c]
    nk[m + 1] = np.iinfo(np.int64).max
    return nk[:m + 2].copy(), nd[:m + 1].copy()


@njit
def merge_voxels(k, d, uk, rows):
    """A sorted voxel set (``k``: keys ending in a sentinel above every key, ``d`` (K, 4) rows) after
    adding the voxels ``uk`` (sorted, distinct) with ``rows``: known voxels add their row (in place),
    new ones are inserted in key order. Returns ``(k, d)``: the same arrays when no voxel is new."""
    K = d.shape[0]
    M = uk.shape[0]
    pos = np.searchsorted(k, uk)
    nf = 0
    for t in range(M):
        if k[pos[t]] != uk[t]:
            nf += 1
    if nf == 0:
        for t in range(M):
            p = pos[t]
            for c in range(4):
                d[p, c] = d[p, c] + rows[t, c]
        return k, d
    nk = np.empty(K + nf + 1, np.int64)
    nd = np.empty((K + nf, 4))
    src = 0
    dst = 0
    for t in range(M):
        p = pos[t]
        while src < p:
            nk[dst] = k[src]
            for c in range(4):
                nd[dst, c] = d[src, c]
            src += 1
            dst += 1
        if k[p] == uk[t]:
            nk[dst] = k[src]
            for c in range(4):
                nd[dst, c] = d[src, c] + rows[t, c]
            src += 1
        else:
            nk[dst] = uk[t]
            for c in range(4):
                nd[dst, c] = rows[t, c]
        dst += 1
    while src < K:
        nk[dst] = k[src]
        for c in range(4):
            nd[dst, c] = d[src, c]
        src += 1
        dst += 1
    nk[dst] = k[K]  # the sentinel
    return nk, nd


@njit
def surely_near_counts(x, y, m0, m1, r, d, need_below, need_above):
    """The counting part of `surface.SurfaceVoxels.surely_near`: the point ``(cx, cy)`` of ``x, y`` nearest
    ``(m0, m1)`` (largest axis distance; the first of equals), and on each axis at least ``need_below``
    centroids (``d[:, a] / d[:, 3]``) at or below its coordinate plus ``r`` and ``need_above`` at or
    above it minus ``r``."""
    best = np.inf
    at = 0
    for p in range(x.shape[0]):
        e = max(abs(x[p] - m0), abs(y[p] - m1))
        if e < best:
            best = e
            at = p
    n = d.shape[0]
    for a in range(2):
        v = x[at] if a == 0 else y[at]
        below = 0
        above = 0
        for q in range(n):
            c = d[q, a] / d[q, 3]
            if c <= v + r:
                below += 1
            if c >= v - r:
                above += 1
        if below < need_below or above < need_above:
            return False
    return True


# --- the image memory: one view's points ---------------------------------------------------------


@njit
def frame_pixels(d, rays, max_depth, edge_ratio):
    """The sampled pixels of a view worth projecting, and their rays times depth.

    ``d`` (h, w) float32: the sampled depth image; ``rays`` (h * w, 3): Eq. 1 per unit depth. A pixel
    is kept when its depth is valid (finite, > 0, <= ``max_depth``: `transforms.valid_depth_mask`)
    and, when ``edge_ratio > 0``, it is no depth edge (`image_memory.depth_edges`: with ``z = 1 / d``,
    0 for holes, ``z[-1] + z[+1] - 2 z > edge_ratio * z`` along the column or the row, borders never).
    Returns ``(at, A)``: the kept pixels' flat indices (ascending) and ``rays[at] * d[at]`` (float64).
    """
    h, w = d.shape
    z = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            v = np.float64(d[r, c])
            if math.isfinite(v) and v > 0.0:
                z[r, c] = 1.0 / v
    at = np.empty(h * w, np.int64)
    n = 0
    for r in range(h):
        for c in range(w):
            v = d[r, c]
            if not (math.isfinite(v) and v > 0 and v <= max_depth):
                continue
            if edge_ratio > 0:
                zc = z[r, c]
                if 0 < r < h - 1 and z[r - 1, c] + z[r + 1, c] - 2.0 * zc > edge_ratio * zc:
                    continue
                if 0 < c < w - 1 and z[r, c - 1] + z[r, c + 1] - 2.0 * zc > edge_ratio * zc:
                    continue
            at[n] = r * w + c
            n += 1
    at = at[:n]
    A = np.empty((n, 3))
    for t in range(n):
        q = at[t]
        v = np.float64(d[q // w, q % w])
        A[t, 0] = rays[q, 0] * v
        A[t, 1] = rays[q, 1] * v
        A[t, 2] = rays[q, 2] * v
    return at, A


@njit
def crop_points(pts, at, pixel, rgb, x0, x1, y0, y1, z0, z1, bx, by, radius):
    """The view's world points inside the map (``x0 <= x < x1``, ``y0 <= y < y1``, ``z0 <= z <= z1``) and,
    when ``radius > 0``, farther than ``radius`` from the robot's base ``(bx, by)``; with their colours
    (``rgb`` (H * W, C) uint8 at ``pixel[at]``, / 255). Returns ``(points, colours)``."""
    n = pts.shape[0]
    keep = np.empty(n, np.int64)
    m = 0
    r2 = radius * radius
    for p in range(n):
        x, y, z = pts[p, 0], pts[p, 1], pts[p, 2]
        if x >= x0 and x < x1 and y >= y0 and y < y1 and z >= z0 and z <= z1:
            if radius > 0:
                dx, dy = x - bx, y - by
                if not (dx * dx + dy * dy > r2):
                    continue
            keep[m] = p
            m += 1
    out = np.empty((m, 3))
    col = np.empty((m, 3))
    for t in range(m):
        p = keep[t]
        out[t, 0], out[t, 1], out[t, 2] = pts[p, 0], pts[p, 1], pts[p, 2]
        q = pixel[at[p]]
        col[t, 0] = np.float64(rgb[q, 0]) / 255.0
        col[t, 1] = np.float64(rgb[q, 1]) / 255.0
        col[t, 2] = np.float64(rgb[q, 2]) / 255.0
    return out, col


@njit
def grid_keys(pts, corner, edge, nx, ny, kmax):
    """Voxel keys ``(kz * ny + ky) * nx + kx`` of a dense grid: ``k = floor((p - corner) / edge)``,
    clipped to ``[0, kmax]`` per axis (the image memory's ``_voxel_keys`` / ``_coarse_keys``)."""
    n = pts.shape[0]
    out = np.empty(n, np.int64)
    m0, m1, m2 = kmax[0], kmax[1], kmax[2]
    c0, c1, c2 = corner[0], corner[1], corner[2]
    for p in range(n):
        k0 = np.int64(math.floor((pts[p, 0] - c0) / edge))
        k1 = np.int64(math.floor((pts[p, 1] - c1) / edge))
        k2 = np.int64(math.floor((pts[p, 2] - c2) / edge))
        if k0 < 0:
            k0 = 0
        if k0 > m0:
            k0 = m0
        if k1 < 0:
            k1 = 0
        if k1 > m1:
            k1 = m1
        if k2 < 0:
            k2 = 0
        if k2 > m2:
            k2 = m2
        out[p] = (k2 * ny + k1) * nx + k0
    return out


@njit
def all_set(flags, keys):
    """Whether ``flags[keys]`` holds for every key."""
    for p in range(keys.shape[0]):
        if not flags[keys[p]]:
            return False
    return True


@njit
def unique_inverse(keys, table):
    """``np.unique(keys, return_inverse=True)`` for non-negative keys below ``len(table)``, through
    ``table`` (int32, all zero, and left so): the distinct keys sorted, and each key's index among them."""
    n = keys.shape[0]
    m = 0
    firsts = np.empty(n, np.int64)
    for p in range(n):
        k = keys[p]
        if table[k] == 0:
            table[k] = 1
            firsts[m] = k
            m += 1
    uniq = firsts[radix_order(firsts, m)]  # np.sort(firsts[:m])
    for t in range(m):
        table[uniq[t]] = t + 1
    inv = np.empty(n, np.int64)
    for p in range(n):
        inv[p] = table[keys[p]] - 1
    for t in range(m):
        table[uniq[t]] = 0
    return uniq, inv


@njit
def group_sums(inv, m, values):
    """Per group ``g < m`` the sums of ``values`` (N, c) rows with ``inv == g``, in index order (what
    ``np.bincount(inv, weights=values[:, a], minlength=m)`` gives per column), and the counts (float)."""
    c = values.shape[1]
    sums = np.zeros((m, c))
    cnt = np.zeros(m)
    for p in range(inv.shape[0]):
        g = inv[p]
        cnt[g] += 1.0
        for a in range(c):
            sums[g, a] += values[p, a]
    return sums, cnt


@njit
def divide_rows(sums, cnt):
    """``sums / cnt[:, None]``."""
    out = np.empty_like(sums)
    for g in range(sums.shape[0]):
        for a in range(sums.shape[1]):
            out[g, a] = sums[g, a] / cnt[g]
    return out


@njit
def keep_groups(inv, keep, pts, cols):
    """The rows of ``pts`` and ``cols`` whose group ``inv`` is kept (``keep[inv]``), in order."""
    n = inv.shape[0]
    m = 0
    for p in range(n):
        if keep[inv[p]]:
            m += 1
    op = np.empty((m, 3))
    oc = np.empty((m, 3))
    t = 0
    for p in range(n):
        if keep[inv[p]]:
            for a in range(3):
                op[t, a] = pts[p, a]
                oc[t, a] = cols[p, a]
            t += 1
    return op, oc


# --- the image memory: fusion ----------------------------------------------------------------


@njit
def obstacle_cells(pts, lo, hi, ox, oy, res, tol, rows, cols, hits, mark, layers, lh, nl):
    """Count the obstacle points of a view into ``hits`` ((rows * cols) int32, flat) and return the cells
    they touched (flat indices, ascending; ``mark``, a zeroed bool scratch of the same size, is left zero).

    A point counts when ``lo <= z <= hi``, in the cell ``floor((x - ox) / res), floor((y - oy) / res)``
    and, within ``tol`` (a fraction of a cell) of an edge, in the cell across it too (see
    `EnvironmentalImageMemory._fuse_obstacles`); cells outside the grid are skipped. With ``nl`` > 0
    layers, each cell it counts in also gets bit ``clip(floor((z - lo) / lh), 0, nl - 1)`` of ``layers``
    (int64, flat) set: the layer of the band its height lies in.
    """
    n = pts.shape[0]
    touched = np.empty(5 * n, np.int64)
    m = 0
    dc = np.zeros(5, np.int64)
    dr = np.zeros(5, np.int64)
    for p in range(n):
        z = pts[p, 2]
        if not (z >= lo and z <= hi):
            continue
        fx = (pts[p, 0] - ox) / res
        fy = (pts[p, 1] - oy) / res
        cx = math.floor(fx)
        cy = math.floor(fy)
        c0 = np.int64(cx)
        r0 = np.int64(cy)
        bit = np.int64(0)
        if nl > 0:
            b = np.int64(np.floor((z - lo) / lh))
            if b < 0:
                b = 0
            if b > nl - 1:
                b = nl - 1
            bit = np.int64(1) << b
        k = 1
        if tol > 0:
            frx, fry = fx - cx, fy - cy
            if frx < tol:
                dc[k], dr[k] = -1, 0
                k += 1
            if frx > 1.0 - tol:
                dc[k], dr[k] = 1, 0
                k += 1
            if fry < tol:
                dc[k], dr[k] = 0, -1
                k += 1
            if fry > 1.0 - tol:
                dc[k], dr[k] = 0, 1
                k += 1
        for q in range(k):
            c = c0 + (dc[q] if q else 0)
            r = r0 + (dr[q] if q else 0)
            if r < 0 or r >= rows or c < 0 or c >= cols:
                continue
            lin = r * cols + c
            hits[lin] += 1
            layers[lin] |= bit
            if not mark[lin]:
                mark[lin] = True
                touched[m] = lin
                m += 1
    out = np.sort(touched[:m])
    for t in range(m):
        mark[out[t]] = False
    return out


@njit
def merge_top(height, color, lin, z, rgb):
    """Per cell, the height (float32 ``height``, flat) and colour (``color`` (cells, 3) uint8) of the highest
    sample: what `EnvironmentalImageMemory._merge_top` did with NumPy (samples above the cell's old height
    raise it to their maximum; the colour is the last of the samples at that maximum)."""
    n = lin.shape[0]
    up = np.empty(n, np.bool_)
    z32 = np.empty(n, np.float32)
    for p in range(n):
        z32[p] = np.float32(z[p])
        up[p] = z32[p] > height[lin[p]]
    for p in range(n):
        if up[p] and z32[p] > height[lin[p]]:
            height[lin[p]] = z32[p]
    for p in range(n):
        if up[p] and z32[p] == height[lin[p]]:
            color[lin[p], 0] = rgb[p, 0]
            color[lin[p], 1] = rgb[p, 1]
            color[lin[p], 2] = rgb[p, 2]


@njit
def plan_samples(pts, cols, ox, oy, res, rows, ncols, hi):
    """The floor-plan samples of a view's cloud: the cells (flat) of the points inside the grid with
    ``z <= hi``, their heights and colours (``clip(rint(c * 255), 0, 255)`` as uint8)."""
    n = pts.shape[0]
    lin = np.empty(n, np.int64)
    z = np.empty(n)
    rgb = np.empty((n, 3), np.uint8)
    m = 0
    for p in range(n):
        c = np.int64(math.floor((pts[p, 0] - ox) / res))
        r = np.int64(math.floor((pts[p, 1] - oy) / res))
        if r < 0 or r >= rows or c < 0 or c >= ncols or not (pts[p, 2] <= hi):
            continue
        lin[m] = r * ncols + c
        z[m] = pts[p, 2]
        for a in range(3):
            v = np.rint(cols[p, a] * 255.0)
            if v < 0.0:
                v = 0.0
            elif v > 255.0:
                v = 255.0
            rgb[m, a] = np.uint8(v)
        m += 1
    return lin[:m], z[:m], rgb[:m]


# --- the language memory: one view's objects -----------------------------------------------------


@njit
def id_counts(flat, vflat, hi):
    """Pixels per segmentation id ``0..hi`` (``flat`` holds ids >= -1), all and those with a valid depth."""
    total = np.zeros(hi + 1, np.int64)
    nvalid = np.zeros(hi + 1, np.int64)
    for p in range(flat.shape[0]):
        i = flat[p]
        if i >= 0:
            total[i] += 1
            if vflat[p]:
                nvalid[i] += 1
    return total, nvalid


@njit
def group_pixels(flat, vflat, slot, sizes, vsizes):
    """The pixels of the chosen ids grouped by id: ``slot[id + 1]`` is the id's group (ascending ids give
    ascending groups) or -1. Returns ``(lin, pv)``: every pixel of each group as a flat index (row-major
    within a group, groups one after the other: a stable sort by id) and the same for the valid ones."""
    G = sizes.shape[0]
    at = np.empty(G, np.int64)
    vat = np.empty(G, np.int64)
    a = 0
    b = 0
    for g in range(G):
        at[g], vat[g] = a, b
        a += sizes[g]
        b += vsizes[g]
    lin = np.empty(a, np.int64)
    pv = np.empty(b, np.int64)
    for p in range(flat.shape[0]):
        g = slot[flat[p] + 1]
        if g >= 0:
            lin[at[g]] = p
            at[g] += 1
            if vflat[p]:
                pv[vat[g]] = p
                vat[g] += 1
    return lin, pv


@njit
def strided_take(sizes, most):
    """`meia.perception.centers.strided_take`: indices into concatenated groups keeping at most ``most``
    of each, ``np.linspace(0, n - 1, most).astype(np.int64)`` within a group of ``n > most``."""
    G = sizes.shape[0]
    m = 0
    for g in range(G):
        m += most if sizes[g] > most else sizes[g]
    out = np.empty(m, np.int64)
    t = 0
    start = 0
    for g in range(G):
        n = sizes[g]
        if n > most:
            step = (n - 1) / max(most - 1, 1)
            for k in range(most):
                out[t] = start + (n - 1 if k == most - 1 else np.int64(k * step))
                t += 1
        else:
            for k in range(n):
                out[t] = start + k
                t += 1
        start += n
    return out


@njit
def cloud_add(slot_grid, ckeys, cxyz, crgb, ccnt, keys, xyz, rgb, n, size, limit):
    """Add a view's voxels (``ckeys``, distinct, with their point sums ``cxyz``, colour sums ``crgb`` and
    point counts ``ccnt``; a view's voxel means count one point) to
    the global cloud: a voxel already there (``slot_grid[key] >= 0``) adds to its slot, a new one takes
    the next slot while the cloud holds fewer than ``limit`` voxels (the others are dropped). The cloud
    arrays must have room for ``min(size + len(ckeys), limit)`` slots. Returns the new size."""
    for t in range(ckeys.shape[0]):
        k = ckeys[t]
        s = slot_grid[k]
        if s < 0:
            if size >= limit:
                continue
            s = size
            slot_grid[k] = s
            keys[s] = k
            size += 1
        for a in range(3):
            xyz[s, a] = xyz[s, a] + cxyz[t, a]
            rgb[s, a] = rgb[s, a] + crgb[t, a]
        n[s] += ccnt[t]
    return size


@njit
def free_candidates(hits, rows, cols, r0, r1, c0, c1, view_obstacles, mark, ox, oy, res, camx, camy, rng):
    """The cells `EnvironmentalImageMemory._free_seen` tests: in the window ``[r0, r1) x [c0, c1)``, with
    obstacle evidence (``hits`` flat > 0), not next to (3 x 3, within the window) a cell this view saw an
    obstacle in, and with the centre within ``rng`` of the camera. Returns ``(rows, cols, xy)``, row-major;
    ``mark`` (a zeroed bool scratch a cell) is left zero."""
    for t in range(view_obstacles.shape[0]):
        mark[view_obstacles[t]] = True
    m = (r1 - r0) * (c1 - c0)
    orow = np.empty(m, np.int64)
    ocol = np.empty(m, np.int64)
    xy = np.empty((m, 2))
    q = 0
    r2 = rng * rng
    for r in range(r0, r1):
        for c in range(c0, c1):
            if hits[r * cols + c] <= 0:
                continue
            near = False
            for rr in range(max(r - 1, r0), min(r + 2, r1)):
                for cc in range(max(c - 1, c0), min(c + 2, c1)):
                    if mark[rr * cols + cc]:
                        near = True
            if near:
                continue
            x = ox + (np.float64(c) + 0.5) * res
            y = oy + (np.float64(r) + 0.5) * res
            dx, dy = x - camx, y - camy
            if dx * dx + dy * dy <= r2:
                orow[q], ocol[q] = r, c
                xy[q, 0], xy[q, 1] = x, y
                q += 1
    for t in range(view_obstacles.shape[0]):
        mark[view_obstacles[t]] = False
    return orow[:q], ocol[:q], xy[:q]


@njit
def seen_through(pc, depth, fx, fy, cx, cy, width, height, empty):
    """One height of the free-space test: each camera point ``pc`` (n, 3) must project into the image
    with the depth there beyond it (``d > z + max(0.1, 0.03 z)``, d finite and > 0); ``empty`` is and-ed."""
    for p in range(pc.shape[0]):
        if not empty[p]:
            continue
        z = pc[p, 2]
        front = z > 1e-6
        zs = z if front else 1.0
        i = np.rint(pc[p, 0] / zs * fx + cx)
        j = np.rint(pc[p, 1] / zs * fy + cy)
        if not (front and i >= 0 and i < width and j >= 0 and j < height):
            empty[p] = False
            continue
        d = np.float64(depth[np.int64(j), np.int64(i)])
        tol = 0.03 * z
        if tol < 0.1:
            tol = 0.1
        if not (math.isfinite(d) and d > 0 and d > z + tol):
            empty[p] = False


@njit
def through_candidates(layers, through, cols, r0, r1, c0, c1, ox, oy, res, camx, camy, rng):
    """The cells `EnvironmentalImageMemory._see_through` tests: in the window ``[r0, r1) x [c0, c1)`` (which
    leaves a cell of grid on every side), without obstacle evidence of their own (``layers`` flat, int64 bits,
    zero), whose eight neighbours hold slabs (``s = layers | layers >> 1``) the cell has not been seen
    through (``through`` flat), with the centre within ``rng`` of the camera. Returns ``(lin, xy, todo)``,
    row-major: the cells (flat), their centres and the slab bits to test (the neighbours' OR less ``through``)."""
    m = (r1 - r0) * (c1 - c0)
    olin = np.empty(m, np.int64)
    xy = np.empty((m, 2))
    todo = np.empty(m, np.int64)
    q = 0
    r2 = rng * rng
    for r in range(r0, r1):
        for c in range(c0, c1):
            lin = r * cols + c
            if layers[lin] != 0:
                continue
            nb = np.int64(0)
            for rr in range(r - 1, r + 2):
                for cc in range(c - 1, c + 2):
                    if rr != r or cc != c:
                        v = layers[rr * cols + cc]
                        nb |= v | (v >> 1)
            nb &= ~through[lin]
            if nb == 0:
                continue
            x = ox + (np.float64(c) + 0.5) * res
            y = oy + (np.float64(r) + 0.5) * res
            dx, dy = x - camx, y - camy
            if dx * dx + dy * dy <= r2:
                olin[q] = lin
                xy[q, 0], xy[q, 1] = x, y
                todo[q] = nb
                q += 1
    return olin[:q], xy[:q], todo[:q]


@njit
def layer_points(bits, xy, lo, lh, nl, top_mid):
    """For every set bit ``b < nl`` of ``bits[k]`` (in order of ``k`` then ``b``): ``k``, ``b`` and the point of
    cell ``k``'s column (``xy[k]``) at the middle of layer ``b`` (``min(lo + (b + 0.5) lh, top_mid)``)."""
    n = 0
    for k in range(bits.shape[0]):
        for b in range(nl):
            if (bits[k] >> b) & 1:
                n += 1
    ci = np.empty(n, np.int64)
    li = np.empty(n, np.int64)
    pw = np.empty((n, 3))
    q = 0
    for k in range(bits.shape[0]):
        for b in range(nl):
            if (bits[k] >> b) & 1:
                ci[q], li[q] = k, b
                h = lo + (np.float64(b) + 0.5) * lh
                pw[q, 0], pw[q, 1], pw[q, 2] = xy[k, 0], xy[k, 1], min(h, top_mid)
                q += 1
    return ci, li, pw


@njit
def or_bits(flat, lin, layer, keep):
    """``flat[lin[k]] |= 1 << layer[k]`` for every ``k`` with ``keep[k]`` (int64 bits a cell, flat)."""
    for k in range(lin.shape[0]):
        if keep[k]:
            flat[lin[k]] |= np.int64(1) << layer[k]


@njit
def floor_window(r0, r1, c0, c1, skip, ncols, ox, oy, res):
    """The cells of the inclusive window ``[r0, r1] x [c0, c1]`` not set in ``skip`` (flat bool grid of
    ``ncols`` columns; an empty array skips none), row-major, and their floor points ``(x, y, 0)``."""
    m = (r1 - r0 + 1) * (c1 - c0 + 1)
    rows = np.empty(m, np.int64)
    cols = np.empty(m, np.int64)
    world = np.zeros((m, 3))
    q = 0
    use = skip.shape[0] > 0
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            if use and skip[r * ncols + c]:
                continue
            rows[q], cols[q] = r, c
            world[q, 0] = ox + (np.float64(c) + 0.5) * res
            world[q, 1] = oy + (np.float64(r) + 0.5) * res
            q += 1
    return rows[:q], cols[:q], world[:q]


@njit
def floor_seen(pc, rows, cols, depth, rgb, M, fx, fy, cx, cy, width, height, max_depth, ox, oy, res, z0, z1):
    """`floor_plan.visible_floor_cells` after the camera-frame product: the cells (of ``rows``, ``cols``,
    their floor points in the camera frame ``pc``) whose floor the image shows (the pixel's hit point at
    floor height, ``z0 <= z < z1``, and on the cell within one pixel's floor footprint). Returns
    ``(rows, cols, z, colours)``."""
    n = pc.shape[0]
    keep = np.empty(n, np.int64)
    zs = np.empty(n)
    col = np.empty((n, 3), np.uint8)
    m = 0
    cam_h = M[2, 3] if M[2, 3] > 0.2 else 0.2
    f = fx if fx < fy else fy
    for p in range(n):
        z = pc[p, 2]
        front = z > 1e-6
        zz = z if front else 1.0
        i = np.rint(pc[p, 0] / zz * fx + cx)
        j = np.rint(pc[p, 1] / zz * fy + cy)
        if not (front and i >= 0 and i < width and j >= 0 and j < height):
            continue
        ii, jj = np.int64(i), np.int64(j)
        d = np.float64(depth[jj, ii])
        if not (math.isfinite(d) and d > 0 and d <= max_depth):
            continue
        xc = (ii - cx) / fx * d
        yc = (jj - cy) / fy * d
        zw = M[2, 0] * xc + M[2, 1] * yc + M[2, 2] * d + M[2, 3]
        hx = M[0, 0] * xc + M[0, 1] * yc + M[0, 2] * d + M[0, 3]
        hy = M[1, 0] * xc + M[1, 1] * yc + M[1, 2] * d + M[1, 3]
        cxw = ox + (cols[p] + 0.5) * res
        cyw = oy + (rows[p] + 0.5) * res
        tol = res + d * d / (f * cam_h)
        ex, ey = hx - cxw, hy - cyw
        if zw >= z0 and zw < z1 and ex * ex + ey * ey <= tol * tol:
            keep[m] = p
            zs[m] = zw
            col[m, 0], col[m, 1], col[m, 2] = rgb[jj, ii, 0], rgb[jj, ii, 1], rgb[jj, ii, 2]
            m += 1
    return rows[keep[:m]], cols[keep[:m]], zs[:m], col[:m]


@njit
def box_hits(x, y, starts, sizes, which, lo, hi):
    """For each object ``which[t]`` (its points ``x, y`` from ``starts`` to ``starts + sizes``), whether any
    point lies in its horizontal box ``lo[t] <= (x, y) <= hi[t]`` (both ends included)."""
    out = np.zeros(which.shape[0], np.bool_)
    for t in range(which.shape[0]):
        k = which[t]
        for p in range(starts[k], starts[k] + sizes[k]):
            if x[p] >= lo[t, 0] and x[p] <= hi[t, 0] and y[p] >= lo[t, 1] and y[p] <= hi[t, 1]:
                out[t] = True
                break
    return out


@njit
def ray_points(rays, dflat, sub):
    """``rays[sub] * dflat[sub][:, None]``: the camera-frame points of the pixels ``sub`` (Eq. 1)."""
    A = np.empty((sub.shape[0], 3))
    for t in range(sub.shape[0]):
        q = sub[t]
        v = dflat[q]
        A[t, 0] = rays[q, 0] * v
        A[t, 1] = rays[q, 1] * v
        A[t, 2] = rays[q, 2] * v
    return A


@njit
def finite_groups(P, sizes):
    """Per group of consecutive rows (``sizes``), whether all its coordinates are finite."""
    out = np.ones(sizes.shape[0], np.bool_)
    p = 0
    for g in range(sizes.shape[0]):
        for _ in range(sizes[g]):
            if out[g] and not (math.isfinite(P[p, 0]) and math.isfinite(P[p, 1]) and math.isfinite(P[p, 2])):
                out[g] = False
            p += 1
    return out


# --- the device readers ------------------------------------------------------------------------


@njit
def brightness_counts(rgb, depth):
    """Histograms (256 bins) of each pixel's largest channel (``rgb`` (H, W, 3) uint8): over all pixels,
    and over those with a usable depth (``depth`` (H, W): finite and > 0, `valid_depth_mask`); and how
    many pixels those are (`device_state.read_lights`)."""
    h_all = np.zeros(256, np.int64)
    h_seen = np.zeros(256, np.int64)
    seen = 0
    H, W = depth.shape
    for r in range(H):
        for c in range(W):
            v = rgb[r, c, 0]
            if rgb[r, c, 1] > v:
                v = rgb[r, c, 1]
            if rgb[r, c, 2] > v:
                v = rgb[r, c, 2]
            h_all[v] += 1
            d = depth[r, c]
            if math.isfinite(d) and d > 0:
                h_seen[v] += 1
                seen += 1
    return h_all, h_seen, seen


@njit
def valid_pixels_by_group(seg, depth, max_depth, slot):
    """The pixels of the chosen ids with a usable depth (finite, > 0, <= ``max_depth``), grouped: ``slot[id]``
    is the id's group or -1 (ids outside ``slot`` are not chosen). Returns ``(lin, counts)``: flat pixel
    indices, row-major within a group, groups one after the other, and the group sizes
    (`device_state._valid_pixels_of`)."""
    H, W = seg.shape
    G = 0
    for s in range(slot.shape[0]):
        if slot[s] + 1 > G:
            G = slot[s] + 1
    counts = np.zeros(G, np.int64)
    for r in range(H):
        for c in range(W):
            g = _pixel_group(seg, depth, max_depth, slot, r, c)
            if g >= 0:
                counts[g] += 1
    at = np.empty(G, np.int64)
    a = 0
    for g in range(G):
        at[g] = a
        a += counts[g]
    lin = np.empty(a, np.int64)
    for r in range(H):
        for c in range(W):
            g = _pixel_group(seg, depth, max_depth, slot, r, c)
            if g >= 0:
                lin[at[g]] = r * W + c
                at[g] += 1
    return lin, counts


@njit
def _pixel_group(seg, depth, max_depth, slot, r, c):
    """The group of pixel (r, c) for `valid_pixels_by_group`: ``slot`` of its id if the id is chosen and its
    depth usable (finite, > 0, <= ``max_depth``), else -1."""
    i = seg[r, c]
    if i < 0 or i >= slot.shape[0] or slot[i] < 0:
        return -1
    d = depth[r, c]
    return slot[i] if math.isfinite(d) and d > 0 and d <= max_depth else -1


@njit
def id_range_counts(flat, limit):
    """``(lo, hi, counts)`` of a segmentation's ids (``flat``): the least and largest id, and when
    ``-1 <= lo`` and ``hi < limit`` the pixels of each id ``0..hi`` (else an empty array), as
    `device_state.pixel_counts` takes them from ``np.bincount``."""
    lo = flat[0]
    hi = flat[0]
    for p in range(flat.shape[0]):
        v = flat[p]
        if v < lo:
            lo = v
        if v > hi:
            hi = v
    if hi < 0 or lo < -1 or hi >= limit:
        return np.int64(lo), np.int64(hi), np.zeros(0, np.int64)
    counts = np.zeros(hi + 1, np.int64)
    for p in range(flat.shape[0]):
        v = flat[p]
        if v >= 0:
            counts[v] += 1
    return np.int64(lo), np.int64(hi), counts


# --- the image memory: columns a view can see -------------------------------------------------


@njit
def columns_in_view(xy, z0, z1, M, fx, fy, cx, cy, width, height):
    """Whether the vertical segment ``z0..z1`` of each cell's column (centre ``xy[k]``) may project into the
    image of the camera ``M`` (camera-to-world, 4x4): ``False`` only where every point of it certainly falls
    outside, so that `seen_through` would refuse all of them (both ends behind the camera by more than 1 cm,
    or both in front by more than 1 cm and beyond the same image border by more than a pixel: along a
    segment in front of the camera the image point moves monotonically between its ends' projections).
    A conservative pre-test: the test itself stays `seen_through`'s on the points in NumPy's camera frame."""
    n = xy.shape[0]
    out = np.zeros(n, np.bool_)
    tx, ty, tz = M[0, 3], M[1, 3], M[2, 3]
    for k in range(n):
        dx = xy[k, 0] - tx
        dy = xy[k, 1] - ty
        ca = np.empty(3)
        cb = np.empty(3)
        for a in range(3):
            base = dx * M[0, a] + dy * M[1, a]
            ca[a] = base + (z0 - tz) * M[2, a]
            cb[a] = base + (z1 - tz) * M[2, a]
        za, zb = ca[2], cb[2]
        if za < -0.01 and zb < -0.01:
            continue  # wholly behind the camera
        if za > 0.01 and zb > 0.01:
            ia = ca[0] / za * fx + cx
            ib = cb[0] / zb * fx + cx
            ja = ca[1] / za * fy + cy
            jb = cb[1] / zb * fy + cy
            if (ia < -1.0 and ib < -1.0) or (ia > width and ib > width):
                continue
            if (ja < -1.0 and jb < -1.0) or (ja > height and jb > height):
                continue
        out[k] = True
    return out


# --- the language memory: an object's trimmed box ----------------------------------------------


@njit
def _order_pair(col, f):
    """The ``f``-th and ``(f + 1)``-th smallest values of ``col`` (the latter clipped to the last)."""
    n = col.shape[0]
    s = np.partition(col, f)
    a = s[f]
    if f + 1 >= n:
        return a, a
    b = s[f + 1]
    for p in range(f + 2, n):
        if s[p] < b:
            b = s[p]
    return a, b


@njit
def trimmed_quantiles(d, t, u):
    """``surface._quantiles(d[:, :3] / d[:, 3:], t)`` for ``n >= 2`` voxel rows ``d`` (sum x, y, z, count):
    per axis the ``t`` and ``u = 1 - t`` quantiles (linear interpolation) of the centroids, from the same
    order statistics (a selection instead of NumPy's partition; the values are the same) and the same
    ``a + (b - a) * g`` (``a`` where ``g`` is 0)."""
    n = d.shape[0]
    lo = np.empty(3)
    hi = np.empty(3)
    col = np.empty(n)
    for ax in range(3):
        for p in range(n):
            col[p] = d[p, ax] / d[p, 3]
        for w in range(2):
            q = t if w == 0 else u
            pos = q * (n - 1)
            f = np.int64(math.floor(pos))
            g = pos - f
            a, b = _order_pair(col, f)
            v = a + (b - a) * g if g > 0 else a
            if w == 0:
                lo[ax] = v
            else:
                hi[ax] = v
    return lo, hi


@njit
def nearest_valid(pv, vsizes, ci, cj, W, H, seg, valid, ids):
    """`language_memory._nearest_valid` in one compiled pass: for each object ``k`` (its valid pixels ``pv``,
    flat, ascending, ``vsizes[k]`` of them, objects one after the other) the first valid pixel (row-major)
    at the least squared distance ``(i - ci)^2 + (j - cj)^2`` from its centre, searched only in the rows
    that can hold it when the pixel under the rounded centre is the object's own valid pixel (rows more
    than ``sqrt(D) + 1`` away are strictly farther). Returns ``(index into pv, i, j)`` per object."""
    G = vsizes.shape[0]
    first = np.empty(G, np.int64)
    ni = np.empty(G)
    nj = np.empty(G)
    start = 0
    for k in range(G):
        a = start
        b = start + vsizes[k]
        c0 = ci[k]
        c1 = cj[k]
        ri = np.rint(c0)
        rj = np.rint(c1)
        if ri >= 0 and ri < W and rj >= 0 and rj < H:
            q = np.int64(rj) * W + np.int64(ri)
            if seg[q] == ids[k] and valid[q]:
                r = math.sqrt((ri - c0) * (ri - c0) + (rj - c1) * (rj - c1))
                lo = np.int64(math.floor(c1 - r)) - 1
                hi = np.int64(math.ceil(c1 + r)) + 1
                part = pv[start:b]
                a = start + np.searchsorted(part, lo * W)
                b = start + np.searchsorted(part, (hi + 1) * W)
        best = np.inf
        bi = a
        for t in range(a, b):
            p = pv[t]
            dx = np.float64(p % W) - c0
            dy = np.float64(p // W) - c1
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
                bi = t
        first[k] = bi
        ni[k] = np.float64(pv[bi] % W)
        nj[k] = np.float64(pv[bi] // W)
        start += vsizes[k]
    return first, ni, nj


@njit
def linear_quantile(x, q):
    """``np.quantile(x, q)`` (linear interpolation, NumPy's rounding: the virtual index ``(n - 1) q``, the
    order statistics around it, ``a + (b - a) g`` or, where ``g >= 0.5``, ``b - (b - a) (1 - g)``) of a
    finite float array (`device_state._span`)."""
    n = x.shape[0]
    v = (n - 1) * q
    if v >= n - 1:
        f = n - 1
        g = v - (-1.0)  # NumPy measures gamma from the index -1 it takes for the last element; a == b here
    else:
        f = np.int64(math.floor(v))
        g = v - f
    s = np.partition(x, f)
    a = s[f]
    b = a
    if f + 1 < n:
        b = s[f + 1]
        for p in range(f + 2, n):
            if s[p] < b:
                b = s[p]
    diff = b - a
    if g >= 0.5:
        return b - diff * (1 - g)
    return a + diff * g
