"""The pressure solve's multigrid: Galerkin coarse operators, operator-dependent interpolation,
and iterations that do not grow with the grid."""
import numpy as np
import pytest
import scipy.sparse as sp

from tisim.flume import pressure
from tisim.flume.model import FlumeModel
from tisim.flume.options import FlumeOptions
from tisim.options import parse


def level_arrays(m, l):
    """Level l of the model's multigrid as numpy arrays (n columns x nz rows)."""
    mg = m.mg.to_numpy()
    row = m.lv.to_numpy()[l].astype(int)
    n, nz = int(row[pressure.L_NX]), m.grid.nz

    def get(col, shape):
        o = row[col]
        return mg[o:o + shape[0] * shape[1]].reshape(shape)

    return dict(n=n, D=get(pressure.L_D, (n, nz)), CX=get(pressure.L_CX, (n + 1, nz)),
                WM=get(pressure.L_WM, (n + 1, nz)), WP=get(pressure.L_WP, (n + 1, nz)),
                CZ=get(pressure.L_CZ, (n, nz + 1)), PL=get(pressure.L_PL, (n, nz)), PR=get(pressure.L_PR, (n, nz)))


def matrix(a, nz):
    """The level's operator as a sparse matrix (inactive cells: empty rows)."""
    n = a["n"]
    idx = lambda i, k: i * nz + k  # noqa: E731
    rows, cols, vals = [], [], []
    for i in range(n):
        for k in range(nz):
            if a["D"][i, k] > 0:
                rows.append(idx(i, k)); cols.append(idx(i, k)); vals.append(a["D"][i, k])
    def pair(p, q, c):
        if c != 0.0:
            rows.extend([p, q]); cols.extend([q, p]); vals.extend([-c, -c])
    for i in range(n):
        for k in range(1, nz):
            pair(idx(i, k - 1), idx(i, k), a["CZ"][i, k])
    for f in range(1, n):
        for k in range(nz):
            pair(idx(f - 1, k), idx(f, k), a["CX"][f, k])
            if k > 0:
                pair(idx(f - 1, k), idx(f, k - 1), a["WM"][f, k])
            if k + 1 < nz:
                pair(idx(f - 1, k), idx(f, k + 1), a["WP"][f, k])
    return sp.csr_matrix((vals, (rows, cols)), shape=(n * nz, n * nz))


def prolongation(a, nc, nz):
    n = a["n"]
    rows, cols, vals = [], [], []
    for i in range(n):
        for k in range(nz):
            for J, w in ((i // 2, a["PL"][i, k]), (i // 2 + 1, a["PR"][i, k])):
                if w != 0.0:
                    assert J < nc, f"fine column {i} interpolates from coarse column {J} of {nc}"
                    rows.append(i * nz + k); cols.append(J * nz + k); vals.append(w)
    return sp.csr_matrix((vals, (rows, cols)), shape=(n * nz, nc * nz))


def model(nx_cells, nz_cells, **extra):
    """The porous dam break on a given grid: free surface, an obstacle, a porous block."""
    o = dict(x=[0.0, 0.4], z=[0.0, 0.15], dx=0.4 / nx_cells, dz=0.15 / nz_cells,
             water={"regions": [[[0, 0], [0.1, 0], [0.1, 0.12], [0, 0.12]]]},
             porous=[{"polygon": [[0.2, 0.0], [0.28, 0.0], [0.28, 0.09], [0.2, 0.09]], "porosity": 0.49}],
             obstacles=[{"polygon": [[0.33, 0.0], [0.4, 0.0], [0.4, 0.02]]}])
    o.update(extra)
    return FlumeModel(parse(FlumeOptions, o))


def test_coarse_operators_are_galerkin_products_of_the_interpolation():
    """Every coarse level is A_c = P^T A P of the level below, with P from the stored weights
    (even columns 1, odd columns the black-box weights), to 1e-12 of the operator's scale, with a
    positive diagonal on every active coarse cell.  An odd cell's two weights sum to at most 1
    (plus round-off; less where a Dirichlet term sits in its diagonal), and none is negative (a
    coarse level's nine-point operator has small positive off-diagonals, so a lumped coupling
    can be: it is taken as 0)."""
    m = model(41, 23)
    for _ in range(20):
        m.step()
    nz = m.grid.nz
    for l in range(m.nlev - 1):
        fine, coarse = level_arrays(m, l), level_arrays(m, l + 1)
        A = matrix(fine, nz)
        P = prolongation(fine, coarse["n"], nz)
        w = fine["PL"][1::2] + fine["PR"][1::2]
        lo = min(fine["PL"].min(), fine["PR"].min())
        assert lo >= 0.0 and w.max() <= 1 + 1e-12, \
            f"level {l}: interpolation weights down to {lo:.3g}, sums up to {w.max()!r}"
        want = (P.T @ A @ P).toarray()
        got = matrix(coarse, nz).toarray()
        scale = np.abs(want).max()
        err = np.abs(got - want).max() / scale
        assert err < 1e-12, f"level {l + 1}: coarse operator differs from P^T A P by {err:.3g} of its scale"
        active = coarse["D"] > 0
        assert (np.diag(want).reshape(coarse["n"], nz)[active] > 0).all()


def test_pressure_iterations_do_not_grow_with_the_grid():
    """CG iterations per step (relative residual 1e-9, the first three steps of the porous dam
    break) on 50 x 19 cells and 2, 4 and 8 times finer (the finest, 60,800 cells, takes the
    parallel path): measured 4, 5, 5, 5.  Pairwise aggregation, before, needed 7, 10.7, 15.3,
    21.7 (1.38x per halving).  Allowed: at most 1.3x from the second grid to the finest and 1.6x
    from the coarsest."""
    its = []
    for f in (1, 2, 4, 8):
        m = model(50 * f, 19 * f, solver={"tolerance": 1e-9})
        n = 0
        for _ in range(3):
            m.step(1e-4)
            n += m.iterations
        its.append(n / 3)
    assert its[3] <= 1.3 * its[1] and its[3] <= 1.6 * its[0], \
        f"iterations per step on 50x19, 100x38, 200x76, 400x152 cells: {its}: they grow with the grid"


def test_parallel_build_gives_the_serial_levels_bit_for_bit():
    """The CPU's parallel build of the coarse levels (large grids) computes every cell as the
    one-thread build does: the whole multigrid array is the same to the last bit."""
    m = model(400, 152)
    assert m.npar > 0, "the 60,800-cell grid should take the parallel build"
    for _ in range(3):
        m.step(1e-4)
    pressure.build_levels_parallel(m.mg, m.lv, m.grid.nz, m.nlev, m.npar)
    par = m.mg.to_numpy()
    pressure.build_levels(m.mg, m.lv, m.grid.nz, m.nlev)
    ser = m.mg.to_numpy()
    diff = np.flatnonzero(par != ser)
    assert diff.size == 0, f"{diff.size} multigrid entries differ between the parallel and the serial build"
