"""Pressure Poisson solve: ghost-fluid free surface, conjugate gradients with a multigrid
preconditioner.

Equation (continuity, eq. 1, applied to u = u~ - beta grad q with q = p dt/rho), for every
liquid cell P (F >= 1/2, not solid):

    sum_faces c_f (q_P - q_nb) = -sum_faces (+-) A_f gamma_f u~_f        c_f = A_f gamma_f beta_f / h_f

A_f the face length, h_f the centre distance.  Free surface (ghost fluid, Gibou et al. 2002):
across a face to an air cell the interface lies at theta h from P's centre,
theta = clamp(F_P - 1/2 + F_air, theta_min, 1), where p = 0; the face adds c_f/theta to the
diagonal.  Open boundaries: p = 0 on the boundary face (half a cell: 2 c_f).  Walls and
obstacles: no flux (Neumann).  The matrix is symmetric positive definite, so CG applies; a
tank at rest is hydrostatic to round-off (cadmas.md's surface-cell interpolation gives a
non-symmetric matrix that needs BiCGSTAB).

Preconditioner: one V-cycle of a multigrid with x-semicoarsening (columns paired level by
level, nz rows kept) and z-line Gauss-Seidel (zebra: even then odd columns, each column a
tridiagonal solve).  Line smoothing handles the strong vertical coupling of flat cells
(dx = 4 dz in the paper: c_z/c_x = 16).  Coarse column I sits on fine column 2I; an odd fine
column takes the two neighbours' corrections with operator-dependent weights (Dendy 1982,
"Black box multigrid", J. Comput. Phys. 48, 366-386; lumped over the three rows:
w_L = c_L / (a_PP - c_down - c_up), c_L the couplings to the left column), and the coarse operator is Galerkin's A_c = P^T A P: nine points on every
coarse level (the diagonal couplings of the odd columns' interpolation).  Two exact shortcuts
of this P with zebra smoothing: after the pre-smoothing's odd sweep the odd columns carry no
residual, so the restriction P^T r is the even columns' residual; the post-smoothing's odd
sweep overwrites the odd columns, so the prolongation need only add to the even ones.  So the
weights enter the coarse operators alone.  The cycle is symmetric, as CG needs.  Its
iterations grow 1.10-1.15x per halving of the cells (docs/flume.md); pairwise aggregation,
before 2026-12-20, grew 1.38x and needed 2-4 times as many.
"""
import taichi as ti

from .layout import (grid_dims, B_OPEN, C_DIAG, C_F, C_LIQ, C_P, C_Q, C_RHS, C_SOLID, F_B, F_COEF, F_G, F_THETA, F_UT,
                     P_DX, P_DZ, P_G, P_RHO, P_THETA_MIN, P_Z0)

ND = ti.types.ndarray()
# columns of the level table lv[l, :]: the level's column count, then offsets into mg of its
# diagonal D, face couplings between columns i-1 and i (CX: row k to row k; WM: row k to k-1;
# WP: row k to k+1; zero on level 0), couplings within a column CZ, solution X, right-hand side
# B, line factors CP, DP, IM, and the interpolation weights PL, PR from this level's coarse
# columns i // 2 and i // 2 + 1 (PL = 1 on an even active column)
L_NX, L_D, L_CX, L_CZ, L_X, L_B, L_CP, L_DP, L_IM, L_WM, L_WP, L_PL, L_PR = range(13)
NLV = 13


class LevelTable(tuple):
    """The level table on the host, indexed like the ndarray ``lv`` (``lv[l, L_NX]``), for the
    GPU kernels that take it as a template: every level size and offset is then a compile-time
    constant, so every loop has a constant range and launches just its threads (a loop with a
    run-time range launches 65536 on Vulkan; on llvmpipe the V-cycle's 54 loops cost 190 ms
    that way).  Kernels taking it compile once per grid."""

    def __getitem__(self, key):
        if isinstance(key, tuple):
            return tuple.__getitem__(self, key[0])[key[1]]
        return tuple.__getitem__(self, key)


def level_table(nx: int, nz: int, min_columns: int = 2):
    """Level sizes and offsets into the flat multigrid array; returns (table rows, total size)."""
    rows, off = [], 0
    n = nx
    while True:
        sizes = [n * nz, (n + 1) * nz, n * (nz + 1), n * nz, n * nz, n * nz, n * nz, n * nz, (n + 1) * nz,
                 (n + 1) * nz, n * nz, n * nz]
        row = [n]
        for s in sizes:
            row.append(off)
            off += s
        rows.append(row)
        if n <= min_columns:
            break
        n = (n + 1) // 2
    return rows, off


@ti.func
def column_level(C: ti.template(), par: ti.template(), i, nz):
    """Water level of column i: z0 + sum_k F dz (solid cells full); nz = C.shape[2]."""
    eta = par[P_Z0]
    for k in range(nz):
        eta += (1.0 if C[C_SOLID, i, k] > 0.5 else C[C_F, i, k]) * par[P_DZ]
    return eta


@ti.kernel
def assemble(C: ND, X: ND, Z: ND, par: ND, mg: ND, lv: ND, dt: float, left: ti.template(), right: ti.template(),
             top: ti.template(), serial: ti.template(), dims: ti.template()):
    """Liquid cells, face couplings, ghost distances, diagonal, right-hand side; level 0 of mg.

    Open side boundaries hold the hydrostatic pressure of the adjacent column's water level,
    p_b = rho g (eta - z), on the boundary face (Dirichlet half a cell from the centres)."""
    nx, nz = grid_dims(C, dims)
    dx = par[P_DX]
    dz = par[P_DZ]
    tmin = par[P_THETA_MIN]
    eta_l = column_level(C, par, 0, nz)
    eta_r = column_level(C, par, nx - 1, nz)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        C[C_LIQ, i, k] = 1.0 if (C[C_SOLID, i, k] < 0.5 and C[C_F, i, k] >= 0.5) else 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx + 1, nz):
        c = dz * X[F_G, i, k] * X[F_B, i, k] / dx
        X[F_COEF, i, k] = c
        if 0 < i < nx:
            fl = C[C_F, i - 1, k]
            fr = C[C_F, i, k]
            X[F_THETA, i, k] = ti.math.clamp(ti.max(fl, fr) - 0.5 + ti.min(fl, fr), tmin, 1.0)
        else:
            X[F_THETA, i, k] = 0.5
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz + 1):
        c = dx * Z[F_G, i, k] * Z[F_B, i, k] / dz
        Z[F_COEF, i, k] = c
        if 0 < k < nz:
            fd = C[C_F, i, k - 1]
            fu = C[C_F, i, k]
            Z[F_THETA, i, k] = ti.math.clamp(ti.max(fd, fu) - 0.5 + ti.min(fd, fu), tmin, 1.0)
        else:
            Z[F_THETA, i, k] = 0.5
    oD, oCX, oCZ, oB = lv[0, L_D], lv[0, L_CX], lv[0, L_CZ], lv[0, L_B]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        diag = 0.0
        rhs = 0.0
        if C[C_LIQ, i, k] > 0.5:
            # x-faces: left (i) and right (i + 1)
            for s in ti.static(range(2)):
                f = i + s
                n_i = i - 1 + 2 * s
                c = X[F_COEF, f, k]
                if c > 0.0:
                    if 0 <= n_i < nx:
                        if C[C_LIQ, n_i, k] > 0.5:
                            diag += c
                        elif C[C_SOLID, n_i, k] < 0.5:
                            diag += c / X[F_THETA, f, k]
                    else:
                        if ti.static((left if s == 0 else right) == B_OPEN):
                            diag += 2.0 * c
                            eta = eta_l if s == 0 else eta_r
                            zk = par[P_Z0] + (k + 0.5) * dz
                            rhs -= 2.0 * c * par[P_G] * dt * ti.max(eta - zk, 0.0)  # known value to the right-hand side
                rhs += (2 * s - 1) * dz * X[F_G, f, k] * X[F_UT, f, k]
            for s in ti.static(range(2)):
                f = k + s
                n_k = k - 1 + 2 * s
                c = Z[F_COEF, i, f]
                if c > 0.0:
                    if 0 <= n_k < nz:
                        if C[C_LIQ, i, n_k] > 0.5:
                            diag += c
                        elif C[C_SOLID, i, n_k] < 0.5:
                            diag += c / Z[F_THETA, i, f]
                    elif s == 1:
                        if ti.static(top == B_OPEN):
                            diag += 2.0 * c
                rhs += (2 * s - 1) * dx * Z[F_G, i, f] * Z[F_UT, i, f]
            C[C_DIAG, i, k] = diag
            C[C_RHS, i, k] = -rhs
            mg[oD + i * nz + k] = diag
        else:
            C[C_DIAG, i, k] = 1.0
            C[C_RHS, i, k] = 0.0
            C[C_Q, i, k] = 0.0
            mg[oD + i * nz + k] = -1.0  # inactive
        mg[oB + i * nz + k] = 0.0
    # couplings between liquid cells only (the rest is in the diagonal or absent); level 0 is a
    # five-point operator: its diagonal couplings WM, WP stay the zeros the model set once
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx + 1, nz):
        c = 0.0
        if 0 < i < nx:
            if C[C_LIQ, i - 1, k] > 0.5 and C[C_LIQ, i, k] > 0.5:
                c = X[F_COEF, i, k]
        mg[oCX + i * nz + k] = c
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz + 1):
        c = 0.0
        if 0 < k < nz:
            if C[C_LIQ, i, k - 1] > 0.5 and C[C_LIQ, i, k] > 0.5:
                c = Z[F_COEF, i, k]
        mg[oCZ + i * (nz + 1) + k] = c


@ti.func
def _left_coupling(mg: ti.template(), lv: ti.template(), l: ti.template(), i, k, nz: ti.template()):
    """Sum of the couplings of cell (i, k) to column i - 1 (its three rows)."""
    f = lv[l, L_CX] + i * nz + k
    c = mg[f]
    if k + 1 < nz:
        c += mg[lv[l, L_WM] + i * nz + k + 1]
    if k > 0:
        c += mg[lv[l, L_WP] + i * nz + k - 1]
    return c


@ti.func
def _right_coupling(mg: ti.template(), lv: ti.template(), l: ti.template(), i, k, nz: ti.template()):
    """Sum of the couplings of cell (i, k) to column i + 1."""
    f = (i + 1) * nz + k
    c = mg[lv[l, L_CX] + f]
    if k > 0:
        c += mg[lv[l, L_WM] + f]
    if k + 1 < nz:
        c += mg[lv[l, L_WP] + f]
    return c


@ti.func
def _weights_cell(mg: ti.template(), lv: ti.template(), l: ti.template(), i, k, nz: ti.template()):
    """Interpolation weights of cell (i, k) of level l from level l + 1: PL (from coarse column
    i // 2), PR (from i // 2 + 1).  Even active cells: PL = 1.  Odd active cells: the black-box
    weights c_L / (a_PP - c_down - c_up), c_R / (...): the couplings to each neighbouring column
    over the cell's diagonal less its couplings within the column (its Dirichlet terms stay in it).
    A coarse nine-point operator has small positive off-diagonals, so a lumped coupling can come
    out negative (-0.054 of the diagonal measured in the porous dam break): it is taken as 0."""
    n = lv[l, L_NX]
    oD, oCZ = lv[l, L_D], lv[l, L_CZ]
    wl = 0.0
    wr = 0.0
    d = mg[oD + i * nz + k]
    if d > 0.0:
        if i % 2 == 0:
            wl = 1.0
        else:
            den = d - mg[oCZ + i * (nz + 1) + k] - mg[oCZ + i * (nz + 1) + k + 1]
            if den > 0.0:
                wl = ti.max(_left_coupling(mg, lv, l, i, k, nz), 0.0) / den
                if i + 1 < n:
                    wr = ti.max(_right_coupling(mg, lv, l, i, k, nz), 0.0) / den
    mg[lv[l, L_PL] + i * nz + k] = wl
    mg[lv[l, L_PR] + i * nz + k] = wr


@ti.func
def _entry(mg: ti.template(), fo: ti.template(), i, k, di: ti.template(), dk: ti.template(), nz: ti.template()):
    """Matrix entry A[(i, k), (i + di, k + dk)] of a level whose offsets fo = (D, CZ, WM, CX, WP)
    the caller read (it keeps both cells in range)."""
    a = 0.0
    if ti.static(di == 0 and dk == 0):
        a = mg[fo[0] + i * nz + k]
    elif ti.static(di == 0):
        a = -mg[fo[1] + i * (nz + 1) + k + (1 if dk > 0 else 0)]
    elif ti.static(di == 1):
        a = -mg[fo[2 + dk + 1] + (i + 1) * nz + k]          # WM, CX, WP for dk = -1, 0, 1
    else:  # the left column: the face i coupling of (i - 1, k + dk) to (i, k), i.e. row offset -dk
        a = -mg[fo[2 + 1 - dk] + i * nz + k + dk]           # WP, CX, WM for dk = -1, 0, 1
    return a


@ti.func
def _coarsen_cell(mg: ti.template(), lv: ti.template(), l: ti.template(), I, k, nz: ti.template()):
    """Galerkin coarse operator of level l + 1, A_c = P^T A P, at coarse cell (I, k) (a gather, no
    atomics): its diagonal, its coupling up and its three couplings to the next coarse column
    (the rest follow by symmetry).  Coarse column I interpolates to fine columns 2I - 1 (PR),
    2I (PL) and 2I + 1 (PL); column I + 1 to 2I + 1 (PR), 2I + 2 (PL) and 2I + 3, which no fine
    neighbour of coarse cell I reaches.  The weights of rows k - 1 ... k + 1 are loaded once."""
    nf = lv[l, L_NX]
    nc = lv[l + 1, L_NX]
    oPL, oPR = lv[l, L_PL], lv[l, L_PR]
    fo = ti.Vector([lv[l, L_D], lv[l, L_CZ], lv[l, L_WM], lv[l, L_CX], lv[l, L_WP]])
    # wa[c, r]: weight of fine cell (2I - 1 + c, k - 1 + r) for coarse column I; wb[c, r]: of fine
    # cell (2I + 1 + c, k - 1 + r) for coarse column I + 1 (c = 0, 1)
    wa = ti.Matrix.zero(float, 3, 3)
    wb = ti.Matrix.zero(float, 2, 3)
    for c, r in ti.static(ti.ndrange(3, 3)):
        i = 2 * I - 1 + c
        kk = k - 1 + r
        if 0 <= i < nf and 0 <= kk < nz:
            wa[c, r] = mg[(oPR if c == 0 else oPL) + i * nz + kk]
            if ti.static(c == 2):
                wb[0, r] = mg[oPR + i * nz + kk]
        if ti.static(c == 2):
            if i + 1 < nf and 0 <= kk < nz:
                wb[1, r] = mg[oPL + (i + 1) * nz + kk]
    # targets: (0, 0) diagonal, (0, +1) up, (+1, -1), (+1, 0), (+1, +1)
    s = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0])
    for cs in ti.static(range(3)):  # the fine cells (2I - 1 + cs, k) that coarse cell (I, k) covers
        i = 2 * I - 1 + cs
        p = wa[cs, 1]
        if p != 0.0:
            for di, dk in ti.static([(x, z) for x in (-1, 0, 1) for z in (-1, 0, 1)]):
                c2 = ti.static(cs + di)  # the neighbour's column, 2I - 1 + c2
                r2 = ti.static(1 + dk)
                # level 0 is five-point: its corner entries are zero
                if 0 <= i + di < nf and 0 <= k + dk < nz and (ti.static(di == 0 or dk == 0) or l > 0):
                    pa = p * _entry(mg, fo, i, k, di, dk, nz)
                    if ti.static(0 <= c2 <= 2):
                        if ti.static(dk == 0):
                            s[0] += pa * wa[c2, r2]
                        elif ti.static(dk == 1):
                            s[1] += pa * wa[c2, r2]
                    if ti.static(c2 >= 2):
                        s[2 + r2] += pa * wb[c2 - 2, r2]
    base = I * nz + k
    oD, oCX, oCZ, oWM, oWP = lv[l + 1, L_D], lv[l + 1, L_CX], lv[l + 1, L_CZ], lv[l + 1, L_WM], lv[l + 1, L_WP]
    mg[oD + base] = s[0] if s[0] > 0.0 else -1.0
    mg[oCZ + I * (nz + 1) + k + 1] = -s[1] if k + 1 < nz else 0.0
    last = I + 1 >= nc
    mg[oCX + base + nz] = 0.0 if last else -s[3]
    mg[oWM + base + nz] = 0.0 if (last or k == 0) else -s[2]
    mg[oWP + base + nz] = 0.0 if (last or k + 1 >= nz) else -s[4]
    if k == 0:
        mg[oCZ + I * (nz + 1)] = 0.0
    if I == 0:
        mg[oCX + k] = 0.0
        mg[oWM + k] = 0.0
        mg[oWP + k] = 0.0


@ti.kernel
def build_levels(mg: ND, lv: ND, nz: ti.i32, nlev: ti.i32):
    """Every coarse operator and the line factorisations (serial, run-time level loop: compiled
    once for all grids)."""
    ti.loop_config(serialize=True)
    for _ in range(1):
        for l in range(nlev - 1):
            nf = lv[l, L_NX]
            for i, k in ti.ndrange(nf, nz):
                _weights_cell(mg, lv, l, i, k, nz)
            for I, k in ti.ndrange(lv[l + 1, L_NX], nz):
                _coarsen_cell(mg, lv, l, I, k, nz)
        for l in range(nlev):
            for i in range(lv[l, L_NX]):
                _factor_line(mg, lv, l, i, nz)


@ti.func
def _build_level(mg: ti.template(), lv: ti.template(), l: ti.template(), nz, nlev: ti.template()):
    """Level l's interpolation weights and level l + 1's coarse operator (l < nlev - 1), then
    level l's line factorisations: parallel loops where called at a kernel's top level, serial
    inside a serialised loop."""
    if ti.static(l < nlev - 1):
        for i, k in ti.ndrange(lv[l, L_NX], nz):
            _weights_cell(mg, lv, l, i, k, nz)
        for I, k in ti.ndrange(lv[l + 1, L_NX], nz):
            _coarsen_cell(mg, lv, l, I, k, nz)
    for i in range(lv[l, L_NX]):
        _factor_line(mg, lv, l, i, nz)


@ti.kernel
def build_levels_parallel(mg: ND, lv: ND, nz: ti.i32, nlev: ti.template(), npar: ti.template()):
    """:func:`build_levels` with the levels unrolled: the first ``npar`` (large) levels as
    parallel loops, the rest in one thread (CPU; the V-cycle's split, :func:`vcycle_parallel`).
    Every cell is computed as in :func:`build_levels`, so the levels are the same bit for bit."""
    for l in ti.static(range(nlev)):
        if ti.static(l < npar):
            _build_level(mg, lv, l, nz, nlev)
        else:
            ti.loop_config(serialize=True)
            for _ in range(1):
                _build_level(mg, lv, l, nz, nlev)


@ti.kernel
def coarsen_gpu(mg: ND, lv: ND, l: ti.i32, nz: ti.template(), span: ti.template()):
    """:func:`build_levels`' coarse operator of level l + 1 for a GPU, one launch per level, every
    loop a parallel one over ``span`` (the finest column count: a constant range launches just
    its threads; Vulkan launches 65536 for a run-time range) with the level's own size a guard.
    One kernel for every level keeps the SPIR-V small: with the levels unrolled, the still tank's
    quick run on llvmpipe took 38 s against 22 s (no offline cache; 10 s with aggregation)."""
    for i, k in ti.ndrange(span, nz):
        if i < lv[l, L_NX]:
            _weights_cell(mg, lv, l, i, k, nz)
    for I, k in ti.ndrange((span + 1) // 2, nz):
        if I < lv[l + 1, L_NX]:
            _coarsen_cell(mg, lv, l, I, k, nz)


@ti.kernel
def factor_gpu(mg: ND, lv: ND, l: ti.i32, nz: ti.template(), span: ti.template()):
    """The line factorisations of level l for a GPU (see :func:`coarsen_gpu`)."""
    for i in range(span):
        if i < lv[l, L_NX]:
            _factor_line(mg, lv, l, i, nz)


@ti.func
def _factor_line(mg: ti.template(), lv: ti.template(), l: ti.template(), i, nz: ti.template()):
    """LU of column i's tridiagonal matrix on level l (it does not change during a solve):
    cp[k] = c_k / m_k and 1/m_k, m_k = b_k - a_k cp[k-1]."""
    oD, oCZ, oCP, oIM = lv[l, L_D], lv[l, L_CZ], lv[l, L_CP], lv[l, L_IM]
    prev_cp = 0.0
    for k in range(nz):
        d = mg[oD + i * nz + k]
        a = 0.0
        c = 0.0
        b = 1.0
        if d > 0.0:
            b = d
            a = -mg[oCZ + i * (nz + 1) + k]
            c = -mg[oCZ + i * (nz + 1) + k + 1]
        inv_m = 1.0 / (b - a * prev_cp)
        prev_cp = c * inv_m
        mg[oCP + i * nz + k] = prev_cp
        mg[oIM + i * nz + k] = inv_m


@ti.func
def _off_column(mg: ti.template(), lv: ti.template(), l: ti.template(), i, k, n, nz: ti.template()):
    """Sum over the neighbouring columns of coupling x neighbour's x for cell (i, k) of level l:
    the five-point operator's two on level 0, the nine-point's six above."""
    oX = lv[l, L_X]
    base = i * nz + k
    s = 0.0
    if i > 0:
        s += mg[lv[l, L_CX] + base] * mg[oX + base - nz]
    if i + 1 < n:
        s += mg[lv[l, L_CX] + base + nz] * mg[oX + base + nz]
    if l > 0:
        oWM, oWP = lv[l, L_WM], lv[l, L_WP]
        if i > 0:
            if k + 1 < nz:
                s += mg[oWM + base + 1] * mg[oX + base - nz + 1]
            if k > 0:
                s += mg[oWP + base - 1] * mg[oX + base - nz - 1]
        if i + 1 < n:
            if k > 0:
                s += mg[oWM + base + nz] * mg[oX + base + nz - 1]
            if k + 1 < nz:
                s += mg[oWP + base + nz] * mg[oX + base + nz + 1]
    return s


@ti.func
def _line_sweep(mg: ti.template(), lv: ti.template(), l: ti.template(), nz: ti.template(), parity: ti.template(),
                par: ti.template()):
    """z-line Gauss-Seidel on the columns of one parity: a tridiagonal solve per column with the
    factors of :func:`_factor_line`.  ``par``: a top-level parallel loop (l a compile-time
    level); else a nested serial loop."""
    n = lv[l, L_NX]
    oD, oCZ, oX, oB, oCP, oDP, oIM = (lv[l, L_D], lv[l, L_CZ], lv[l, L_X], lv[l, L_B],
                                      lv[l, L_CP], lv[l, L_DP], lv[l, L_IM])
    ncol = (n - parity + 1) // 2
    if ti.static(par):
        ti.loop_config(serialize=False)
    for j in range(ncol):
        i = 2 * j + parity
        dp = 0.0
        for k in range(nz):
            base = i * nz + k
            rhs = 0.0
            a = 0.0
            if mg[oD + base] > 0.0:
                rhs = mg[oB + base] + _off_column(mg, lv, l, i, k, n, nz)
                a = -mg[oCZ + i * (nz + 1) + k]
            dp = (rhs - a * dp) * mg[oIM + base]
            mg[oDP + base] = dp
        xk = dp
        mg[oX + i * nz + nz - 1] = xk
        for kk in range(1, nz):
            k = nz - 1 - kk
            xk = mg[oDP + i * nz + k] - mg[oCP + i * nz + k] * xk
            mg[oX + i * nz + k] = xk


@ti.func
def _residual(mg: ti.template(), lv: ti.template(), l: ti.template(), i, k, nz: ti.template()):
    n = lv[l, L_NX]
    oD, oCZ, oX, oB = lv[l, L_D], lv[l, L_CZ], lv[l, L_X], lv[l, L_B]
    r = 0.0
    d = mg[oD + i * nz + k]
    if d > 0.0:
        x = mg[oX + i * nz + k]
        r = mg[oB + i * nz + k] - d * x + _off_column(mg, lv, l, i, k, n, nz)
        if k > 0:
            r += mg[oCZ + i * (nz + 1) + k] * mg[oX + i * nz + k - 1]
        if k + 1 < nz:
            r += mg[oCZ + i * (nz + 1) + k + 1] * mg[oX + i * nz + k + 1]
    return r


@ti.func
def _restrict(mg: ti.template(), lv: ti.template(), l: ti.template(), nz: ti.template(), par: ti.template()):
    """Coarse right-hand side P^T r = the residual of the even column 2I (the pre-smoothing ended
    with the odd columns' line solves, which leave them no residual); coarse solution = 0."""
    nc = lv[l + 1, L_NX]
    cX, cB = lv[l + 1, L_X], lv[l + 1, L_B]
    if ti.static(par):
        ti.loop_config(serialize=False)
    for I, k in ti.ndrange(nc, nz):
        mg[cB + I * nz + k] = _residual(mg, lv, l, 2 * I, k, nz)
        mg[cX + I * nz + k] = 0.0


@ti.func
def _prolong(mg: ti.template(), lv: ti.template(), l: ti.template(), nz: ti.template(), par: ti.template()):
    """x += P e_c on the even columns only: the post-smoothing's first (odd) sweep overwrites the
    odd ones."""
    nc = lv[l + 1, L_NX]
    fD, fX, cX = lv[l, L_D], lv[l, L_X], lv[l + 1, L_X]
    if ti.static(par):
        ti.loop_config(serialize=False)
    for I, k in ti.ndrange(nc, nz):
        f = 2 * I * nz + k
        if mg[fD + f] > 0.0:
            mg[fX + f] += mg[cX + I * nz + k]


@ti.func
def _coarsest(mg: ti.template(), lv: ti.template(), lc: ti.template(), nz: ti.template()):
    for s in range(3):
        _line_sweep(mg, lv, lc, nz, 0, False)
        _line_sweep(mg, lv, lc, nz, 1, False)
        _line_sweep(mg, lv, lc, nz, 1, False)
        _line_sweep(mg, lv, lc, nz, 0, False)


@ti.kernel
def vcycle_serial(mg: ND, lv: ND, nz: ti.i32, nlev: ti.i32):
    """One symmetric V-cycle for A x = b on level 0 (x = 0 on entry), all in one thread.
    The levels are a run-time loop, so this kernel is compiled once for every grid."""
    ti.loop_config(serialize=True)
    for _ in range(1):
        _vcycle_nested(mg, lv, nz, nlev)


@ti.kernel
def vcycle_parallel(mg: ND, lv: ND, nz: ti.i32, nlev: ti.template(), npar: ti.template()):
    """The same V-cycle with the first ``npar`` (large) levels as parallel loops, the rest serial (CPU)."""
    _vcycle_unrolled(mg, lv, nz, nlev, npar)


@ti.kernel
def vcycle_gpu(mg: ND, lv: ti.template(), nz: ti.template(), nlev: ti.template()):
    """The V-cycle on a GPU: every level parallel, the coarsest included, with the
    :class:`LevelTable` as constants (every loop launches just its columns or cells)."""
    _vcycle_unrolled(mg, lv, nz, nlev, nlev)


@ti.func
def _vcycle_unrolled(mg: ti.template(), lv: ti.template(), nz: ti.template(), nlev: ti.template(),
                     npar: ti.template()):
    """V-cycle with the levels unrolled: the first ``npar`` levels parallel loops, the rest serial;
    ``npar = nlev`` (a GPU): every level parallel, the coarsest included."""
    for l in ti.static(range(nlev - 1)):
        if ti.static(l < npar):
            _line_sweep(mg, lv, l, nz, 0, True)
            _line_sweep(mg, lv, l, nz, 1, True)
            _restrict(mg, lv, l, nz, True)
        else:
            ti.loop_config(serialize=True)
            for _ in range(1):
                _line_sweep(mg, lv, l, nz, 0, False)
                _line_sweep(mg, lv, l, nz, 1, False)
                _restrict(mg, lv, l, nz, False)
    if ti.static(npar >= nlev):
        # GPU: the coarsest level's sweeps as parallel loops too (over its columns)
        for s in ti.static(range(3)):
            for parity in ti.static((0, 1, 1, 0)):
                _line_sweep(mg, lv, nlev - 1, nz, parity, True)
    else:
        ti.loop_config(serialize=True)
        for _ in range(1):
            _coarsest(mg, lv, nlev - 1, nz)
    for l in ti.static(range(nlev - 2, -1, -1)):
        if ti.static(l < npar):
            _prolong(mg, lv, l, nz, True)
            _line_sweep(mg, lv, l, nz, 1, True)
            _line_sweep(mg, lv, l, nz, 0, True)
        else:
            ti.loop_config(serialize=True)
            for _ in range(1):
                _prolong(mg, lv, l, nz, False)
                _line_sweep(mg, lv, l, nz, 1, False)
                _line_sweep(mg, lv, l, nz, 0, False)


@ti.func
def _apply_a(mg: ti.template(), lv: ti.template(), vec: ti.template(), vi: ti.template(), i, k, nz):
    """(A v)(i, k) on level 0 for a vector stored in vec[vi, i, k]."""
    n = lv[0, L_NX]
    oD, oCX, oCZ = lv[0, L_D], lv[0, L_CX], lv[0, L_CZ]
    r = 0.0
    d = mg[oD + i * nz + k]
    if d > 0.0:
        r = d * vec[vi, i, k]
        if i > 0:
            r -= mg[oCX + i * nz + k] * vec[vi, i - 1, k]
        if i + 1 < n:
            r -= mg[oCX + (i + 1) * nz + k] * vec[vi, i + 1, k]
        if k > 0:
            r -= mg[oCZ + i * (nz + 1) + k] * vec[vi, i, k - 1]
        if k + 1 < nz:
            r -= mg[oCZ + i * (nz + 1) + k + 1] * vec[vi, i, k + 1]
    return r


# PCG vectors: cg[0] = x, cg[1] = r, cg[2] = z, cg[3] = p, cg[4] = A p; sc = [rz, alpha, beta, rr, bb]
V_X, V_R, V_Z, V_P, V_AP = range(5)


@ti.kernel
def pcg_start(C: ND, mg: ND, lv: ND, cg: ND, sc: ND, serial: ti.template(), dims: ti.template()) -> float:
    """x = the warm start q, r = b - A x; returns |b|^2."""
    nx, nz = grid_dims(C, dims)
    bb = 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        cg[V_X, i, k] = C[C_Q, i, k] if C[C_LIQ, i, k] > 0.5 else 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        b = C[C_RHS, i, k]
        r = 0.0
        if C[C_LIQ, i, k] > 0.5:
            r = b - _apply_a(mg, lv, cg, V_X, i, k, nz)
        cg[V_R, i, k] = r
        bb += b * b
    return bb


@ti.kernel
def precondition_in(mg: ND, lv: ND, cg: ND, jacobi: ti.template(), serial: ti.template(),
                  dims: ti.template()):
    """Level-0 right-hand side of the V-cycle = r (Jacobi: z = r / diag directly)."""
    nx, nz = grid_dims(cg, dims)
    oD, oX, oB = lv[0, L_D], lv[0, L_X], lv[0, L_B]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        if ti.static(jacobi):
            d = mg[oD + i * nz + k]
            cg[V_Z, i, k] = cg[V_R, i, k] / d if d > 0.0 else 0.0
        else:
            mg[oB + i * nz + k] = cg[V_R, i, k]
            mg[oX + i * nz + k] = 0.0


@ti.kernel
def pcg_direction(mg: ND, lv: ND, cg: ND, sc: ND, first: ti.i32, jacobi: ti.template(), serial: ti.template(),
                  dims: ti.template()):
    """z from the V-cycle; rz = r.z; p = z + (rz / rz_old) p."""
    nx, nz = grid_dims(cg, dims)
    oX = lv[0, L_X]
    rz = 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        if ti.static(not jacobi):
            cg[V_Z, i, k] = mg[oX + i * nz + k]
        rz += cg[V_R, i, k] * cg[V_Z, i, k]
    beta = 0.0
    if first == 0 and sc[0] != 0.0:
        beta = rz / sc[0]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        cg[V_P, i, k] = cg[V_Z, i, k] + beta * cg[V_P, i, k]
    sc[0] = rz


@ti.kernel
def pcg_step(mg: ND, lv: ND, cg: ND, sc: ND, serial: ti.template(), dims: ti.template()) -> float:
    """alpha = rz / p.Ap; x += alpha p; r -= alpha A p; returns |r|^2."""
    nx, nz = grid_dims(cg, dims)
    pap = 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        ap = _apply_a(mg, lv, cg, V_P, i, k, nz)
        cg[V_AP, i, k] = ap
        pap += cg[V_P, i, k] * ap
    alpha = 0.0
    if pap > 0.0:
        alpha = sc[0] / pap
    rr = 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        cg[V_X, i, k] += alpha * cg[V_P, i, k]
        r = cg[V_R, i, k] - alpha * cg[V_AP, i, k]
        cg[V_R, i, k] = r
        rr += r * r
    return rr


@ti.kernel
def pcg_finish(C: ND, cg: ND, par: ND, dt: float, serial: ti.template(), dims: ti.template()):
    """q = x on liquid cells; p = rho q / dt there, 0 elsewhere."""
    nx, nz = grid_dims(C, dims)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        q = cg[V_X, i, k] if C[C_LIQ, i, k] > 0.5 else 0.0
        C[C_Q, i, k] = q
        C[C_P, i, k] = par[P_RHO] * q / dt


@ti.kernel
def set_guess(C: ND, cg: ND, par: ND, dt: float, serial: ti.template(), dims: ti.template()):
    """Warm start: q = p dt / rho from the last step's pressure (q scales with the step)."""
    nx, nz = grid_dims(C, dims)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        C[C_Q, i, k] = C[C_P, i, k] * dt / par[P_RHO]


@ti.func
def _vcycle_nested(mg: ti.template(), lv: ti.template(), nz: ti.template(), nlev: ti.template()):
    for l in range(nlev - 1):
        _line_sweep(mg, lv, l, nz, 0, False)
        _line_sweep(mg, lv, l, nz, 1, False)
        _restrict(mg, lv, l, nz, False)
    _coarsest(mg, lv, nlev - 1, nz)
    for ll in range(nlev - 1):
        l = nlev - 2 - ll
        _prolong(mg, lv, l, nz, False)
        _line_sweep(mg, lv, l, nz, 1, False)
        _line_sweep(mg, lv, l, nz, 0, False)


@ti.kernel
def pcg_solve_serial(C: ND, mg: ND, lv: ND, cg: ND, sc: ND, nlev: ti.i32, tol2: float, max_it: ti.i32,
                     jacobi: ti.template()) -> ti.i32:
    """The whole PCG solve in one launch, one thread (small grids, where launches cost more
    than the work).  Starts from cg[V_X] = the warm start; returns the iterations, stores
    |r|^2 in sc[3] and |b|^2 in sc[4]."""
    nx = C.shape[1]
    nz = C.shape[2]
    oD, oX, oB = lv[0, L_D], lv[0, L_X], lv[0, L_B]
    iters = 0
    ti.loop_config(serialize=True)
    for _ in range(1):
        bb = 0.0
        rr = 0.0
        for i, k in ti.ndrange(nx, nz):
            cg[V_X, i, k] = C[C_Q, i, k] if C[C_LIQ, i, k] > 0.5 else 0.0
        for i, k in ti.ndrange(nx, nz):
            b = C[C_RHS, i, k]
            r = 0.0
            if C[C_LIQ, i, k] > 0.5:
                r = b - _apply_a(mg, lv, cg, V_X, i, k, nz)
            cg[V_R, i, k] = r
            bb += b * b
            rr += r * r
        rz_old = 0.0
        if bb > 0.0:
            for it in range(max_it):
                # z = M^-1 r
                if ti.static(jacobi):
                    for i, k in ti.ndrange(nx, nz):
                        d = mg[oD + i * nz + k]
                        cg[V_Z, i, k] = cg[V_R, i, k] / d if d > 0.0 else 0.0
                else:
                    for i, k in ti.ndrange(nx, nz):
                        mg[oB + i * nz + k] = cg[V_R, i, k]
                        mg[oX + i * nz + k] = 0.0
                    _vcycle_nested(mg, lv, nz, nlev)
                    for i, k in ti.ndrange(nx, nz):
                        cg[V_Z, i, k] = mg[oX + i * nz + k]
                rz = 0.0
                for i, k in ti.ndrange(nx, nz):
                    rz += cg[V_R, i, k] * cg[V_Z, i, k]
                beta = 0.0
                if it > 0 and rz_old != 0.0:
                    beta = rz / rz_old
                rz_old = rz
                pap = 0.0
                for i, k in ti.ndrange(nx, nz):
                    cg[V_P, i, k] = cg[V_Z, i, k] + beta * cg[V_P, i, k]
                for i, k in ti.ndrange(nx, nz):
                    ap = _apply_a(mg, lv, cg, V_P, i, k, nz)
                    cg[V_AP, i, k] = ap
                    pap += cg[V_P, i, k] * ap
                alpha = 0.0
                if pap > 0.0:
                    alpha = rz / pap
                rr = 0.0
                for i, k in ti.ndrange(nx, nz):
                    cg[V_X, i, k] += alpha * cg[V_P, i, k]
                    r = cg[V_R, i, k] - alpha * cg[V_AP, i, k]
                    cg[V_R, i, k] = r
                    rr += r * r
                iters = it + 1
                if rr <= tol2 * bb or not (rr < 1e300):
                    break
        sc[3] = rr
        sc[4] = bb
    return iters
