"""The stones' porous zone on the flume grid, moving with them (the concurrent coupler).

The staggered coupler hands the flume a polygon under the stones' profile with the zone's
porosity n (``[[flume.porous]]``, ``coupling.porous_zone``).  Here the same zone comes from the
discs themselves (:class:`~tisim.coupling.stone_porosity.StonePorosity`): a cell or face whose
disc fraction phi equals that of the packed section, phi_pack, is rubble of porosity n; one
partly covered (the section's surface, a stone rolling down the slope) is that fraction of it:

    f = min(phi / phi_pack, 1)        the zone's fraction of the cell (of the face)

and then the static flume's formulas (tisim/flume/geometry.py) with f for the zone's area or
length fraction:

    gamma = gamma_0 (1 - f (1 - n))                      (gamma_0: the flume without the zone)
    C_M   = the zone's where f > 0, the static value where the fixed geometry is porous
    sakakiyama:  r2 += C_D/(2 h) f^2 (1 - n)   (= C_D/(2h) (1 - gamma) with gamma = 1 - f(1 - n))
    van_gent:    r1 += f n^2 a',  r2 += f n^3 b'

so inside the packed section the flume sees exactly the staggered coupler's rubble, and the
2D discs' own solid fraction (~0.85) never reaches the water as a 3D porosity.  phi_pack is
measured once on the packed section (the median over cells and faces whose neighbours are all
covered), separately for cells, x-faces and z-faces.
"""
from __future__ import annotations

import numpy as np

from ..flume.geometry import POROSITY_FLOOR, van_gent_coefficients


def packed_fraction(phi: np.ndarray) -> float:
    """Median disc fraction over the entries whose 3 x 3 neighbourhood is all above half the
    largest (the section's inside); the median of the covered ones if none is."""
    phi = np.asarray(phi, float)
    top = float(phi.max()) if phi.size else 0.0
    if top <= 0.0:
        raise ValueError("packed_fraction: no disc covers the grid")
    full = phi > 0.5 * top
    inside = full.copy()
    for di in (-1, 0, 1):
        for dk in (-1, 0, 1):
            inside &= np.roll(np.roll(full, di, axis=0), dk, axis=1)
    inside[[0, -1], :] = False
    inside[:, [0, -1]] = False
    pick = phi[inside] if inside.any() else phi[full]
    return float(np.median(pick))


class SectionPorosity:
    """Maps the discs' fractions to the flume's porous fields (see the module docstring).

    static: the flume's :class:`~tisim.flume.geometry.Porosity` without the stones' zone;
    zone: that zone's :class:`~tisim.flume.options.PorousOptions` (n, C_M, the resistance law);
    grid: the flume grid; viscosity [m^2/s] for the van Gent law; packed: (phi_c, phi_x, phi_z)
    of the packed section (:func:`packed_fraction` of a :class:`StonePorosity`'s fractions).
    """

    def __init__(self, static, zone, grid, viscosity: float, packed):
        self.static, self.zone, self.grid, self.nu = static, zone, grid, float(viscosity)
        self.resistance = True   # False: the zone adds no R (the concurrent coupler's drag exchange)
        self.packed = tuple(float(p) for p in packed)
        if not all(p > 0.0 for p in self.packed):
            raise ValueError(f"SectionPorosity: packed fractions {self.packed}; allowed: > 0")

    @classmethod
    def measure(cls, static, zone, grid, viscosity, stone_porosity) -> "SectionPorosity":
        sp = stone_porosity
        packed = (packed_fraction(sp.cell_fraction), packed_fraction(sp.x_face_fraction),
                  packed_fraction(sp.z_face_fraction))
        return cls(static, zone, grid, viscosity, packed)

    def fields(self, phi_c, phi_x, phi_z) -> dict:
        """The keyword arguments of ``FlumeModel.set_porous_fields`` for disc fractions phi_c
        [nx, nz], phi_x [nx+1, nz], phi_z [nx, nz+1]."""
        s, z, g = self.static, self.zone, self.grid
        n = z.porosity
        fc, fx, fz = (np.minimum(np.asarray(p, float) / q, 1.0) for p, q in zip((phi_c, phi_x, phi_z), self.packed))
        gv = np.maximum(s.gv * (1.0 - fc * (1.0 - n)), POROSITY_FLOOR)
        gx = s.gx * (1.0 - fx * (1.0 - n))
        gz = s.gz * (1.0 - fz * (1.0 - n))
        cm = np.where(s.a_por > 0.0, s.cm, np.where(fc > 0.0, z.inertia_coefficient, 0.0))
        r1x, r2x, r1z, r2z = s.r1x.copy(), s.r2x.copy(), s.r1z.copy(), s.r2z.copy()
        if self.resistance and z.resistance == "sakakiyama":
            r2x += 0.5 * z.drag_coefficient / g.dx * fx * fx * (1.0 - n)
            r2z += 0.5 * z.drag_coefficient / g.dz * fz * fz * (1.0 - n)
        elif self.resistance:   # van Gent
            a1, b1 = van_gent_coefficients(z, self.nu)
            r1x += fx * n * a1 * n
            r2x += fx * n * b1 * n * n
            r1z += fz * n * a1 * n
            r2z += fz * n * b1 * n * n
        return dict(gv=gv, gx=gx, gz=gz, cm=cm, r1x=r1x, r2x=r2x, r1z=r1z, r2z=r2z)
