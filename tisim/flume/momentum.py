"""Momentum: predictor (advection, diffusion, resistance, gravity, damping), velocity
correction with the pressure, and extension of the velocities to dry faces.

The paper's eqs. (2)-(3) at a u-face (cadmas.md sections 1-2):

    lambda_v du/dt + d(lambda_x u u)/dx + d(lambda_z w u)/dz = -(gamma_v/rho) dp/dx - R + visc

are advanced explicitly except for the resistance R = r1 u + r2 |V| u and the damping term
gamma_v D u, which are implicit (linearised in |V|):

    u~ = (lambda_v u^n + dt [ -ADV + VISC (- gamma_v g for w) ]) / (lambda_v + dt (r1 + r2 |V^n| + gamma_v D))
    u^{n+1} = u~ - beta (dq/dx),   beta = gamma_v / (lambda_v + dt (r1 + r2 |V^n| + gamma_v D)),  q = p dt/rho

so the pressure and the other forces share one denominator (a porous column at rest stays
exactly hydrostatic).  dt here is the velocities' step, (dt_{n-1} + dt_n) / 2 (the leapfrog in
time: FlumeModel.momentum_step); the VOF advances over dt_n.  Advection: CADMAS's donor blend, alpha x first-order upwind +
(1 - alpha) x central (cadmas.md section 2a), fluxes lambda_x u at cell centres and
lambda_z w at cell corners, advanced by forward Euler (CADMAS) or, with ``momentum_time =
"adams_bashforth"``, by the variable-step Adams-Bashforth extrapolation of the last two steps'
advection (``_extrapolated``; docs/flume.md).  Viscosity: nu + nu_t with the Laplacian (nu_t of the face the
mean of its cells'), nu_t from the Smagorinsky model when asked, (C_s sqrt(dx dz))^2 |S| with
|S| = sqrt(2 S_ij S_ij) at cell centres, in liquid cells only.
"""
import taichi as ti

from .pressure import column_level

from .layout import (grid_dims, BC_U_LEFT, BC_W_LEFT, B_INFLOW, B_OPEN, B_SOMMERFELD, B_WALL, B_WAVE, C_DAMP, C_F, C_LIQ, C_NUT, C_Q, C_SOLID, F_B, F_G, F_GVF, F_KNOWN, F_L,
                     F_LVF, F_R1, F_R2, F_THETA, F_U, F_UT, F_ADV, NO_HISTORY, P_ALPHA, P_DX, P_DZ, P_G, P_INFLOW_TOP, P_INFLOW_U,
                     P_NU, P_NUT_CS, P_SOMMERFELD_C, P_Z0)

ND = ti.types.ndarray()


@ti.func
def _blend(a, flux, lo, hi):
    """CADMAS donor flux of a quantity (lo, hi) carried by ``flux``: a upwind + (1 - a) central."""
    return a * (ti.max(flux, 0.0) * lo + ti.min(flux, 0.0) * hi) + (1.0 - a) * flux * 0.5 * (lo + hi)


@ti.func
def _extrapolated(A: ti.template(), i, k, adv, ab):
    """The advection the step uses: with ``momentum_time = "adams_bashforth"`` the second-order
    Adams-Bashforth (1 + ab) A^n - ab A^(n-1), ab = r/2 with r = dt_n / dt_(n-1) (variable step);
    forward Euler, A^n, where ab = 0 (the default, CADMAS's) or the face has no A^(n-1) (dry last
    step).  A^n is kept for the next step."""
    prev = A[F_ADV, i, k]
    out = adv
    if prev < 0.5 * NO_HISTORY:
        out = (1.0 + ab) * adv - ab * prev
    A[F_ADV, i, k] = adv
    return out


@ti.func
def _u_at(X: ti.template(), i, k, nz, sgn_bottom, top_kind: ti.template()):
    """u at x-face (i, k) with ghost rows k = -1 (bottom wall) and k = nz (top)."""
    val = 0.0
    if k < 0:
        val = sgn_bottom * X[F_U, i, 0]
    elif k >= nz:
        if ti.static(top_kind == B_OPEN):
            val = X[F_U, i, nz - 1]
        else:
            val = sgn_bottom * X[F_U, i, nz - 1]
    else:
        val = X[F_U, i, k]
    return val


@ti.func
def _w_at(Z: ti.template(), i, k, nx, sgn_left, sgn_right):
    """w at z-face (i, k) with ghost columns i = -1 and i = nx (sign +1 slip / open, -1 no-slip)."""
    val = 0.0
    if i < 0:
        val = sgn_left * Z[F_U, 0, k]
    elif i >= nx:
        val = sgn_right * Z[F_U, nx - 1, k]
    else:
        val = Z[F_U, i, k]
    return val


@ti.kernel
def predictor(C: ND, X: ND, Z: ND, par: ND, bc: ND, S: ND, dt: float, ab: float, no_slip: ti.i32, left: ti.template(),
              right: ti.template(), top: ti.template(), smagorinsky: ti.template(), advective: ti.template(),
              source: ti.template(), serial: ti.template(), dims: ti.template()):
    """u~, w~ and the pressure coefficient beta on every face that holds or touches water.

    ``source``: S [2, nx + 1, nz + 1] holds an explicit force on the water of each x-face
    (S[0, i, k]) and z-face (S[1, i, k]) per unit volume over rho [m/s^2], added where the face
    has its momentum equation: lambda u~ = lambda u + dt (... + S) - dt R u~ (the stones' drag
    of the concurrent coupler's one exchange term; FlumeModel.set_face_forces).

    ``advective`` (bits: 1 u-faces, 2 w-faces; flume.surface_momentum): on a face beside a cell
    that is not liquid (the free surface), the flux form less u times the discrete divergence of
    the face's control volume, i.e. the advective form u.grad u.  That volume's divergence is the
    mean of its two cells' (exactly, for lambda = 1), zero in a liquid cell after the solve but
    not in a surface cell, whose far faces hold extended velocities; the flux form's hidden
    -u div(u) is then a source that drove the top cells of steep crests forward until the flow
    ran away (docs/waves.md).  Interior faces (both cells liquid) keep the flux form, which the
    porous law needs (lambda_x u is not solenoidal where C_M != 1)."""
    nx, nz = grid_dims(C, dims)
    dx = par[P_DX]
    dz = par[P_DZ]
    a = par[P_ALPHA]
    nu0 = par[P_NU]
    g = par[P_G]
    sgn = 1.0 - 2.0 * no_slip
    sl = sgn if ti.static(left == B_WALL) else 1.0
    sr = sgn if ti.static(right == B_WALL) else 1.0
    if ti.static(smagorinsky):
        cs2 = (par[P_NUT_CS] ** 2) * dx * dz
        ti.loop_config(serialize=serial)
        for i, k in ti.ndrange(nx, nz):
            nut = 0.0
            if C[C_F, i, k] >= 0.5 and C[C_SOLID, i, k] < 0.5:
                sxx = (X[F_U, i + 1, k] - X[F_U, i, k]) / dx
                szz = (Z[F_U, i, k + 1] - Z[F_U, i, k]) / dz
                kd = ti.max(k - 1, 0)
                ku = ti.min(k + 1, nz - 1)
                il = ti.max(i - 1, 0)
                ir = ti.min(i + 1, nx - 1)
                dudz = 0.5 * (X[F_U, i, ku] + X[F_U, i + 1, ku] - X[F_U, i, kd] - X[F_U, i + 1, kd]) / ((ku - kd) * dz)
                dwdx = 0.5 * (Z[F_U, ir, k] + Z[F_U, ir, k + 1] - Z[F_U, il, k] - Z[F_U, il, k + 1]) / ((ir - il) * dx)
                sxz = 0.5 * (dudz + dwdx)
                nut = cs2 * ti.sqrt(2.0 * (sxx * sxx + szz * szz + 2.0 * sxz * sxz))
            C[C_NUT, i, k] = nut
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((1, nx), nz):  # interior x-faces
        # momentum on faces touching a liquid cell (F >= 1/2); elsewhere the velocity is kept
        # (spray, thin films: ballistic) or extended from wet faces (cadmas.md section 2, step 9)
        wet = X[F_G, i, k] > 0.0 and (C[C_F, i - 1, k] >= 0.5 or C[C_F, i, k] >= 0.5)
        if wet:
            u = X[F_U, i, k]
            # d(lambda_x u u)/dx from cell-centre fluxes
            ul, uc, ur = X[F_U, i - 1, k], u, X[F_U, i + 1, k]
            xl = 0.5 * (X[F_L, i - 1, k] * ul + X[F_L, i, k] * uc)  # lambda_x u at the centres
            xr = 0.5 * (X[F_L, i, k] * uc + X[F_L, i + 1, k] * ur)
            adv = (_blend(a, xr, uc, ur) - _blend(a, xl, ul, uc)) / dx
            # d(lambda_z w u)/dz from corner fluxes
            ud = _u_at(X, i, k - 1, nz, sgn, top)
            uu = _u_at(X, i, k + 1, nz, sgn, top)
            vb = 0.5 * (Z[F_L, i - 1, k] * Z[F_U, i - 1, k] + Z[F_L, i, k] * Z[F_U, i, k])
            vt = 0.5 * (Z[F_L, i - 1, k + 1] * Z[F_U, i - 1, k + 1] + Z[F_L, i, k + 1] * Z[F_U, i, k + 1])
            adv += (_blend(a, vt, uc, uu) - _blend(a, vb, ud, uc)) / dz
            if ti.static(advective & 1):
                if C[C_F, i - 1, k] < 0.5 or C[C_F, i, k] < 0.5:
                    adv -= uc * ((xr - xl) / dx + (vt - vb) / dz)
            nu = nu0
            if ti.static(smagorinsky):
                nu += 0.5 * (C[C_NUT, i - 1, k] + C[C_NUT, i, k])
            visc = nu * ((ur - 2.0 * uc + ul) / (dx * dx) + (uu - 2.0 * uc + ud) / (dz * dz))
            wbar = 0.25 * (Z[F_U, i - 1, k] + Z[F_U, i, k] + Z[F_U, i - 1, k + 1] + Z[F_U, i, k + 1])
            speed = ti.sqrt(u * u + wbar * wbar)
            lv = X[F_LVF, i, k]
            gv = X[F_GVF, i, k]
            damp = 0.5 * (C[C_DAMP, i - 1, k] + C[C_DAMP, i, k])
            den = lv + dt * (X[F_R1, i, k] + X[F_R2, i, k] * speed + gv * damp)
            rhs = visc - _extrapolated(X, i, k, adv, ab)
            if ti.static(source):
                rhs += S[0, i, k]
            X[F_UT, i, k] = (lv * u + dt * rhs) / den
            X[F_B, i, k] = gv / den
        else:
            X[F_UT, i, k] = X[F_U, i, k]
            X[F_B, i, k] = X[F_GVF, i, k] / X[F_LVF, i, k]
            X[F_ADV, i, k] = NO_HISTORY
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, (1, nz)):  # interior z-faces
        wet = Z[F_G, i, k] > 0.0 and (C[C_F, i, k - 1] >= 0.5 or C[C_F, i, k] >= 0.5)
        if wet:
            w = Z[F_U, i, k]
            wd, wc, wu = Z[F_U, i, k - 1], w, Z[F_U, i, k + 1]
            zd = 0.5 * (Z[F_L, i, k - 1] * wd + Z[F_L, i, k] * wc)  # lambda_z w at the centres
            zu = 0.5 * (Z[F_L, i, k] * wc + Z[F_L, i, k + 1] * wu)
            adv = (_blend(a, zu, wc, wu) - _blend(a, zd, wd, wc)) / dz
            wl = _w_at(Z, i - 1, k, nx, sl, sr)
            if ti.static(left == B_WAVE):
                if i == 0:
                    wl = bc[BC_W_LEFT, k]  # the wave's w beside the wave-making boundary
            wr = _w_at(Z, i + 1, k, nx, sl, sr)
            ul_ = 0.5 * (X[F_L, i, k - 1] * X[F_U, i, k - 1] + X[F_L, i, k] * X[F_U, i, k])
            ur_ = 0.5 * (X[F_L, i + 1, k - 1] * X[F_U, i + 1, k - 1] + X[F_L, i + 1, k] * X[F_U, i + 1, k])
            adv += (_blend(a, ur_, wc, wr) - _blend(a, ul_, wl, wc)) / dx
            if ti.static(advective & 2):
                if C[C_F, i, k - 1] < 0.5 or C[C_F, i, k] < 0.5:
                    adv -= wc * ((zu - zd) / dz + (ur_ - ul_) / dx)
            nu = nu0
            if ti.static(smagorinsky):
                nu += 0.5 * (C[C_NUT, i, k - 1] + C[C_NUT, i, k])
            visc = nu * ((wr - 2.0 * wc + wl) / (dx * dx) + (wu - 2.0 * wc + wd) / (dz * dz))
            ubar = 0.25 * (X[F_U, i, k - 1] + X[F_U, i + 1, k - 1] + X[F_U, i, k] + X[F_U, i + 1, k])
            speed = ti.sqrt(w * w + ubar * ubar)
            lv = Z[F_LVF, i, k]
            gv = Z[F_GVF, i, k]
            damp = 0.5 * (C[C_DAMP, i, k - 1] + C[C_DAMP, i, k])
            den = lv + dt * (Z[F_R1, i, k] + Z[F_R2, i, k] * speed + gv * damp)
            rhs = visc - _extrapolated(Z, i, k, adv, ab) - gv * g
            if ti.static(source):
                rhs += S[1, i, k]
            Z[F_UT, i, k] = (lv * w + dt * rhs) / den
            Z[F_B, i, k] = gv / den
        else:
            w_spray = Z[F_U, i, k]
            if C[C_F, i, k - 1] > 0.0 or C[C_F, i, k] > 0.0:
                w_spray -= dt * g  # water not in contact with the liquid falls freely
            Z[F_UT, i, k] = w_spray
            Z[F_B, i, k] = Z[F_GVF, i, k] / Z[F_LVF, i, k]
            Z[F_ADV, i, k] = NO_HISTORY
    # boundary faces: walls closed; inflow prescribed; open: zero-gradient predictor
    ti.loop_config(serialize=serial)
    for k in range(nz):
        zc = par[P_Z0] + (k + 0.5) * dz
        for side in ti.static(range(2)):
            ib = 0 if side == 0 else nx
            ii = 1 if side == 0 else nx - 1
            X[F_B, ib, k] = X[F_GVF, ib, k] / X[F_LVF, ib, k]
            if ti.static((left if side == 0 else right) == B_WALL):
                X[F_UT, ib, k] = 0.0
            elif ti.static((left if side == 0 else right) == B_INFLOW):
                X[F_UT, ib, k] = par[P_INFLOW_U] if zc < par[P_INFLOW_TOP] and X[F_G, ib, k] > 0.0 else 0.0
            elif ti.static((left if side == 0 else right) == B_WAVE):
                X[F_UT, ib, k] = bc[BC_U_LEFT, k]
            elif ti.static((left if side == 0 else right) == B_SOMMERFELD):
                # df/dt + C df/dx = 0, upwind with the previous step (cadmas.md section 7)
                alpha = ti.min(par[P_SOMMERFELD_C] * dt / dx, 1.0)
                ub = 0.0
                if C[C_F, ii, k] > 0.0:
                    ub = (1.0 - alpha) * X[F_U, ib, k] + alpha * X[F_U, ii, k]
                X[F_UT, ib, k] = ub
            else:
                X[F_UT, ib, k] = X[F_UT, ii, k]
    ti.loop_config(serialize=serial)
    for i in range(nx):
        Z[F_UT, i, 0] = 0.0
        Z[F_B, i, 0] = Z[F_GVF, i, 0] / Z[F_LVF, i, 0]
        Z[F_B, i, nz] = Z[F_GVF, i, nz] / Z[F_LVF, i, nz]
        if ti.static(top == B_OPEN):
            Z[F_UT, i, nz] = Z[F_UT, i, nz - 1]
        else:
            Z[F_UT, i, nz] = 0.0


@ti.func
def _correct_face(A: ti.template(), C: ti.template(), i, k, il, kl, ir, kr, h):
    """u = u~ - beta dq/dn on a face between cells L = (il, kl) and R = (ir, kr)."""
    liq_l = C[C_LIQ, il, kl] > 0.5
    liq_r = C[C_LIQ, ir, kr] > 0.5
    ut = A[F_UT, i, k]
    b = A[F_B, i, k]
    u = ut
    known = 1.0
    if A[F_G, i, k] <= 0.0:
        u = 0.0
    elif liq_l and liq_r:
        u = ut - b * (C[C_Q, ir, kr] - C[C_Q, il, kl]) / h
    elif liq_l:
        u = ut + b * C[C_Q, il, kl] / (A[F_THETA, i, k] * h)  # ghost: q = 0 at the surface
    elif liq_r:
        u = ut - b * C[C_Q, ir, kr] / (A[F_THETA, i, k] * h)
    else:
        known = 0.0  # no liquid on either side: extended from wet neighbours below
    A[F_U, i, k] = u
    A[F_KNOWN, i, k] = known


@ti.kernel
def correct(C: ND, X: ND, Z: ND, par: ND, dt: float, left: ti.template(), right: ti.template(),
            top: ti.template(), serial: ti.template(), dims: ti.template()):
    """Velocities from the pressure potential q (ghost-fluid gradient at the free surface)."""
    nx, nz = grid_dims(C, dims)
    dx = par[P_DX]
    dz = par[P_DZ]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((1, nx), nz):
        _correct_face(X, C, i, k, i - 1, k, i, k, dx)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, (1, nz)):
        _correct_face(Z, C, i, k, i, k - 1, i, k, dz)
    ti.loop_config(serialize=serial)
    for k in range(nz):
        for side in ti.static(range(2)):
            ib = 0 if side == 0 else nx
            ic = 0 if side == 0 else nx - 1
            X[F_KNOWN, ib, k] = 1.0
            if ti.static((left if side == 0 else right) == B_OPEN):
                u = X[F_UT, ib, k]
                if C[C_LIQ, ic, k] > 0.5:  # hydrostatic p on the boundary face, half a cell away
                    sgn = -1.0 if side == 0 else 1.0
                    zk = par[P_Z0] + (k + 0.5) * dz
                    qb = par[P_G] * dt * ti.max(column_level(C, par, ic, nz) - zk, 0.0)
                    u = X[F_UT, ib, k] + sgn * X[F_B, ib, k] * (C[C_Q, ic, k] - qb) / (0.5 * dx)
                X[F_U, ib, k] = u
            else:
                X[F_U, ib, k] = X[F_UT, ib, k]
    ti.loop_config(serialize=serial)
    for i in range(nx):
        Z[F_U, i, 0] = 0.0
        Z[F_KNOWN, i, 0] = 1.0
        Z[F_KNOWN, i, nz] = 1.0
        if ti.static(top == B_OPEN):
            w = Z[F_UT, i, nz]
            if C[C_LIQ, i, nz - 1] > 0.5:
                w = Z[F_UT, i, nz] + Z[F_B, i, nz] * C[C_Q, i, nz - 1] / (0.5 * dz)
            Z[F_U, i, nz] = w
        else:
            Z[F_U, i, nz] = 0.0


@ti.func
def _extend(A: ti.template(), ni, nk, parallel: ti.template()):
    """Dry faces take the mean of their known neighbours (two sweeps, deterministic).

    The result does not depend on the order within a sweep: sweep s reads only faces known
    before it (KNOWN = 1, or 2 from sweep 0), writes only faces unknown before it and marks them
    2 + s, which the same sweep does not read.  So a GPU (``parallel``) runs each sweep as a
    parallel loop and gets the serial sweep's values bit for bit; the CPU keeps the serial loop."""
    for sweep in ti.static(range(2)):
        if ti.static(not parallel):
            ti.loop_config(serialize=True)
        for i, k in ti.ndrange(ni, nk):
            if A[F_KNOWN, i, k] < 0.5 and A[F_G, i, k] > 0.0:
                s = 0.0
                n = 0.0
                for d in ti.static([(-1, 0), (1, 0), (0, -1), (0, 1)]):
                    ii = i + d[0]
                    kk = k + d[1]
                    if 0 <= ii < ni and 0 <= kk < nk:
                        if A[F_KNOWN, ii, kk] > 0.5 and A[F_KNOWN, ii, kk] < 1.5 + sweep:
                            s += A[F_U, ii, kk]
                            n += 1.0
                if n > 0.0:
                    A[F_U, i, k] = s / n
                    A[F_KNOWN, i, k] = 2.0 + sweep
                else:
                    A[F_U, i, k] = 0.0


@ti.kernel
def extend(X: ND, Z: ND, parallel: ti.template(), dims: ti.template()):
    if ti.static(dims == 0):
        _extend(X, X.shape[1], X.shape[2], parallel)
        _extend(Z, Z.shape[1], Z.shape[2], parallel)
    else:  # constant ranges (see layout.grid_dims)
        _extend(X, dims[0] + 1, dims[1], parallel)
        _extend(Z, dims[0], dims[1] + 1, parallel)
