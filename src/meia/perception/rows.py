"""Row gathers and scatters of small 2-D arrays, each row moved as one item.

NumPy indexes a ``(N, 3)`` array along its first axis with a per-element strided loop; seen as
``(N,)`` items of ``3 * 8`` bytes the same selection is one copy per row, ~5-10x faster for the
few-thousand-row arrays a view produces. The bytes are the same (a copy, no arithmetic), so every
result built from them is the same bit for bit.
"""

from __future__ import annotations

import numpy as np


def _items(a: np.ndarray) -> np.ndarray:
    """A C-contiguous 2-D array seen as one item per row (the same memory)."""
    return a.view(np.dtype((np.void, a.dtype.itemsize * a.shape[1]))).reshape(-1)


def take_rows(a: np.ndarray, index) -> np.ndarray:
    """``a[index]`` for a 2-D array ``a`` and a 1-D integer or boolean ``index`` (a new C-contiguous array)."""
    a = np.ascontiguousarray(a)
    if a.ndim != 2 or a.shape[1] == 0:
        return a[index]
    return _items(a)[index].view(a.dtype).reshape(-1, a.shape[1])


def add_rows(a: np.ndarray, index: np.ndarray, values: np.ndarray) -> None:
    """``a[index] += values`` in place, for a C-contiguous 2-D ``a`` and distinct integer ``index``
    (the same float additions; with repeated indices NumPy's ``+=`` keeps one of them, so does this)."""
    if not a.flags.c_contiguous or a.ndim != 2 or a.shape[1] == 0:
        a[index] += values
        return
    v = _items(a)
    cur = v[index].view(a.dtype).reshape(-1, a.shape[1])
    cur += values
    v[index] = _items(cur)
