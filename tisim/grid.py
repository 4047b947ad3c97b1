"""Staggered (MAC) grid in the x-z plane.  The index convention, stated once:

    cell (i, k), 0 <= i < nx, 0 <= k < nz     centre (x0 + (i + 1/2) dx, z0 + (k + 1/2) dz)
        p, F, gamma_v, lambda_v, C_M, C_D live here
    x-face (i, k), 0 <= i <= nx, 0 <= k < nz  at (x0 + i dx, z0 + (k + 1/2) dz)
        the LEFT face of cell i (face nx is the right boundary); u, gamma_x live here
    z-face (i, k), 0 <= i < nx, 0 <= k <= nz  at (x0 + (i + 1/2) dx, z0 + k dz)
        the BOTTOM face of cell k (face nz is the top boundary); w, gamma_z live here

As in CADMAS-SURF (cadmas.md section 1): u(i) is the left face of cell i, w(k) the bottom
face of cell k.  Arrays are stored [i, k] (x first).  Uniform dx, dz.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Grid:
    """Uniform staggered grid: origin (x0, z0) at the bottom-left corner, nx x nz cells."""

    x0: float
    z0: float
    dx: float
    dz: float
    nx: int
    nz: int

    @classmethod
    def covering(cls, x_range, z_range, dx: float, dz: float) -> "Grid":
        """The grid of cells dx x dz covering [x_min, x_max] x [z_min, z_max] (rounded to whole cells)."""
        nx = int(round((x_range[1] - x_range[0]) / dx))
        nz = int(round((z_range[1] - z_range[0]) / dz))
        return cls(float(x_range[0]), float(z_range[0]), float(dx), float(dz), max(nx, 1), max(nz, 1))

    @property
    def x1(self) -> float:
        return self.x0 + self.nx * self.dx

    @property
    def z1(self) -> float:
        return self.z0 + self.nz * self.dz

    @property
    def cells(self) -> int:
        return self.nx * self.nz

    def xc(self) -> np.ndarray:
        """Cell-centre x [nx]."""
        return self.x0 + (np.arange(self.nx) + 0.5) * self.dx

    def zc(self) -> np.ndarray:
        """Cell-centre z [nz]."""
        return self.z0 + (np.arange(self.nz) + 0.5) * self.dz

    def xf(self) -> np.ndarray:
        """x-face positions [nx + 1]."""
        return self.x0 + np.arange(self.nx + 1) * self.dx

    def zf(self) -> np.ndarray:
        """z-face positions [nz + 1]."""
        return self.z0 + np.arange(self.nz + 1) * self.dz

    def cell_of(self, x: float, z: float) -> tuple[int, int]:
        """The cell containing (x, z) (clamped to the grid)."""
        i = int(np.clip(np.floor((x - self.x0) / self.dx), 0, self.nx - 1))
        k = int(np.clip(np.floor((z - self.z0) / self.dz), 0, self.nz - 1))
        return i, k
