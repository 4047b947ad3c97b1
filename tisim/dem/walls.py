"""Fixed walls: polylines split into line segments.

A disc touching a polyline at an interior vertex would find that vertex as the closest point
of both segments meeting there and feel it twice; so the start vertex of every segment that
continues a polyline is not a contact point of that segment (it belongs to the previous one).
"""

import numpy as np
import taichi as ti


def segments_from_polylines(polylines) -> tuple[np.ndarray, np.ndarray]:
    """(segments [W, 4] = x0, z0, x1, z1; skip_start [W] int) from a list of point lists."""
    segs, skip = [], []
    for line in polylines:
        pts = np.asarray(line, dtype=float)
        closed = len(pts) > 2 and np.allclose(pts[0], pts[-1])
        for k in range(len(pts) - 1):
            if np.allclose(pts[k], pts[k + 1]):
                continue
            segs.append([pts[k, 0], pts[k, 1], pts[k + 1, 0], pts[k + 1, 1]])
            skip.append(1 if (k > 0 or closed) else 0)
    if not segs:
        return np.zeros((0, 4)), np.zeros(0, dtype=np.int32)
    return np.asarray(segs, dtype=float), np.asarray(skip, dtype=np.int32)


@ti.func
def closest_point(seg, skip_start, x):
    """Closest point of segment ``seg`` (x0, z0, x1, z1) to x; valid = 0 at a skipped start vertex."""
    a = ti.Vector([seg[0], seg[1]])
    b = ti.Vector([seg[2], seg[3]])
    ab = b - a
    s = ti.math.clamp((x - a).dot(ab) / ab.dot(ab), 0.0, 1.0)
    valid = 1
    if s <= 0.0 and skip_start != 0:
        valid = 0
    return a + s * ab, valid


def distance_to_polyline(points, px, pz) -> np.ndarray:
    """Distance of points (px, pz) to a polyline (numpy, for set-up and tests)."""
    pts = np.asarray(points, dtype=float)
    p = np.stack([np.asarray(px, float), np.asarray(pz, float)], axis=-1)
    best = np.full(p.shape[:-1], np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        s = np.clip(((p - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
        q = a + s[..., None] * ab
        best = np.minimum(best, np.linalg.norm(p - q, axis=-1))
    return best
