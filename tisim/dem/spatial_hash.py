"""Spatial hash: a uniform cell list built by counting sort, O(N).

Cells are squares of side >= the largest interaction distance laid over the domain with one
cell of margin; stones outside are clamped into the border cells (the domain guard reports
them).  ``hash_build`` counts stones per cell (parallel atomics), takes the exclusive prefix
sum of the counts (serial: a few thousand cells) and scatters stone indices into ``items``
in stone order (serial, so that neighbour lists are the same run to run).  Stones of cell c
are ``items[0, start[c]:start[c+1]]``.

Storage (ndarrays): ``cells`` i32 [3, ncell + 1] = count, start, cursor; ``items`` i32 [2, n]
= sorted stone indices, cell of each stone.  Grid geometry lives in the parameter array at
the ``H_*`` slots.
"""
import math

import taichi as ti

# parameter slots (see model.py for the full parameter array)
H_X0, H_Z0, H_CELL, H_NCX, H_NCZ = 23, 24, 25, 26, 27


def grid_geometry(x_range, z_range, cell_size: float) -> tuple[float, float, float, int, int]:
    """(x0, z0, h, ncx, ncz) of the hash grid over a domain (one cell of margin all round)."""
    h = float(cell_size)
    ncx = int(math.ceil((x_range[1] - x_range[0]) / h)) + 2
    ncz = int(math.ceil((z_range[1] - z_range[0]) / h)) + 2
    return float(x_range[0]) - h, float(z_range[0]) - h, h, ncx, ncz


@ti.func
def cell_coords(par: ti.template(), x):
    ncx = ti.cast(par[H_NCX], ti.i32)
    ncz = ti.cast(par[H_NCZ], ti.i32)
    ix = ti.math.clamp(ti.cast(ti.floor((x[0] - par[H_X0]) / par[H_CELL]), ti.i32), 0, ncx - 1)
    iz = ti.math.clamp(ti.cast(ti.floor((x[1] - par[H_Z0]) / par[H_CELL]), ti.i32), 0, ncz - 1)
    return ix, iz


@ti.func
def hash_build(st: ti.template(), par: ti.template(), cells: ti.template(), items: ti.template()):
    """Sort the stones (state vectors x, z, ...) into cells (top-level loops: call at the top of a kernel)."""
    n = st.shape[0]
    ncell = cells.shape[1] - 1
    ncx = ti.cast(par[H_NCX], ti.i32)
    for k in range(ncell + 1):
        cells[0, k] = 0
    for i in range(n):
        ix, iz = cell_coords(par, ti.Vector([st[i][0], st[i][1]]))
        cell = ix + iz * ncx
        items[1, i] = cell
        ti.atomic_add(cells[0, cell], 1)
    ti.loop_config(serialize=True)
    for k in range(ncell + 1):
        if k == 0:
            cells[1, 0] = 0
        else:
            cells[1, k] = cells[1, k - 1] + cells[0, k - 1]
    for k in range(ncell):
        cells[2, k] = cells[1, k]
    ti.loop_config(serialize=True)
    for i in range(n):
        cell = items[1, i]
        items[0, cells[2, cell]] = i
        cells[2, cell] += 1
