"""VOF free surface: donor-acceptor advection with porosity (eq. 4), volume bookkeeping, time step.

gamma_v dF/dt + d(gamma_x u F)/dx + d(gamma_z w F)/dz = 0 with the donor-acceptor fluxes of
Hirt & Nichols (1981) as CADMAS-SURF writes them (cadmas.md section 4).  Through a face with
|C| = dt gamma_f |u| (a length), donor D (upwind), acceptor A, DM upwind of D:

    F_AD = F_D if D's interface is parallel to the flux (its normal across it), else F_A
    F_DM = max(F_DM, F_D)   (1 beyond a wall or in a solid cell; >= 0.1 for an isolated drop)
    CF   = max((F_DM - F_AD)|C| - (F_DM - F_D) gamma_v,D h_D, 0)
    dF   = min(F_AD |C| + CF, F_D gamma_v,D h_D)          (volume per unit face area)

Along an interface (the "parallel" case, e.g. the horizontal flux in a surface cell of a
wave) the donor value F_D is first-order upwind transport of the surface shape: a numerical
diffusion |u| dx/2 of eta that costs about 1 % of the wave height per wavelength at
dx = L/74.  With ``vof_parallel_flux = "van_leer"`` the face value there is the limited
second-order one, F_D + (1 - c)/2 phi(F_D - F_DM, F_A - F_D) with van Leer's limiter and
c = |C|/(gamma_v,D h_D) (Sweby 1984); where DM is a wall, a solid or outside, F_D is kept.
The limiter is first order at every extremum, i.e. at each crest and trough of a wave, once
per step.  ``vof_parallel_flux = "fromm"`` takes the central slope (F_A - F_DM)/2 unlimited,
the face value clamped to [0, 1] (docs/waves.md: the irregular sea's loss per step).

F^{n+1} = F + sum(+-dF A_f)/(gamma_v dx dz).  The interface orientation of a cell is the axis
of the larger component of grad F (central differences).  Fluxes through two faces at once,
and the surface cells' velocities (extended, not divergence-free: they are outside the
pressure solve), leave F > 1 or F < 0 in some cells.  With ``vof_redistribute`` (the default)
the over-fill goes to the emptier of the cell's two neighbours along its interface normal and
an under-fill is taken from the fuller, each capped by what that neighbour can take or give
(as CADMAS-SURF vf_fmod1, along the surface normal; cadmas.md section 4).  Choosing among all
four neighbours instead spread water sideways in the porous dam break: RMS against Lin (1998)
at 1.55 s on 5 mm cells 12.3 mm against 8.2 mm along the normal (and 8.2 mm with no
redistribution); the calibration wave is the same either way (2.977 m at 3L).  But along the
normal only, the thin tip of a 5 m bore on the revetment runs away (docs/flume.md: the bisection
and a candidate rule; the slow test is xfail-strict).  Then F < 1e-6
is cut to 0 and F > 1 - 1e-6 to 1 (vf_fcut01), and what is still outside [0, 1] is clipped;
every cut volume is added up and reported.  Measured on the calibration flume at the Courant-0.4 step
(14 periods): clipping alone added 2.0e-3 of the tank's water, with the redistribution the
volume error is 4e-10.
"""
import taichi as ti

from .layout import (grid_dims, C_F, C_FNEW, C_GV, C_ORIENT, C_P, C_RHS, C_SOLID, F_FLUX, F_G, F_U, P_DX,
                     P_DZ, P_NU, P_VOF_REDIST, P_VOF_TVD)

ND = ti.types.ndarray()
EPS = 1e-6
# stats slots
S_CUT_LOSS, S_CUT_GAIN, S_BOUNDARY_IN, S_VOLUME = range(4)


@ti.func
def _donor_acceptor(c_abs, fd, fa, fdm, gvh, parallel, tvd, fromm: ti.template()):
    """Volume through a face (per unit face area); see the module docstring."""
    result = 0.0
    if parallel and tvd:  # limited second-order face value along the interface (van Leer)
        up = fd - fdm
        down = fa - fd
        phi = 0.0
        if up * down > 0.0:
            phi = 2.0 * up * down / (up + down)
        face = fd + 0.5 * (1.0 - ti.min(c_abs / ti.max(gvh, 1e-30), 1.0)) * phi
        if ti.static(fromm):  # the central slope, unlimited (smooth crests keep their curvature), F in [0, 1]
            face = ti.math.clamp(fd + 0.25 * (1.0 - ti.min(c_abs / ti.max(gvh, 1e-30), 1.0)) * (up + down), 0.0, 1.0)
        result = ti.min(face * c_abs, fd * gvh)
    else:
        fad = fd if parallel else fa
        fdm2 = ti.max(fdm, fd)
        if fdm2 < EPS and fa < EPS:
            fdm2 = ti.max(fdm2, 0.1)
        cf = ti.max((fdm2 - fad) * c_abs - (fdm2 - fd) * gvh, 0.0)
        result = ti.min(fad * c_abs + cf, fd * gvh)
    return result


@ti.func
def _neighbour(i, k, q):
    """Cell next to (i, k) on side q: 0 -x, 1 +x, 2 -z, 3 +z (the redistribution's codes are q + 1)."""
    return i + (-1 if q == 0 else (1 if q == 1 else 0)), k + (-1 if q == 2 else (1 if q == 3 else 0))


@ti.kernel
def advect(C: ND, X: ND, Z: ND, par: ND, stats: ND, Pc: ND, dt: float, left: ti.template(), right: ti.template(),
           top: ti.template(), serial: ti.template(), dims: ti.template(), moving: ti.template(),
           fromm: ti.template()):
    """One VOF step.  ``moving``: the porosity changes over the step to gamma_v^{n+1} = Pc[0]
    (moving_porosity.py): gamma_v^{n+1} F^{n+1} = gamma_v^n F^n + net inflow, and C_GV becomes
    gamma_v^{n+1}; otherwise Pc is not read."""
    nx, nz = grid_dims(C, dims)
    dx = par[P_DX]
    dz = par[P_DZ]
    tvd = par[P_VOF_TVD] > 0.5
    # interface orientation: 1 = normal along z (horizontal interface), 0 = along x
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        f = C[C_F, i, k]
        fl = C[C_F, ti.max(i - 1, 0), k]
        fr = C[C_F, ti.min(i + 1, nx - 1), k]
        fd = C[C_F, i, ti.max(k - 1, 0)]
        fu = C[C_F, i, ti.min(k + 1, nz - 1)]
        if C[C_SOLID, ti.max(i - 1, 0), k] > 0.5:
            fl = f
        if C[C_SOLID, ti.min(i + 1, nx - 1), k] > 0.5:
            fr = f
        if C[C_SOLID, i, ti.max(k - 1, 0)] > 0.5:
            fd = f
        if C[C_SOLID, i, ti.min(k + 1, nz - 1)] > 0.5:
            fu = f
        gx = (fr - fl) / dx
        gz = (fu - fd) / dz
        C[C_ORIENT, i, k] = 1.0 if ti.abs(gz) >= ti.abs(gx) else 0.0
    # x-face fluxes (signed, toward +x, as a length)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx + 1, nz):
        u = X[F_U, i, k]
        flux = 0.0
        if X[F_G, i, k] > 0.0 and u != 0.0:
            c_abs = dt * X[F_G, i, k] * ti.abs(u)
            if 0 < i < nx:
                d = i - 1 if u > 0.0 else i
                a = i if u > 0.0 else i - 1
                dm = i - 2 if u > 0.0 else i + 1
                fd = C[C_F, d, k]
                fa = C[C_F, a, k]
                fdm = 1.0
                dm_ok = False
                if 0 <= dm < nx:
                    dm_ok = C[C_SOLID, dm, k] < 0.5
                    fdm = C[C_F, dm, k] if dm_ok else 1.0
                flux = _donor_acceptor(c_abs, fd, fa, fdm, C[C_GV, d, k] * dx, C[C_ORIENT, d, k] > 0.5,
                                      tvd and dm_ok, fromm)
            else:
                inner = 0 if i == 0 else nx - 1
                outward = (i == 0 and u < 0.0) or (i == nx and u > 0.0)
                # boundary: outflow carries the inner cell's water; inflow brings the same (zero gradient)
                flux = ti.min(C[C_F, inner, k] * c_abs, C[C_F, inner, k] * C[C_GV, inner, k] * dx) if outward \
                    else C[C_F, inner, k] * c_abs
            flux = flux if u > 0.0 else -flux
        X[F_FLUX, i, k] = flux
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz + 1):
        w = Z[F_U, i, k]
        flux = 0.0
        if Z[F_G, i, k] > 0.0 and w != 0.0:
            c_abs = dt * Z[F_G, i, k] * ti.abs(w)
            if 0 < k < nz:
                d = k - 1 if w > 0.0 else k
                a = k if w > 0.0 else k - 1
                dm = k - 2 if w > 0.0 else k + 1
                fd = C[C_F, i, d]
                fa = C[C_F, i, a]
                fdm = 1.0
                dm_ok = False
                if 0 <= dm < nz:
                    dm_ok = C[C_SOLID, i, dm] < 0.5
                    fdm = C[C_F, i, dm] if dm_ok else 1.0
                flux = _donor_acceptor(c_abs, fd, fa, fdm, C[C_GV, i, d] * dz, C[C_ORIENT, i, d] < 0.5,
                                      tvd and dm_ok, fromm)
            elif k == nz:
                if w > 0.0:  # out through the top
                    flux = ti.min(C[C_F, i, nz - 1] * c_abs, C[C_F, i, nz - 1] * C[C_GV, i, nz - 1] * dz)
            flux = flux if w > 0.0 else -flux
        Z[F_FLUX, i, k] = flux
    # update (unclipped F into C_FNEW)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        f = 0.0
        if C[C_SOLID, i, k] < 0.5:
            net = (X[F_FLUX, i, k] - X[F_FLUX, i + 1, k]) / dx + (Z[F_FLUX, i, k] - Z[F_FLUX, i, k + 1]) / dz
            if ti.static(moving):
                # d(gamma_v F)/dt + div(gamma u F) = 0; the later loops see the new porosity
                gn = Pc[0, i, k]
                f = (C[C_F, i, k] * C[C_GV, i, k] + net) / gn
                C[C_GV, i, k] = gn
            else:
                f = C[C_F, i, k] + net / C[C_GV, i, k]
        C[C_FNEW, i, k] = f
    redistribute = par[P_VOF_REDIST] > 0.5
    if redistribute:
        # over- and under-fill to a neighbour (CADMAS-SURF vf_fmod1): a cell with F > 1 sends the
        # excess to the emptier open neighbour along its interface normal, one with F < 0 takes the
        # deficit from the fuller, each capped by what that neighbour can give or take.  Sender
        # side: the amount (pore volume, m^2) in C_RHS and the neighbour (q + 1 of _neighbour; 0
        # none) in C_ORIENT, both free at this point; the receivers gather it below (no atomics,
        # deterministic).
        ti.loop_config(serialize=serial)
        for i, k in ti.ndrange(nx, nz):
            f = C[C_FNEW, i, k]
            amount = 0.0
            target = 0
            if C[C_SOLID, i, k] < 0.5 and (f > 1.0 or f < 0.0):
                best = 2.0 if f > 1.0 else -1.0
                along_z = C[C_ORIENT, i, k] > 0.5  # the interface normal's axis (computed above)
                for q in ti.static(range(4)):
                    ni, nk = _neighbour(i, k, q)
                    on_axis = (q >= 2) == along_z
                    if on_axis and 0 <= ni < nx and 0 <= nk < nz:
                        if C[C_SOLID, ni, nk] < 0.5:
                            fn = C[C_FNEW, ni, nk]
                            if (f > 1.0 and fn < best) or (f < 0.0 and fn > best):
                                best = fn
                                target = q + 1
                if target != 0:
                    ni, nk = _neighbour(i, k, target - 1)
                    room = C[C_GV, ni, nk] * dx * dz
                    if f > 1.0:
                        amount = ti.min((f - 1.0) * C[C_GV, i, k] * dx * dz, ti.max(1.0 - best, 0.0) * room)
                    else:
                        amount = -ti.min(-f * C[C_GV, i, k] * dx * dz, ti.max(best, 0.0) * room)
            C[C_RHS, i, k] = amount
            C[C_ORIENT, i, k] = 1.0 * target
    # gather, cut, count
    cut_loss = 0.0
    cut_gain = 0.0
    boundary = 0.0
    vol = 0.0
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        gv = C[C_GV, i, k]
        f = C[C_FNEW, i, k]
        if redistribute and C[C_SOLID, i, k] < 0.5:
            moved = -C[C_RHS, i, k] if C[C_ORIENT, i, k] > 0.5 else 0.0
            for q in ti.static(range(4)):
                ni, nk = _neighbour(i, k, q)
                back = (q ^ 1) + 1  # the code with which that neighbour points at (i, k)
                if 0 <= ni < nx and 0 <= nk < nz:
                    if ti.abs(C[C_ORIENT, ni, nk] - back) < 0.5:
                        moved += C[C_RHS, ni, nk]
            f += moved / (gv * dx * dz)
        g = ti.math.clamp(f, 0.0, 1.0)
        if g < EPS:
            g = 0.0
        if g > 1.0 - EPS:
            g = 1.0
        dv = (f - g) * gv * dx * dz  # > 0: volume removed by the cut
        if dv > 0.0:
            cut_loss += dv
        else:
            cut_gain -= dv
        C[C_F, i, k] = g
        vol += g * gv * dx * dz
    ti.loop_config(serialize=serial)
    for k in range(nz):
        boundary += (X[F_FLUX, 0, k] - X[F_FLUX, nx, k]) * dz
    ti.loop_config(serialize=serial)
    for i in range(nx):
        boundary += (Z[F_FLUX, i, 0] - Z[F_FLUX, i, nz]) * dx
    stats[S_CUT_LOSS] += cut_loss
    stats[S_CUT_GAIN] += cut_gain
    stats[S_BOUNDARY_IN] += boundary
    stats[S_VOLUME] = vol


@ti.kernel
def stable_dt(C: ND, X: ND, Z: ND, par: ND, out: ND, serial: ti.template(), parallel: ti.template(),
              dims: ti.template()):
    """out = [flux-Courant limit (s), viscous limit (s), largest speed (m/s), first bad cell or -1].
    ``parallel`` (a GPU): the first bad cell by an atomic min over all cells, not a serial scan."""
    nx, nz = grid_dims(C, dims)
    dx = par[P_DX]
    dz = par[P_DZ]
    rate = 0.0
    vmax = 0.0
    # column maxima first: one atomic per column instead of per face (contention)
    ti.loop_config(serialize=serial)
    for i in range(nx + 1):
        r_col = 0.0
        v_col = 0.0
        il = ti.max(i - 1, 0)
        ir = ti.min(i, nx - 1)
        for k in range(nz):
            if C[C_F, il, k] > 0.0 or C[C_F, ir, k] > 0.0:
                u = X[F_U, i, k]
                pore = ti.min(C[C_GV, il, k], C[C_GV, ir, k]) * dx * dz
                r_col = ti.max(r_col, dz * X[F_G, i, k] * ti.abs(u) / ti.max(pore, 1e-30))
                v_col = ti.max(v_col, ti.abs(u))
        ti.atomic_max(rate, r_col)
        ti.atomic_max(vmax, v_col)
    ti.loop_config(serialize=serial)
    for i in range(nx):
        r_col = 0.0
        v_col = 0.0
        for k in range(nz + 1):
            kl = ti.max(k - 1, 0)
            kr = ti.min(k, nz - 1)
            if C[C_F, i, kl] > 0.0 or C[C_F, i, kr] > 0.0:
                w = Z[F_U, i, k]
                pore = ti.min(C[C_GV, i, kl], C[C_GV, i, kr]) * dx * dz
                r_col = ti.max(r_col, dx * Z[F_G, i, k] * ti.abs(w) / ti.max(pore, 1e-30))
                v_col = ti.max(v_col, ti.abs(w))
        ti.atomic_max(rate, r_col)
        ti.atomic_max(vmax, v_col)
    bad = -1
    if ti.static(parallel):
        # the lowest index of a bad cell = the serial scan's first; the atomic unconditional, at
        # the loop body's top level (benchmarks/vulkan_repro.py)
        first = 2147483647
        for i, k in ti.ndrange(nx, nz):
            v = C[C_F, i, k] + C[C_P, i, k] + X[F_U, i, k] + Z[F_U, i, k]
            ti.atomic_min(first, 2147483647 if ti.abs(v) < 1e30 else i * nz + k)
        if first < 2147483647:
            bad = first
    else:
        ti.loop_config(serialize=True)
        for i, k in ti.ndrange(nx, nz):
            v = C[C_F, i, k] + C[C_P, i, k] + X[F_U, i, k] + Z[F_U, i, k]
            if not (ti.abs(v) < 1e30) and bad < 0:
                bad = i * nz + k
    out[0] = 1.0 / rate if rate > 0.0 else 1e30
    nu = par[P_NU]
    out[1] = 0.5 / (nu * (1.0 / (dx * dx) + 1.0 / (dz * dz))) if nu > 0.0 else 1e30
    out[2] = vmax
    out[3] = bad
