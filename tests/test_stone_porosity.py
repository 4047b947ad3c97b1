"""The stones' solid fractions on the flume grid (issue 14, part 1): exact disc areas per cell and
covered lengths per face against closed forms, a hexagonal packing's solid fraction, and the
smoothing's conservation and spread."""
import math

import numpy as np
import pytest

from tisim import runtime
from tisim.coupling.stone_porosity import StonePorosity, diffusion_steps
from tisim.grid import Grid

GRID = Grid(x0=-3.0, z0=-2.0, dx=1.0, dz=0.25, nx=9, nz=18)  # the paper flume's cell shape


def segment_area(r, d):
    """Area of the disc of radius r beyond a line at distance d from its centre."""
    return r * r * math.acos(d / r) - d * math.sqrt(r * r - d * d)


def test_a_disc_area_summed_over_the_cells_is_pi_r_squared():
    """For discs placed anywhere (straddling faces and corners, smaller and larger than a cell),
    the cell areas add up to pi r^2 to 1e-14 of it (the issue asks 1e-12; measured 8e-16), and
    no cell holds more than its own area or less than nothing; the same with fewer stones than
    the capacity."""
    rng = np.random.default_rng(3)
    for r in (0.1, 0.4, 1.3):
        sp = StonePorosity(GRID, 1, r)
        for _ in range(20):
            c = rng.uniform([-1.0, -0.5], [1.0, 0.5])
            sp.update([c], [r])
            a = sp.cell_area
            err = abs(a.sum() - math.pi * r * r) / (math.pi * r * r)
            assert err < 1e-14, f"disc r = {r} at {c}: the cells hold {a.sum()!r} m^2 against pi r^2 (error {err:.2e})"
            assert a.min() >= 0.0 and a.max() <= GRID.dx * GRID.dz * (1 + 1e-12)
    # fewer stones than the capacity: the spare slots add nothing
    sp = StonePorosity(GRID, 50, 0.4)
    sp.update([[0.3, -0.2]], [0.4])
    assert abs(sp.cell_area.sum() - math.pi * 0.16) < 1e-14 * math.pi * 0.16, "spare slots changed the sum"


def test_cell_areas_of_cut_discs_against_the_circular_segment():
    """A disc centred on a cell corner puts a quarter in each of the four cells; a disc cut by a
    face at distance d from its centre puts the circular segment r^2 acos(d/r) - d sqrt(r^2 - d^2)
    beyond it (to 1e-13 of the disc's area)."""
    r = 0.2
    sp = StonePorosity(GRID, 1, r)
    sp.update([[0.0, 0.0]], [r])  # the corner of cells (2, 7), (3, 7), (2, 8), (3, 8)
    a = sp.cell_area
    q = math.pi * r * r / 4
    assert np.allclose(a[2:4, 7:9], q, rtol=0, atol=1e-13 * q), f"quarters {a[2:4, 7:9]} against {q}"
    d = 0.07
    sp.update([[-d, 0.125]], [0.1])  # centre in column 2 (x in [-1, 0]), the face x = 0 at distance d
    a = sp.cell_area
    want = segment_area(0.1, d)
    assert abs(a[3].sum() - want) < 1e-13, f"segment beyond the face: {a[3].sum()!r} against {want!r}"
    assert abs(a[2].sum() - (math.pi * 0.01 - want)) < 1e-13


def test_face_cover_is_the_chord():
    """The covered lengths of the x-faces in one column add up to the chord 2 sqrt(r^2 - d^2) of the
    line at distance d from the centre, and of the z-faces in one row the same."""
    r = 0.6
    sp = StonePorosity(GRID, 1, r)
    c = np.array([0.23, -0.31])
    sp.update([c], [r])
    lx = sp.x_face_fraction * GRID.dz
    lz = sp.z_face_fraction * GRID.dx
    for i, x in enumerate(GRID.x0 + np.arange(GRID.nx + 1) * GRID.dx):
        d = abs(x - c[0])
        want = 2 * math.sqrt(r * r - d * d) if d < r else 0.0
        assert abs(lx[i].sum() - want) < 1e-13, f"x-face column at x = {x}: {lx[i].sum()!r} against the chord {want!r}"
    for k, z in enumerate(GRID.z0 + np.arange(GRID.nz + 1) * GRID.dz):
        d = abs(z - c[1])
        want = 2 * math.sqrt(r * r - d * d) if d < r else 0.0
        assert abs(lz[:, k].sum() - want) < 1e-13, f"z-face row at z = {z}: {lz[:, k].sum()!r} against {want!r}"


def hex_lattice(r, x_range, z_range, offset):
    """Centres of touching discs of radius r on a hexagonal lattice covering a range."""
    pts = []
    row = 2 * math.sqrt(3) * r / 2  # sqrt(3) r between rows
    for j in range(int((z_range[1] - z_range[0]) / row) + 3):
        z = z_range[0] - row + j * row + offset[1]
        shift = r if j % 2 else 0.0
        for i in range(int((x_range[1] - x_range[0]) / (2 * r)) + 3):
            pts.append((x_range[0] - 2 * r + i * 2 * r + shift + offset[0], z))
    return np.asarray(pts)


def test_hexagonal_packing_has_the_closed_form_solid_fraction():
    """Touching equal discs on a hexagonal lattice fill pi / (2 sqrt 3) = 0.9069 of the plane: the
    disc area in a block of whole lattice periods (2r x 2 sqrt(3) r, two discs each), placed at any
    offset to the grid, is that fraction of the block to 1e-14 (measured 1e-16)."""
    r = 0.1875  # the paper's D = 0.375 m
    nxp, nzp = 8, 6
    w, h = nxp * 2 * r, nzp * 2 * math.sqrt(3) * r
    dx, dz = w / 4, h / 16  # the block is the whole grid: 4 x 16 cells
    grid = Grid(x0=0.0, z0=0.0, dx=dx, dz=dz, nx=4, nz=16)
    pts = hex_lattice(r, (0.0, w), (0.0, h), offset=(0.0731, 0.0412))
    sp = StonePorosity(grid, len(pts), r)
    sp.update(pts, r)
    frac = sp.cell_area.sum() / (w * h)
    want = math.pi / (2 * math.sqrt(3))
    assert abs(frac - want) < 1e-14, f"hexagonal packing: solid fraction {frac!r} against pi/(2 sqrt 3) = {want!r}"


def test_smoothing_keeps_the_solid_area_and_spreads_by_sigma():
    """The smoothed fields hold the same total (to 1e-14; measured 1e-16) and their spread grows
    by exactly sigma^2 per direction: the explicit scheme's variance adds 2 tau = sigma^2 while the
    field stays off the array's ends (to 1e-14 m^2; measured 3e-17)."""
    r, sigma = 0.1875, 0.375
    grid = Grid(x0=-6.0, z0=-3.0, dx=1.0, dz=0.25, nx=12, nz=24)
    raw = StonePorosity(grid, 1, r)
    smooth = StonePorosity(grid, 1, r, smoothing=sigma)
    c = [0.05, 0.1]  # straddling the x-face at x = 0
    raw.update([c], [r])
    smooth.update([c], [r])
    a0, a1 = raw.cell_area, smooth.cell_area
    assert abs(a1.sum() - a0.sum()) < 1e-14 * a0.sum(), f"smoothing changed the solid area: {a0.sum()!r} -> {a1.sum()!r}"
    xc, zc = grid.xc(), grid.zc()

    def var(a, axis, pos):
        m = a.sum(axis=axis)
        mean = (m * pos).sum() / m.sum()
        return (m * (pos - mean) ** 2).sum() / m.sum()

    steps, _, _ = diffusion_steps(sigma, grid.dx, grid.dz)
    for name, axis, pos in (("x", 1, xc), ("z", 0, zc)):
        got = var(a1, axis, pos) - var(a0, axis, pos)
        assert abs(got - sigma ** 2) < 1e-14, \
            f"smoothing ({steps} steps) spread the disc by {got!r} m^2 in {name}, against sigma^2 = {sigma ** 2!r}"
    # the smoothing runs on the box the disc reaches widened by a cell per step: the whole grid's
    # explicit diffusion (numpy, every cell) gives the same field
    ref = a0.copy()
    _, cx, cz = diffusion_steps(sigma, grid.dx, grid.dz)
    for _ in range(steps):
        p = np.pad(ref, 1, mode="edge")  # edge copies: no flux through the ends
        ref = ref + cx * (p[:-2, 1:-1] - ref) + cx * (p[2:, 1:-1] - ref) + cz * (p[1:-1, :-2] - ref) + cz * (p[1:-1, 2:] - ref)
    assert np.abs(a1 - ref).max() < 1e-15 * a0.max(), "the boxed smoothing differs from the whole grid's"
    lx0, lx1 = raw.x_face_fraction, smooth.x_face_fraction
    assert lx0.sum() > 0 and abs(lx1.sum() - lx0.sum()) < 1e-14 * lx0.sum(), "smoothing changed the covered face length"


def test_the_parallel_gather_gives_the_cpu_sums_bit_for_bit():
    """The GPU algorithms (parallel binning, as on Vulkan or CUDA) give the CPU's sums to the last
    bit: every cell gathers its discs in the same bin and stone order."""
    rng = np.random.default_rng(7)
    pts = rng.uniform([-3.0, -2.0], [6.0, 2.5], size=(300, 2))
    rad = rng.uniform(0.1, 0.3, 300)
    out = []
    for parallel in (False, True):
        with runtime.force_parallel_algorithms(parallel):
            sp = StonePorosity(GRID, 300, 0.3, smoothing=0.2)
        sp.update(pts, rad)
        out.append((sp.cell_area, sp.x_face_fraction, sp.z_face_fraction))
    for a, b in zip(*out):
        assert np.array_equal(a, b), f"{np.count_nonzero(a != b)} entries differ between the CPU and GPU algorithms"


def test_bad_arguments_are_refused_with_the_value():
    with pytest.raises(ValueError, match="max_radius"):
        StonePorosity(GRID, 1, 0.0)
    with pytest.raises(ValueError, match="smoothing"):
        StonePorosity(GRID, 1, 0.1, smoothing=-1.0)
    sp = StonePorosity(GRID, 2, 0.1)
    with pytest.raises(ValueError, match="capacity"):
        sp.update(np.zeros((3, 2)), 0.1)
    with pytest.raises(ValueError, match="max_radius"):
        sp.update(np.zeros((1, 2)), 0.2)
    with pytest.raises(ValueError, match="stone 1 at"):
        sp.update([[0.0, 0.0], [np.nan, 0.0]], 0.1)
    with pytest.raises(ValueError, match="radii > 0"):
        sp.update([[0.0, 0.0], [1.0, 0.0]], [0.1, 0.0])


def test_a_clumps_discs_add_up_to_its_union_not_their_sum():
    """Clumps (issue 17): each disc weighted by its share of the union's area / pi r^2, the cells
    hold the clump's union area (the overlaps counted once) wherever it lies, to 1e-14 of it
    (measured ~1e-16; the shares add up to the union's area exactly), where the unweighted discs
    overcount it by their lenses (by 24 % and more for these shapes)."""
    from tisim.dem.clumps import make_clump, shape_template

    rng = np.random.default_rng(5)
    for name, elong in (("pair", 1.5), ("triangle", 1.0), ("block", 1.4)):
        c = make_clump(*shape_template(name, elong), diameter=0.5)
        w = c.shares / (math.pi * c.radii ** 2)
        assert np.all((w > 0.0) & (w <= 1.0)), f"{name}: weights {w}"
        sp = StonePorosity(GRID, len(c.radii), float(c.radii.max()), weights=w)
        raw = StonePorosity(GRID, len(c.radii), float(c.radii.max()))
        for _ in range(10):
            t = rng.uniform(0.0, 2.0 * math.pi)
            R = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
            pos = rng.uniform([-1.0, -0.5], [1.0, 0.5]) + c.offsets @ R.T
            sp.update(pos, c.radii)
            raw.update(pos, c.radii)
            err = abs(sp.cell_area.sum() - c.area) / c.area
            assert err < 1e-14, f"{name}: the cells hold {sp.cell_area.sum()!r} m^2 of a clump of {c.area!r} m^2 ({err:.1e})"
            over = raw.cell_area.sum() / c.area - 1.0
            assert over > 0.2, f"{name}: the unweighted discs should overcount the union (by {over:.3f})"
    with pytest.raises(ValueError, match="weights of 2 stones"):
        StonePorosity(GRID, 3, 0.2, weights=[0.5, 0.5])
    with pytest.raises(ValueError, match="stone 1's 1.5"):
        StonePorosity(GRID, 2, 0.2, weights=[0.5, 1.5])
