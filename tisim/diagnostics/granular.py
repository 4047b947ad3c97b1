"""Geometry of a granular deposit on a floor (column collapse runout, heights)."""
from __future__ import annotations

import numpy as np


def deposit_front(pos, radius, floor_z: float = 0.0, x_start: float | None = None) -> float:
    """x of the front of the contiguous deposit on the floor [m].

    Stones touching the floor (bottom within 0.1 r of it) are sorted by x from ``x_start``
    (default: the leftmost); the front is the right edge of the last stone reached without a
    gap wider than one diameter.  Stones thrown ahead of the deposit do not count.
    """
    pos = np.asarray(pos, float)
    radius = np.broadcast_to(np.asarray(radius, float), (len(pos),))
    on_floor = pos[:, 1] - radius < floor_z + 0.1 * radius
    xs = np.sort(pos[on_floor, 0])
    rs = radius[on_floor][np.argsort(pos[on_floor, 0])]
    if len(xs) == 0:
        return float("nan")
    if x_start is not None:
        keep = xs >= x_start - 2 * rs.max()
        xs, rs = xs[keep], rs[keep]
    dmax = 2.0 * radius.max()
    front = xs[0] + rs[0]
    for x, r in zip(xs[1:], rs[1:]):
        if x - r - front > dmax:
            break
        front = max(front, x + r)
    return float(front)


def deposit_height(pos, radius, x0: float, x1: float) -> float:
    """Top of the stones whose centres lie in [x0, x1] [m]."""
    pos = np.asarray(pos, float)
    radius = np.broadcast_to(np.asarray(radius, float), (len(pos),))
    sel = (pos[:, 0] >= x0) & (pos[:, 0] <= x1)
    return float((pos[sel, 1] + radius[sel]).max()) if sel.any() else float("nan")
