"""Geometry checks of case files, shared by the flume's and the stones' options.

Pure Python and shapely, run by the options' ``check()`` before anything is allocated: is a
polygon a simple one with an area (shapely's validity, with its reason), is a point inside a
box, which names repeat.  The callers word the problems (``key: got VALUE; what is allowed``).
"""
from __future__ import annotations

import shapely
from shapely.geometry import Polygon


def num(v: float) -> str:
    """A number as short as ``:g`` where that is exact, else in full (``repr``)."""
    short = f"{v:g}"
    return short if float(short) == v else repr(float(v))


def point_text(p) -> str:
    return "[" + ", ".join(repr(float(c)) for c in p) + "]"


def points_text(points, limit: int = 8) -> str:
    """Points as a TOML-like array; long ones shortened (first points, then the count)."""
    pts = list(points)
    if len(pts) <= limit:
        return "[" + ", ".join(point_text(p) for p in pts) + "]"
    return "[" + ", ".join(point_text(p) for p in pts[: limit - 2]) + f", ... ({len(pts)} points)]"


def box_text(x, z) -> str:
    return f"x {num(x[0])}..{num(x[1])} m, z {num(z[0])}..{num(z[1])} m"


def polygon(points) -> tuple[Polygon | None, str]:
    """(the polygon, "") when ``points`` make a simple polygon with an area, else (None, why)."""
    pts = [tuple(map(float, p)) for p in points]
    if len(pts) < 3:
        return None, f"a polygon needs at least 3 points, got {len(pts)}"
    poly = Polygon(pts)
    if shapely.is_valid(poly) and poly.area > 0:
        return poly, ""
    if shapely.convex_hull(shapely.multipoints(pts)).area <= 0:
        return None, "the polygon has zero area (its points lie on one line)"
    return None, (f"not a simple polygon: {shapely.is_valid_reason(poly)} (its edges may not cross or "
                  f"touch; list the corners in order around it)")


def tolerance(x, z) -> float:
    """A tiny length on the scale of the box (rounding, not geometry)."""
    return 1e-9 * max(1.0, abs(x[1] - x[0]), abs(z[1] - z[0]), *map(abs, (*x, *z)))


def inside(p, x, z, tol: float) -> bool:
    """Point ``p`` in the box x[0]..x[1], z[0]..z[1] (edges included, within ``tol``)."""
    return x[0] - tol <= p[0] <= x[1] + tol and z[0] - tol <= p[1] <= z[1] + tol


def duplicates(names) -> list[tuple[int, int]]:
    """(first index, later index) for every name that repeats an earlier one."""
    first: dict[str, int] = {}
    out = []
    for j, n in enumerate(names):
        if n in first:
            out.append((first[n], j))
        else:
            first[n] = j
    return out


def bottom_under(obstacles, x: float, z0: float, z1: float) -> float:
    """The bed at ``x``: the top of the obstacles standing on the flume's bottom z0 there
    (z0 where none does); ``obstacles`` is a shapely geometry or None."""
    if obstacles is None or obstacles.is_empty:
        return z0
    cut = obstacles.intersection(shapely.LineString([(x, z0), (x, z1)]))
    spans = sorted((g.bounds[1], g.bounds[3]) for g in getattr(cut, "geoms", [cut]) if not g.is_empty)
    bed = z0
    for lo, hi in spans:
        if lo > bed + tolerance((x, x), (z0, z1)):
            break
        bed = max(bed, hi)
    return bed
