"""Free-surface measures from a VOF field: surface height per column, surge front, wall height."""
from __future__ import annotations

import numpy as np


def column_surface(F, grid, solid=None) -> np.ndarray:
    """Surface elevation of every column [nx] (m): z0 + sum_k F dz, solid cells counted full."""
    F = np.asarray(F, float)
    if solid is not None:
        F = np.where(solid, 1.0, F)
    return grid.z0 + F.sum(axis=1) * grid.dz


def surge_front(F, grid, row: int = 0) -> float:
    """x of the surge front on the floor (m): the last cell of ``row`` with F >= 1/2 plus the
    water in it and the next cell (a sub-cell estimate)."""
    r = np.asarray(F, float)[:, row]
    wet = np.nonzero(r >= 0.5)[0]
    if len(wet) == 0:
        return grid.x0
    i = wet.max()
    x = grid.x0 + i * grid.dx + r[i] * grid.dx
    if i + 1 < len(r):
        x += r[i + 1] * grid.dx
    return float(x)


def rms_against(points, x_cells, eta) -> float:
    """RMS difference (m) between measured surface points (x, z) and a computed surface eta(x)."""
    p = np.asarray(points, float)
    return float(np.sqrt(np.mean((np.interp(p[:, 0], x_cells, eta) - p[:, 1]) ** 2)))
