"""numpy twins of the configuration-space kernels, for small maps planned without numba.

:func:`rdkbook.planning.lattice.configuration_space` and the turn sweeps call two compiled kernels
(:mod:`rdkbook.planning._kernels`): ``any_in_runs``, the footprint's dilation of the obstacles, and
``squared_edt``, the exact squared distance to the nearest collision.  On a small map loading numba
takes longer than the whole plan, so until numba is loaded these numpy functions return the same
arrays instead (:func:`rdkbook._jit.numpy_twin`; ``tests/planning/test_twins.py`` proves them equal on
random grids).  ``squared_edt``'s twin takes the minimum over every column of a row at once, which is
quadratic in the map's width: it is used only up to :data:`TWIN_CELLS` cells and :data:`TWIN_WIDTH`
columns.
"""

from __future__ import annotations

import numpy as np

from .._jit import numpy_twin

__all__ = ["TWIN_CELLS", "TWIN_WIDTH", "any_in_runs", "squared_edt"]

#: The largest grid (cells, padding included) the twins take.
TWIN_CELLS = 40_000
#: The widest grid (columns) :func:`squared_edt`'s twin takes.
TWIN_WIDTH = 220
#: Rows of the row pass's ``(rows, width, width)`` block, at most this many elements at once.
_BLOCK = 1 << 21


def _small(*grids) -> bool:
    return all(g.size <= TWIN_CELLS and g.shape[-1] <= TWIN_WIDTH for g in grids)


@numpy_twin("rdkbook.planning._kernels", "any_in_runs", fits=lambda csum, runs, ny, nx: ny * nx <= TWIN_CELLS)
def any_in_runs(csum: np.ndarray, runs: np.ndarray, ny: int, nx: int) -> np.ndarray:
    """``out[i, j]``: some run ``(u, a, b)`` of the kernel covers a marked cell,
    ``csum[i + u, j + b] != csum[i + u, j + a]`` — one whole-grid comparison per run."""
    out = np.zeros((ny, nx), dtype=bool)
    for u, a, b in runs.tolist():
        out |= csum[u:u + ny, b:b + nx] != csum[u:u + ny, a:a + nx]
    return out


@numpy_twin("rdkbook.planning._kernels", "squared_edt", fits=lambda feature: _small(feature))
def squared_edt(feature: np.ndarray) -> np.ndarray:
    """Exact squared distance (cells², int64) from every cell to the nearest ``feature`` cell: along
    each column to the nearest feature above or below, then ``min over q of (p − q)² + col[q]²``
    along each row (every column must hold a feature, as for the kernel)."""
    feature = np.asarray(feature, dtype=bool)
    ny, nx = feature.shape
    rows = np.arange(ny)[:, None]
    far = np.int64(1) << 30
    above = np.maximum.accumulate(np.where(feature, rows, -far), axis=0)
    below = np.minimum.accumulate(np.where(feature, rows, far)[::-1], axis=0)[::-1]
    column = np.minimum(rows - above, below - rows).astype(np.int64)
    f = column * column
    q = np.arange(nx, dtype=np.int64)
    offset = (q[:, None] - q[None, :]) ** 2          # [p, q]
    out = np.empty((ny, nx), dtype=np.int64)
    block = max(1, _BLOCK // (nx * nx))
    for r0 in range(0, ny, block):
        out[r0:r0 + block] = (f[r0:r0 + block, None, :] + offset[None]).min(axis=2)
    return out
