"""Polygons -> porosity of cells and faces, inertia and resistance coefficients, initial water.

Per cell, with a_obs the area fraction inside obstacles, a_j inside porous zone j (zones
do not overlap obstacles; an earlier zone wins where zones overlap) and a_c = 1 - a_obs -
sum_j a_j the clear fraction:

    gamma_v = max(a_c + sum_j a_j n_j, 1e-4)          (CADMAS V2 + (1 - V2) V1, floor PLOWER)

and the same with length fractions on each face for gamma_x, gamma_z.  C_M is the porous
zones' (area weighted) and 0 elsewhere, so lambda = gamma + (1 - gamma) C_M adds inertia only
in rubble.  The resistance on a face is R = r1 u + r2 |V| u with

    sakakiyama (CADMAS, cadmas.md section 1):  r1 = 0, r2 = C_D/(2 h) (1 - gamma_f)   (h: dx or dz)
    van_gent (Darcy velocity U = n u in the rubble):
        R/gamma = a' U + b' |U| U,  a' = alpha (1-n)^2/n^3 nu/D^2,  b' = beta (1-n)/n^3 /D
        r1 = f gamma_f a' n,  r2 = f gamma_f b' n^2      (f: the face's porous length fraction)

Initial water: F = (water area in the open part of the cell)/(open part), the fraction of
pore space filled.  Computed with shapely (vectorised over the cells a polygon touches).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon, box

from ..grid import Grid

POROSITY_FLOOR = 1e-4


@dataclass
class Porosity:
    gv: np.ndarray      # [nx, nz] cell porosity gamma_v
    gx: np.ndarray      # [nx+1, nz] x-face permeability gamma_x
    gz: np.ndarray      # [nx, nz+1] z-face permeability gamma_z
    cm: np.ndarray      # [nx, nz] inertia coefficient C_M
    solid: np.ndarray   # [nx, nz] bool: cell entirely inside obstacles
    r1x: np.ndarray     # [nx+1, nz] linear resistance on x-faces [1/s]
    r2x: np.ndarray     # [nx+1, nz] quadratic resistance on x-faces [1/m]
    r1z: np.ndarray
    r2z: np.ndarray
    a_por: np.ndarray   # [nx, nz] porous area fraction (for frames)


def _polygon(points) -> Polygon:
    poly = Polygon(points)
    if not poly.is_valid:
        poly = poly.buffer(0)
    return poly


def _cell_fractions(grid: Grid, geom) -> np.ndarray:
    """Area fraction of each cell inside ``geom`` [nx, nz]."""
    out = np.zeros((grid.nx, grid.nz))
    if geom is None or geom.is_empty:
        return out
    x0, z0, x1, z1 = geom.bounds
    i0 = max(int(np.floor((x0 - grid.x0) / grid.dx)) - 1, 0)
    i1 = min(int(np.ceil((x1 - grid.x0) / grid.dx)) + 1, grid.nx)
    k0 = max(int(np.floor((z0 - grid.z0) / grid.dz)) - 1, 0)
    k1 = min(int(np.ceil((z1 - grid.z0) / grid.dz)) + 1, grid.nz)
    if i0 >= i1 or k0 >= k1:
        return out
    I, K = np.meshgrid(np.arange(i0, i1), np.arange(k0, k1), indexing="ij")
    xa = grid.x0 + I * grid.dx
    za = grid.z0 + K * grid.dz
    boxes = shapely.box(xa, za, xa + grid.dx, za + grid.dz)
    shapely.prepare(geom)
    inside = shapely.contains(geom, boxes)
    touch = shapely.intersects(geom, boxes) & ~inside
    frac = inside.astype(float)
    if touch.any():
        frac[touch] = shapely.area(shapely.intersection(boxes[touch], geom)) / (grid.dx * grid.dz)
    out[i0:i1, k0:k1] = np.clip(frac, 0.0, 1.0)
    return out


def _face_fractions(grid: Grid, geom, axis: str) -> np.ndarray:
    """Length fraction of each x-face (axis "x") or z-face (axis "z") inside ``geom``."""
    shape = (grid.nx + 1, grid.nz) if axis == "x" else (grid.nx, grid.nz + 1)
    out = np.zeros(shape)
    if geom is None or geom.is_empty:
        return out
    I, K = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    if axis == "x":
        xa, za = grid.x0 + I * grid.dx, grid.z0 + K * grid.dz
        xb, zb, length = xa, za + grid.dz, grid.dz
    else:
        xa, za = grid.x0 + I * grid.dx, grid.z0 + K * grid.dz
        xb, zb, length = xa + grid.dx, za, grid.dx
    x0, z0, x1, z1 = geom.bounds
    near = (np.maximum(xa, xb) >= x0 - grid.dx) & (np.minimum(xa, xb) <= x1 + grid.dx) & \
           (np.maximum(za, zb) >= z0 - grid.dz) & (np.minimum(za, zb) <= z1 + grid.dz)
    if not near.any():
        return out
    coords = np.stack([np.stack([xa[near], za[near]], -1), np.stack([xb[near], zb[near]], -1)], axis=1)
    lines = shapely.linestrings(coords)
    shapely.prepare(geom)
    out[near] = np.clip(shapely.length(shapely.intersection(lines, geom)) / length, 0.0, 1.0)
    return out


def van_gent_coefficients(zone, nu: float) -> tuple[float, float]:
    """(a', b') of the van Gent law for a porous zone (the module docstring): a' = alpha (1-n)^2/n^3
    nu/D^2 [1/s], b' = beta (1-n)/n^3 /D [1/m]."""
    n = zone.porosity
    return (zone.alpha * (1 - n) ** 2 / n ** 3 * nu / zone.d50 ** 2, zone.beta * (1 - n) / n ** 3 / zone.d50)


def build_porosity(grid: Grid, flume) -> Porosity:
    """Porosity, inertia and resistance fields from the case's obstacles and porous zones."""
    obst = shapely.unary_union([_polygon(o.polygon) for o in flume.obstacles]) if flume.obstacles else None
    a_obs = _cell_fractions(grid, obst)
    fx_obs = _face_fractions(grid, obst, "x")
    fz_obs = _face_fractions(grid, obst, "z")
    taken = obst
    gv = 1.0 - a_obs
    gx = 1.0 - fx_obs
    gz = 1.0 - fz_obs
    cm_num = np.zeros_like(gv)
    a_por_total = np.zeros_like(gv)
    r1x, r2x = np.zeros_like(gx), np.zeros_like(gx)
    r1z, r2z = np.zeros_like(gz), np.zeros_like(gz)
    cd_face_x, cd_face_z = np.zeros_like(gx), np.zeros_like(gz)
    nu = flume.viscosity
    for zone in flume.porous:
        geom = _polygon(zone.polygon)
        if taken is not None:
            geom = geom.difference(taken)
        a = _cell_fractions(grid, geom)
        fx = _face_fractions(grid, geom, "x")
        fz = _face_fractions(grid, geom, "z")
        n = zone.porosity
        gv -= a * (1.0 - n)
        gx -= fx * (1.0 - n)
        gz -= fz * (1.0 - n)
        cm_num += a * zone.inertia_coefficient
        a_por_total += a
        if zone.resistance == "sakakiyama":
            cd_face_x += fx * zone.drag_coefficient
            cd_face_z += fz * zone.drag_coefficient
        else:
            a1, b1 = van_gent_coefficients(zone, nu)
            r1x += fx * n * a1 * n
            r2x += fx * n * b1 * n * n
            r1z += fz * n * a1 * n
            r2z += fz * n * b1 * n * n
        taken = geom if taken is None else taken.union(geom)
    gv = np.maximum(gv, POROSITY_FLOOR)
    gx = np.maximum(gx, 0.0)
    gz = np.maximum(gz, 0.0)
    cm = np.where(a_por_total > 0, cm_num / np.maximum(a_por_total, 1e-300), 0.0)
    # Sakakiyama-Kajima: R = C_D/(2 h) (1 - gamma_f) u |V|, C_D the face's porous-weighted value
    r2x += 0.5 * cd_face_x / grid.dx * (1.0 - gx)
    r2z += 0.5 * cd_face_z / grid.dz * (1.0 - gz)
    solid = a_obs > 1.0 - 1e-9
    gx[gx < 1e-9] = 0.0
    gz[gz < 1e-9] = 0.0
    return Porosity(gv=gv, gx=gx, gz=gz, cm=cm, solid=solid, r1x=r1x, r2x=r2x, r1z=r1z, r2z=r2z,
                    a_por=a_por_total)


def initial_water(grid: Grid, flume) -> np.ndarray:
    """F [nx, nz]: the filled fraction of each cell's open part."""
    w = flume.water
    parts = [_polygon(r) for r in w.regions]
    if w.level is not None:
        parts.append(box(grid.x0 - 1.0, grid.z0 - 1.0, grid.x1 + 1.0, min(w.level, grid.z1 + 1.0)))
    water = shapely.unary_union(parts) if parts else None
    obst = shapely.unary_union([_polygon(o.polygon) for o in flume.obstacles]) if flume.obstacles else None
    if water is None:
        return np.zeros((grid.nx, grid.nz))
    open_water = water.difference(obst) if obst is not None else water
    a_water = _cell_fractions(grid, open_water)
    a_open = 1.0 - _cell_fractions(grid, obst)
    with np.errstate(invalid="ignore", divide="ignore"):
        F = np.where(a_open > 1e-9, a_water / a_open, 0.0)
    F = np.clip(F, 0.0, 1.0)
    F[F < 1e-6] = 0.0
    F[F > 1.0 - 1e-6] = 1.0
    return F
