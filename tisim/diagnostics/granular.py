"""Geometry of a granular deposit on a floor (column collapse runout, heights)."""
from __future__ import annotations

import numpy as np


def deposit_front(pos, radius, floor_z: float = 0.0, gap_diameters: float = 2.0) -> float:
    """x of the front of the main deposit [m].

    Stones are taken in order of x; the front is the right edge of the last stone reached
    without an empty stretch of x wider than ``gap_diameters`` largest diameters.  A few
    stones thrown or rolled ahead of the deposit do not count.
    """
    pos = np.asarray(pos, float)
    radius = np.broadcast_to(np.asarray(radius, float), (len(pos),))
    if len(pos) == 0:
        return float("nan")
    order = np.argsort(pos[:, 0], kind="stable")
    left = pos[order, 0] - radius[order]
    right = pos[order, 0] + radius[order]
    reach = np.maximum.accumulate(right)
    gaps = left[1:] - reach[:-1]
    big = np.nonzero(gaps > gap_diameters * 2.0 * radius.max())[0]
    return float(reach[big[0]] if len(big) else reach[-1])


def deposit_height(pos, radius, x0: float, x1: float) -> float:
    """Top of the stones whose centres lie in [x0, x1] [m]."""
    pos = np.asarray(pos, float)
    radius = np.broadcast_to(np.asarray(radius, float), (len(pos),))
    sel = (pos[:, 0] >= x0) & (pos[:, 0] <= x1)
    return float((pos[sel, 1] + radius[sel]).max()) if sel.any() else float("nan")
