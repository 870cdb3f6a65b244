"""numba's ``njit`` as the perception kernels use it: compiled once per machine, never fast-math.

``cache=True`` keeps the compiled code in the package's ``__pycache__`` (or in ``NUMBA_CACHE_DIR``
when that is set). When neither is writable (a read-only install), numba would fall back to a
cache in the user's home directory; the kernels then compile in memory instead, once per process,
so nothing is written outside those two places.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numba

_HERE = Path(__file__).resolve().parent


def _can_cache() -> bool:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return True
    pycache = _HERE / "__pycache__"
    try:  # what numba tries itself before it caches there: make the directory, write a file in it
        pycache.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=pycache):
            pass
    except OSError:
        return False
    return True


CACHE = _can_cache()
"""Whether compiled kernels are cached on disk (see the module docstring)."""


def njit(fn):
    """``numba.njit(cache=CACHE, nogil=True)`` (no fast-math: the same IEEE operations as written)."""
    return numba.njit(cache=CACHE, nogil=True)(fn)
