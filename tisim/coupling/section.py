"""The section of the stone assembly: its profile, x_e, the eroded and deposited areas, and the
porous zone handed back to the flume (the paper's step 3, Fig. 3).

Profile.  The upper envelope of the discs on a uniform x grid:
    z_p(x) = max over stones with |x - x_i| <= r_i of  z_i + sqrt(r_i^2 - (x - x_i)^2),
NaN where no disc covers x.  For a mound (no overhangs) this is the surface a survey rod
would touch; it is exact for any arrangement of discs, so it is tested on known ones.

x_e.  The position where the profile first rises through the still water level, coming from
offshore (x increasing toward the shore), linearly interpolated between grid points; x_e is
that position minus the initial section's: **positive = recession** (the profile at SWL moved
shoreward, erosion), negative = advance (deposition).  The paper plots x_e/D.

Bed.  Where no stone lies, the section is the fixed bed (the walls under the stones), so a
stone rolled onto the bare lower slope is a deposit (``bed_level``, ``profile(..., floor=)``).

Areas.  Between two profiles on the same grid: eroded = integral of max(z_0 - z, 0) dx,
deposited = integral of max(z - z_0, 0) dx [m^2 per m], where both are defined.
"""
from __future__ import annotations

import numpy as np


def bed_level(segments, x_grid):
    """The fixed bed under the stones: at each x the highest non-vertical wall segment
    (x0, z0, x1, z1) spanning it [m]; NaN where none does."""
    xg = np.asarray(x_grid, float)
    out = np.full(xg.shape, -np.inf)
    for x0, z0, x1, z1 in np.asarray(segments, float).reshape(-1, 4):
        if abs(x1 - x0) < 1e-12:
            continue
        a, b = (x0, z0, x1, z1), (x1, z1, x0, z0)
        xa, za, xb, zb = a if x0 < x1 else b
        on = (xg >= xa) & (xg <= xb)
        out[on] = np.maximum(out[on], za + (zb - za) * (xg[on] - xa) / (xb - xa))
    out[~np.isfinite(out)] = np.nan
    return out


def profile(x_stones, z_stones, radii, x_grid, floor=None):
    """Upper envelope z_p(x_grid) [m] of discs at (x_stones, z_stones) with radii [m]; NaN where
    no disc covers x.  With ``floor`` (e.g. :func:`bed_level`) the profile is the higher of the
    two, so that stones moved onto the bare bed count as deposits.  Memory-light: stones are
    taken in chunks of 4096."""
    xs = np.asarray(x_stones, float)
    zs = np.asarray(z_stones, float)
    rs = np.broadcast_to(np.asarray(radii, float), xs.shape)
    xg = np.asarray(x_grid, float)
    top = np.full(xg.shape, -np.inf)
    for a in range(0, xs.size, 4096):
        dx = xg[None, :] - xs[a:a + 4096, None]
        r = rs[a:a + 4096, None]
        h2 = r * r - dx * dx
        cand = np.where(h2 >= 0.0, zs[a:a + 4096, None] + np.sqrt(np.maximum(h2, 0.0)), -np.inf)
        top = np.maximum(top, cand.max(axis=0))
    top[~np.isfinite(top)] = np.nan
    return top if floor is None else np.fmax(top, np.asarray(floor, float))


def swl_crossing(x_grid, z_profile, swl: float = 0.0) -> float:
    """x [m] where the profile first rises through ``swl`` coming from offshore (smallest x);
    NaN if it never does."""
    x = np.asarray(x_grid, float)
    z = np.asarray(z_profile, float) - swl
    ok = np.isfinite(z[:-1]) & np.isfinite(z[1:])
    up = np.nonzero(ok & (z[:-1] < 0.0) & (z[1:] >= 0.0))[0]
    if up.size == 0:
        return float("nan")
    j = up[0]
    return float(x[j] + (x[j + 1] - x[j]) * (-z[j]) / (z[j + 1] - z[j]))


def x_e(x_grid, z_profile, z_initial, swl: float = 0.0) -> float:
    """Horizontal recession of the profile at SWL from the initial section [m] (> 0 shoreward)."""
    return swl_crossing(x_grid, z_profile, swl) - swl_crossing(x_grid, z_initial, swl)


def change_areas(x_grid, z_profile, z_initial, x_range=None) -> dict:
    """Eroded and deposited areas [m^2 per m] between two profiles on the uniform grid x_grid,
    optionally within x_range = (x_min, x_max)."""
    x = np.asarray(x_grid, float)
    d = np.asarray(z_profile, float) - np.asarray(z_initial, float)
    use = np.isfinite(d)
    if x_range is not None:
        use &= (x >= x_range[0]) & (x <= x_range[1])
    h = float(x[1] - x[0])
    return dict(eroded=float(np.sum(np.maximum(-d[use], 0.0)) * h),
                deposited=float(np.sum(np.maximum(d[use], 0.0)) * h))


def porous_polygon(x_grid, z_profile, z_base: float):
    """The rubble under the profile as a closed polygon [(x, z), ...] down to z_base [m], for the
    flume's porous zones (the fixed lower mound is declared separately and kept)."""
    x = np.asarray(x_grid, float)
    z = np.asarray(z_profile, float)
    ok = np.isfinite(z)
    if ok.sum() < 2:
        raise ValueError("porous_polygon: the profile covers fewer than two grid points")
    x, z = x[ok], np.maximum(z[ok], z_base)
    return [(float(x[0]), float(z_base))] + list(zip(x.tolist(), z.tolist())) + [(float(x[-1]), float(z_base))]


def count_outside(pos, bounds) -> int:
    """Number of stones whose centre (pos [n, 2], m) lies outside bounds = (x_min, x_max, z_min, z_max)."""
    p = np.asarray(pos, float)
    x0, x1, z0, z1 = bounds
    return int(np.count_nonzero((p[:, 0] < x0) | (p[:, 0] > x1) | (p[:, 1] < z0) | (p[:, 1] > z1)))


def moved_more_than(p0, p1, distance: float) -> int:
    """Number of stones whose centre moved more than ``distance`` [m] between positions p0, p1 [n, 2]."""
    return int(np.count_nonzero(np.hypot(*(np.asarray(p1) - np.asarray(p0)).T) > distance))
