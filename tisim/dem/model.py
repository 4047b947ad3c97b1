"""StoneModel: the 2D DEM of stones (discs in the x-z plane, per metre width).

Integration (eqs. 5-7 with the added mass on the left):

    v^{n+1/2} = v^{n-1/2} + dt F(x^n, v^n, t^n) / (m + m')
    x^{n+1}   = x^n + dt v^{n+1/2}                       (leapfrog, symplectic; same for omega, theta)

The velocity-dependent forces (dashpots, drag) use v^n = v^{n-1/2} + (dt/2) a^{n-1}, the half-step
velocity extrapolated with the last acceleration; with the plain half-step velocity the
restitution of a 16-step contact comes out 17 % low at e = 0.1, with the extrapolation within 1 %.
The velocity reported (``state()["vel"]``) is this full-step estimate.

One time step is one Taichi kernel with one parallel loop over stones: each stone sums the
forces of its own neighbour list (a full list: each pair is in both stones' lists with the
same history, so no atomics and a deterministic result), reading buffer ``cur`` of the state
and writing buffer ``1 - cur``.  The neighbour list (Verlet list with a skin, from the spatial
hash) is rebuilt when a stone has moved more than half the skin since the last build;
tangential and rolling history is carried over to the new list.

Data layout (Taichi ndarrays, so every kernel is compiled once per process, not per model):

    st     f [2][n, 9]      per buffer: x, z, u, w, theta, omega, then the half kicks dt/2 a of
                            u, w, omega from the last step (m, m/s, rad, rad/s)
    prop   f [n, 4]         radius, mass, moment of inertia, fixed flag (m, kg/m, kg m)
    aux    f [n, 9]         position at the last rebuild (2), held flow sample: u (2), Du/Dt (2), level,
                            the drag impulse received since the start (2; N s/m: the concurrent
                            coupler's one exchange term, tisim/coupling/exchange.py)
    nb     i [2, n, M + 1]  per list slot: count, then the neighbour indices
    hist   f [2, n, M, 3]   per neighbour: tangential displacement xi, rolling-spring torque, the
                            contact's normal force of the last step (contact.contact_force)
    wn     i [2, n, W + 1]  per list slot: count, then wall segment indices
    whist  f [2, n, W, 3]   per wall contact: the same history
    walls  f [nw, 6]        x0, z0, x1, z1, skip start vertex, active
    par    f [NPAR]         contact law, body forces, flow, hash grid, domain, skin (slots below)
    cells, items            the spatial hash (spatial_hash.py)
"""
import math
import os

import numpy as np
import taichi as ti

from .. import runtime
from ..errors import InputError
from . import contact as law
from .clumps import diagnostic_shares
from .contact import clump_critical_dt, contact_force, critical_dt as _critical_dt, law_constants
from .forcing import FLOW_NONE, AnalyticFlow, sample_flow, submerged_fraction
from .spatial_hash import (H_CELL, H_NCX, H_NCZ, H_X0, H_Z0, _cap, cell_coords, grid_geometry, hash_build, launch_cap,
                           span)
from .walls import closest_point, segments_from_polylines

MAX_WALLS_PER_STONE = 6
# stones: below this the CPU runs the step on one thread, in multi-step launches.  On this
# project's 2-core VM one thread beats two at every N measured with the half list (2026-12-15,
# packed pile: 20k 7.3-8.5e6 against 4.7-4.9e6 particle-steps/s; 80k 5.5-5.9e6 against
# 5.5-11.9e6, noisy): each parallel loop costs ~100 us of dispatch and the two loops of a step
# share memory traffic.  With more threads (not measured here) the old threshold stays.
SERIAL_BELOW_2_THREADS = 50000
SERIAL_BELOW_MORE_THREADS = 8000

# parameter slots: contact law 0-8 (contact.P_*), body forces 9-16, flow 17-22 (forcing.F_*),
# hash grid 23-27 (spatial_hash.H_*), domain 28-31, skin 32
B_G, B_RHO, B_CM, B_CD, B_CA, B_CI, B_SWL, B_RHOS = range(9, 17)
P_XMIN, P_XMAX, P_ZMIN, P_ZMAX, P_SKIN = 28, 29, 30, 31, 32
NPAR = 33
BUOY = {"none": 0, "swl": 1, "submerged_fraction": 2}
# slots of the diagnostics output
(D_KE, D_KE_ROT, D_PE, D_ELASTIC, D_MAX_OVERLAP, D_OV_I, D_OV_J, D_MAX_SPEED, D_SPEED_I,
 D_NAN_I, D_OUT_I, D_CONTACTS, D_WALL_CONTACTS, D_MOMENTUM_X, D_MOMENTUM_Z) = range(15)
N_DIAG = 15

ND = ti.types.ndarray()
# element types are taken from the arrays passed (float64 or float32 by tisim.init)
V3 = V4 = V6 = V8 = V9 = F1 = ti.types.ndarray(ndim=1)
I1 = ti.types.ndarray(dtype=ti.i32, ndim=1)


class StoneError(RuntimeError):
    """A stone-model problem found while running (NaN, overlap, stone outside the domain)."""


@ti.func
def _finite(s):
    # NaN fails every comparison; Inf fails this one
    return ti.abs(s) < 1e30


# ---------------------------------------------------------------------- neighbour list
@ti.func
def _add_entry(lst: ti.template(), hist: ti.template(), lst_old: ti.template(), hist_old: ti.template(),
               base, hbase, slot, partner):
    """Put ``partner`` in slot ``slot`` of a stone's new list, with its history from the old list (or none)."""
    h = ti.Vector([0.0, 0.0, 0.0])
    for q in range(lst_old[base]):
        if lst_old[base + q + 1] == partner:
            h = hist_old[hbase + q]
    lst[base + slot + 1] = partner
    hist[hbase + slot] = h


@ti.kernel
def _rebuild(st: V9, prop: V4, aux: V9, nb_old: I1, hist_old: V3, wn_old: I1, wh_old: V3,
             nb: I1, hist: V3, wn: I1, wh: V3, walls: V6, par: F1, cells: ND, items: ND, cl: V4,
             maxnb: ti.template(), serial: ti.template(), gpu: ti.template(), clumps: ti.template()) -> ti.i32:
    """New neighbour and wall lists (nb, hist, wn, wh) with history carried over from the old ones
    (``gpu``: 0 the CPU, or the launch caps (stones, cells) of the GPU algorithms; see hash_build).
    ``clumps``: discs of one clump (``cl`` column 0: the body) are never neighbours."""
    hash_build(st, par, cells, items, gpu)
    ncap = ti.static(_cap(gpu, 0))
    n = st.shape[0]
    nwall = walls.shape[0]
    ncx = ti.cast(par[H_NCX], ti.i32)
    ncz = ti.cast(par[H_NCZ], ti.i32)
    skin = par[P_SKIN]
    overflow = 0
    ti.loop_config(serialize=serial)
    for i in range(span(n, ncap)):
        if ti.static(ncap != 0):
            if i >= n:
                continue
        xi = ti.Vector([st[i][0], st[i][1]])
        ri = prop[i][0]
        fi = prop[i][3]
        base = i * (maxnb + 1)
        hbase = i * maxnb
        cnt = 0
        # overflow counted per stone and added once below: a kernel-scope counter incremented
        # inside the cell loops (an atomic in a nested loop's branch) breaks the whole loop on
        # Vulkan/llvmpipe (every count came out 0; repro: benchmarks/vulkan_repro.py)
        over_i = 0
        ix, iz = cell_coords(par, xi)
        for dz in ti.static(range(-1, 2)):
            for dx in ti.static(range(-1, 2)):
                gx = ix + dx
                gz = iz + dz
                if 0 <= gx < ncx and 0 <= gz < ncz:
                    cell = gx + gz * ncx
                    for p in range(cells[1, cell], cells[1, cell + 1]):
                        j = items[0, p]
                        same_body = False
                        if ti.static(clumps != 0):
                            same_body = cl[j][0] == cl[i][0]
                        if j != i and not (fi > 0.5 and prop[j][3] > 0.5) and not same_body:
                            d = ti.Vector([st[j][0], st[j][1]]) - xi
                            if d.norm() < ri + prop[j][0] + skin:
                                if cnt < maxnb:
                                    _add_entry(nb, hist, nb_old, hist_old, base, hbase, cnt, j)
                                    cnt += 1
                                else:
                                    over_i += 1
        nb[base] = cnt
        wbase = i * (MAX_WALLS_PER_STONE + 1)
        whbase = i * MAX_WALLS_PER_STONE
        wc = 0
        for w in range(nwall):
            if walls[w][5] > 0.5:
                seg = ti.Vector([walls[w][0], walls[w][1], walls[w][2], walls[w][3]])
                q, valid = closest_point(seg, 0, xi)
                if (q - xi).norm() < ri + skin:
                    if wc < MAX_WALLS_PER_STONE:
                        _add_entry(wn, wh, wn_old, wh_old, wbase, whbase, wc, w)
                        wc += 1
                    else:
                        over_i += 1
        wn[wbase] = wc
        if over_i > 0:
            overflow += over_i
        a = aux[i]
        a[0] = xi[0]
        a[1] = xi[1]
        aux[i] = a
    return overflow


@ti.kernel
def _link_pairs(nb: I1, link: I1, maxnb: ti.template(), serial: ti.template(), cap: ti.template()) -> ti.i32:
    """For each list entry (i, k) of a partner j < i: the slot j M + q of the pair in j's list, where
    its force is computed (half list: a pair is evaluated by its lower stone only).  Returns the
    number of entries whose partner does not list them back (0: the lists are symmetric, as built)."""
    n = nb.shape[0] // (maxnb + 1)
    missing = 0
    ti.loop_config(serialize=serial)
    for i in range(span(n, cap)):
        if ti.static(cap != 0):
            if i >= n:
                continue
        base = i * (maxnb + 1)
        miss_i = 0
        for k in range(nb[base]):
            j = nb[base + k + 1]
            slot = -1
            if j < i:
                jb = j * (maxnb + 1)
                for q in range(nb[jb]):
                    if nb[jb + q + 1] == i:
                        slot = j * maxnb + q
                if slot < 0:
                    miss_i += 1
            link[i * maxnb + k] = slot
        missing += miss_i
    return missing


# ---------------------------------------------------------------------- one step
@ti.func
def _stone(si: ti.template(), i):
    """Stone i's state vector, position, full-step velocity estimate v^n and spin (see the module
    docstring: the half kick of the last acceleration added to the half-step velocity)."""
    s = si[i]
    return s, ti.Vector([s[0], s[1]]), ti.Vector([s[2] + s[6], s[3] + s[7]]), s[5] + s[8]


@ti.func
def _pair_forces(si: ti.template(), prop: ti.template(), nb: ti.template(), hist: ti.template(),
                 pf: ti.template(), par: ti.template(), dt, maxnb: ti.template(), serial: ti.template(),
                 nested: ti.template(), cap: ti.template()):
    """Pass 1 of a step: every pair of the neighbour lists evaluated once, by its lower stone i
    (entries j > i), into pf[i M + k] = (force on i (2), torque on i, torque on j); the contact
    history is the lower stone's entry.  Force on j is -force on i, the torque on j is
    r_j F_t - M_roll (the tangential force acts at both contact points with the same sign of
    moment; the rolling torque is opposite).  No atomics: each slot has one writer."""
    n = si.shape[0]
    mu = par[law.P_MU]
    lc = law_constants(par)
    if ti.static(not nested):
        ti.loop_config(serialize=serial)
    for i in range(span(n, cap)):
        if ti.static(cap != 0):
            if i >= n:
                continue
        s, xi, vi, wi = _stone(si, i)
        pi_ = prop[i]
        ri = pi_[0]
        mi = pi_[1]
        ii = pi_[2]
        base = i * (maxnb + 1)
        hbase = i * maxnb
        for k in range(nb[base]):
            j = nb[base + k + 1]
            if j > i:
                sj = si[j]
                pj = prop[j]
                d = ti.Vector([sj[0], sj[1]]) - xi
                dist = d.norm()
                rj = pj[0]
                delta = ri + rj - dist
                vj = ti.Vector([sj[2] + sj[6], sj[3] + sj[7]])
                out = ti.Vector([0.0, 0.0, 0.0, 0.0])
                in_contact = 0.0
                # candidates: overlapping now or within the kick window (contact.contact_window)
                if (delta > 0.0 or delta * delta < dt * dt * (vj - vi).norm_sqr()) and dist > 0.0:
                    nrm = d / dist
                    tv = ti.Vector([-nrm[1], nrm[0]])
                    wj = sj[5] + sj[8]
                    vrel = vj - vi - (wi * ri + wj * rj) * tv
                    # a fixed stone is of infinite mass (the lists hold no fixed-fixed pair)
                    m_eff = mi
                    i_eff = ii
                    if pi_[3] > 0.5:
                        m_eff = pj[1]
                        i_eff = pj[2]
                    elif pj[3] < 0.5:
                        m_eff = mi * pj[1] / (mi + pj[1])
                        i_eff = ii * pj[2] / (ii + pj[2])
                    hk = hist[hbase + k]
                    fn, ft, mroll, h0, h1, in_contact = contact_force(
                        lc, delta, vrel.dot(nrm), vrel.dot(tv), wi - wj, hk[0], hk[1], hk[2], m_eff, i_eff,
                        ri * rj / (ri + rj), mu, dt)
                    if in_contact > 0.0:
                        fi = -fn * nrm + ft * tv
                        out = ti.Vector([fi[0], fi[1], ri * ft + mroll, rj * ft - mroll])
                        hist[hbase + k] = ti.Vector([h0, h1, fn])
                if in_contact == 0.0:
                    hk = hist[hbase + k]
                    if hk[0] != 0.0 or hk[1] != 0.0 or hk[2] != 0.0:
                        hist[hbase + k] = ti.Vector([0.0, 0.0, 0.0])  # contact lost: forget its history
                pf[hbase + k] = out


# clump body properties (bprop columns) and the per-disc scratch of a step (fb columns)
CB_MASS, CB_INERTIA, CB_FIRST, CB_COUNT, CB_FIXED, CB_AREA, CB_DIAMETERS = range(7)


@ti.func
def _drag_width(si: ti.template(), prop: ti.template(), cl: ti.template(), bprop: ti.template(), i, ri, rel):
    """Disc i's part of its clump's drag width: the clump's projected width normal to the relative
    flow ``rel`` (the extent of its discs' projections: one interval, the discs overlap), shared
    by diameter.  A one-disc clump: its diameter."""
    bp = bprop[ti.cast(cl[i][0], ti.i32)]
    first = ti.cast(bp[CB_FIRST], ti.i32)
    cnt = ti.cast(bp[CB_COUNT], ti.i32)
    width = 2.0 * ri
    sp = rel.norm()
    if cnt > 1 and sp > 0.0:
        nrm = ti.Vector([-rel[1], rel[0]]) / sp
        lo = 1e30
        hi = -1e30
        for q in range(cnt):
            k = first + q
            c = ti.Vector([si[k][0], si[k][1]]).dot(nrm)
            lo = ti.min(lo, c - prop[k][0])
            hi = ti.max(hi, c + prop[k][0])
        width = (hi - lo) * 2.0 * ri / bp[CB_DIAMETERS]
    return width


@ti.func
def _clump_bodies(si: ti.template(), so: ti.template(), aux: ti.template(), cl: ti.template(), bst: ti.template(),
                  bprop: ti.template(), fb: ti.template(), par: ti.template(), dt, serial: ti.template(),
                  nested: ti.template(), bcap: ti.template()):
    """Pass 3 of a clump step: per body, the sum of its discs' forces and of their torques about
    the body's centre (tau_k + r_k x F_k), its weight, the leapfrog of the rigid body (the same
    as a disc's, with the union's mass and moment of inertia, the added mass summed over the
    wetted discs and I' = c_I (rho/rho_s) I x wetted fraction), then each disc placed at
    X + R(theta) r_k with the rigid-body velocity V + omega x r (and the same for the half kick)."""
    nb_ = bst.shape[0]
    g = par[B_G]
    c_i = par[B_CI] * par[B_RHO] / par[B_RHOS]
    half_skin = 0.5 * par[P_SKIN]
    moved = 0
    if ti.static(not nested):
        ti.loop_config(serialize=serial)
    for b in range(span(nb_, bcap)):
        if ti.static(bcap != 0):
            if b >= nb_:
                continue
        bp = bprop[b]
        bs = bst[b]
        first = ti.cast(bp[CB_FIRST], ti.i32)
        cnt = ti.cast(bp[CB_COUNT], ti.i32)
        acc = ti.Vector([0.0, 0.0])
        alpha = 0.0
        if bp[CB_FIXED] < 0.5:
            f = ti.Vector([0.0, -bp[CB_MASS] * g])
            tq = 0.0
            madd = 0.0
            wet = 0.0
            c0 = ti.cos(bs[4])
            s0 = ti.sin(bs[4])
            for q in range(cnt):
                k = first + q
                fk = fb[k]
                o = cl[k]
                r = ti.Vector([c0 * o[1] - s0 * o[2], s0 * o[1] + c0 * o[2]])  # the disc's arm, as placed
                f += ti.Vector([fk[0], fk[1]])
                tq += fk[2] + r[0] * fk[1] - r[1] * fk[0]
                madd += fk[3]
                wet += fk[4]
            acc = f / (bp[CB_MASS] + madd)
            alpha = tq / (bp[CB_INERTIA] * (1.0 + c_i * wet / bp[CB_AREA]))
            bs[2] += dt * acc[0]
            bs[3] += dt * acc[1]
            bs[5] += dt * alpha
        else:
            bs[2] = 0.0
            bs[3] = 0.0
            bs[5] = 0.0
        bs[0] += dt * bs[2]
        bs[1] += dt * bs[3]
        bs[4] += dt * bs[5]
        bs[6] = 0.5 * dt * acc[0]
        bs[7] = 0.5 * dt * acc[1]
        bs[8] = 0.5 * dt * alpha
        bst[b] = bs
        c = ti.cos(bs[4])
        sn = ti.sin(bs[4])
        moved_b = 0
        for q in range(cnt):
            k = first + q
            o = cl[k]
            r = ti.Vector([c * o[1] - sn * o[2], sn * o[1] + c * o[2]])
            perp = ti.Vector([-r[1], r[0]])
            sd = ti.Vector([bs[0] + r[0], bs[1] + r[1], bs[2] + bs[5] * perp[0], bs[3] + bs[5] * perp[1], bs[4],
                            bs[5], bs[6] + bs[8] * perp[0], bs[7] + bs[8] * perp[1], bs[8]])
            so[k] = sd
            ax = aux[k]
            if (ti.Vector([sd[0] - ax[0], sd[1] - ax[1]])).norm() > half_skin or not _finite(sd[0] + sd[1]):
                moved_b = 1
        if moved_b != 0:
            ti.atomic_max(moved, 1)
    return moved


@ti.func
def _one_step(si: ti.template(), so: ti.template(), prop: ti.template(), aux: ti.template(), nb: ti.template(),
              hist: ti.template(), link: ti.template(), pf: ti.template(), wn: ti.template(), wh: ti.template(),
              walls: ti.template(), par: ti.template(), fdata: ti.template(), cl: ti.template(), bst: ti.template(),
              bprop: ti.template(), fb: ti.template(), dt, t, update_flow,
              maxnb: ti.template(), serial: ti.template(), nested: ti.template(), buoyancy: ti.template(),
              morison: ti.template(), flow: ti.template(), cap: ti.template(), clumps: ti.template()):
    """Advance state si -> so by dt; returns 1 if a stone has moved more than half the skin since
    the last rebuild (the lists must be rebuilt), else 0.  Two passes: the pair forces
    (:func:`_pair_forces`), then per stone the gather of its entries in list order (own slot for
    j > i, the partner's slot negated for j < i: the same sums as a full list evaluating each pair
    twice, bit for bit), walls, body and fluid forces and the leapfrog.  ``nested``: called inside
    the serial multi-step loop (the stone loops are then serial anyway).  ``cap``: 0, or the
    constant launch size of a GPU (spatial_hash.launch_cap).

    ``clumps`` (0: every stone is a disc): the launch cap of the clump bodies plus one (1: run-time
    range).  The per-disc pass then keeps each disc's force, torque, added mass and wetted area
    in ``fb`` instead of integrating, with the water forces on the disc's share of the clump
    (clumps.py), and :func:`_clump_bodies` sums them per body and integrates the rigid bodies."""
    _pair_forces(si, prop, nb, hist, pf, par, dt, maxnb, serial, nested, cap)
    n = si.shape[0]
    moved = 0
    half_skin = 0.5 * par[P_SKIN]
    g = par[B_G]
    rho = par[B_RHO]
    mu_w = par[law.P_MU_WALL]
    lc = law_constants(par)
    swl = par[B_SWL]
    c_m = par[B_CM]
    c_d = par[B_CD]
    c_a = par[B_CA]
    c_i = par[B_CI] * rho / par[B_RHOS]
    if ti.static(not nested):
        ti.loop_config(serialize=serial)
    for i in range(span(n, cap)):
        if ti.static(cap != 0):
            if i >= n:
                continue
        s, xi, vi, wi = _stone(si, i)
        pi_ = prop[i]
        if pi_[3] > 0.5:  # fixed stone
            if ti.static(clumps == 0):
                for q in ti.static([2, 3, 5, 6, 7, 8]):
                    s[q] = 0.0
                so[i] = s
            else:
                fb[i] = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        else:
            ri = pi_[0]
            mi = pi_[1]
            ii = pi_[2]
            f = ti.Vector([0.0, 0.0])
            tq = 0.0
            base = i * (maxnb + 1)
            hbase = i * maxnb
            for k in range(nb[base]):
                if nb[base + k + 1] > i:
                    p = pf[hbase + k]
                    f += ti.Vector([p[0], p[1]])
                    tq += p[2]
                else:
                    lk = link[hbase + k]
                    if lk >= 0:
                        p = pf[lk]
                        f -= ti.Vector([p[0], p[1]])
                        tq += p[3]
            wbase = i * (MAX_WALLS_PER_STONE + 1)
            whbase = i * MAX_WALLS_PER_STONE
            for k in range(wn[wbase]):
                w = wn[wbase + k + 1]
                wl = walls[w]
                q, valid = closest_point(ti.Vector([wl[0], wl[1], wl[2], wl[3]]), ti.cast(wl[4], ti.i32), xi)
                d = q - xi
                dist = d.norm()
                h = ti.Vector([0.0, 0.0, 0.0])
                delta = ri - dist
                if valid != 0 and (delta > 0.0 or delta * delta < dt * dt * vi.norm_sqr()) and dist > 0.0 and wl[5] > 0.5:
                    nrm = d / dist
                    tv = ti.Vector([-nrm[1], nrm[0]])
                    vrel = -vi - wi * ri * tv
                    hk = wh[whbase + k]
                    fn, ft, mroll, h0, h1, in_contact = contact_force(lc, delta, vrel.dot(nrm), vrel.dot(tv), wi,
                                                                      hk[0], hk[1], hk[2], mi, ii, ri, mu_w, dt)
                    if in_contact > 0.0:
                        f += -fn * nrm + ft * tv
                        tq += ri * ft + mroll
                        h = ti.Vector([h0, h1, fn])
                wh[whbase + k] = h
            # body and fluid forces (forcing.py); a clump's disc: the water on its area share, the
            # weight on the body (_clump_bodies)
            vol = math.pi * ri * ri
            width = 2.0 * ri
            if ti.static(clumps == 0):
                f[1] -= mi * g
            else:
                vol = cl[i][3]
            madd = 0.0
            iadd = 0.0
            wet = 0.0
            if ti.static(buoyancy != 0 or morison != 0):
                a = aux[i]
                if ti.static(flow != FLOW_NONE):
                    if update_flow != 0:
                        u, acc, lev = sample_flow(flow, par, fdata, xi, t)
                        a[2] = u[0]
                        a[3] = u[1]
                        a[4] = acc[0]
                        a[5] = acc[1]
                        a[6] = lev
                        aux[i] = a
                # wetted fraction under the flow's water level: the wave forces act wherever the
                # water is; the paper's SWL rule (buoyancy == 1) is for the buoyancy only
                phi = submerged_fraction(xi[1], ri, a[6])
                wet = phi * vol
                if ti.static(buoyancy == 1):
                    f[1] += rho * vol * g * (1.0 if xi[1] < swl else 0.0)
                elif ti.static(buoyancy != 0):
                    f[1] += rho * vol * g * phi
                if ti.static(morison != 0):
                    rel = ti.Vector([a[2], a[3]]) - vi
                    if ti.static(clumps != 0):
                        width = _drag_width(si, prop, cl, bprop, i, ri, rel)
                    f += phi * (rho * c_m * vol * ti.Vector([a[4], a[5]])
                                + 0.5 * rho * c_d * width * rel.norm() * rel)
                    madd = phi * rho * c_a * vol
                    iadd = phi * c_i * ii
                    if ti.static(morison == 2):  # the drag's impulse, for the water's side of the exchange
                        drag = phi * 0.5 * rho * c_d * width * rel.norm() * rel
                        a[7] += dt * drag[0]
                        a[8] += dt * drag[1]
                        aux[i] = a
            if ti.static(clumps != 0):
                fb[i] = ti.Vector([f[0], f[1], tq, madd, wet, 0.0])
            else:
                acc_i = f / (mi + madd)
                alpha = tq / (ii + iadd)
                vn = ti.Vector([s[2], s[3]]) + dt * acc_i
                wn_ = s[5] + dt * alpha
                xn = xi + dt * vn
                s[0] = xn[0]
                s[1] = xn[1]
                s[2] = vn[0]
                s[3] = vn[1]
                s[4] += dt * wn_
                s[5] = wn_
                s[6] = 0.5 * dt * acc_i[0]
                s[7] = 0.5 * dt * acc_i[1]
                s[8] = 0.5 * dt * alpha
                so[i] = s
                ax = aux[i]
                if (xn - ti.Vector([ax[0], ax[1]])).norm() > half_skin or not _finite(xn[0] + xn[1]):
                    # rare: an atomic max on every stone costs ~1 ms per step at 20k stones (contention)
                    ti.atomic_max(moved, 1)
    if ti.static(clumps != 0):
        moved = ti.max(moved, _clump_bodies(si, so, aux, cl, bst, bprop, fb, par, dt, serial, nested, clumps - 1))
    return moved


@ti.kernel
def _step(si: V9, so: V9, prop: V4, aux: V9, nb: I1, hist: V3, link: I1, pf: V4, wn: I1, wh: V3, walls: V6,
          par: F1, fdata: F1, cl: V4, bst: V9, bprop: V8, fb: V6, dt: float, t: float, update_flow: ti.i32,
          maxnb: ti.template(), serial: ti.template(), buoyancy: ti.template(), morison: ti.template(),
          flow: ti.template(), cap: ti.template(), clumps: ti.template()) -> ti.i32:
    """One step si -> so (two parallel loops: pairs, stones; a third over clump bodies); returns 1
    if the lists need a rebuild."""
    return _one_step(si, so, prop, aux, nb, hist, link, pf, wn, wh, walls, par, fdata, cl, bst, bprop, fb, dt, t,
                     update_flow, maxnb, serial, False, buoyancy, morison, flow, cap, clumps)


@ti.kernel
def _step_many(si: V9, so: V9, prop: V4, aux: V9, nb: I1, hist: V3, link: I1, pf: V4, wn: I1, wh: V3, walls: V6,
               par: F1, fdata: F1, cl: V4, bst: V9, bprop: V8, fb: V6, dt: float, t0: float, n_steps: ti.i32,
               step0: ti.i32, flow_every: ti.i32, maxnb: ti.template(), buoyancy: ti.template(),
               morison: ti.template(), flow: ti.template(), clumps: ti.template()) -> ti.i32:
    """Up to n_steps serial steps in one launch (buffers alternate si -> so -> si ...); stops after the
    step on which a stone has moved more than half the skin since the last rebuild.  Returns the
    2 x (steps done) + 1 if that stop was for the displacement.  For small stone counts, where a
    launch (~70 us here) costs more than a step."""
    done = 0
    hit = 0
    ti.loop_config(serialize=True)
    for s in range(n_steps):
        upd = 1 if (step0 + s) % flow_every == 0 else 0
        t = t0 + s * dt
        d = 0
        if s % 2 == 0:
            d = _one_step(si, so, prop, aux, nb, hist, link, pf, wn, wh, walls, par, fdata, cl, bst, bprop, fb, dt, t,
                          upd, maxnb, True, True, buoyancy, morison, flow, 0, clumps)
        else:
            d = _one_step(so, si, prop, aux, nb, hist, link, pf, wn, wh, walls, par, fdata, cl, bst, bprop, fb, dt, t,
                          upd, maxnb, True, True, buoyancy, morison, flow, 0, clumps)
        done += 1
        if d != 0:
            hit = 1
            break
    return 2 * done + hit


# ---------------------------------------------------------------------- diagnostics
@ti.func
def _stone_contacts(i, x, ri, st: ti.template(), prop: ti.template(), nb: ti.template(), hist: ti.template(),
                    wn: ti.template(), wh: ti.template(), walls: ti.template(), kn, ks, maxnb: ti.template()):
    """Stone i's share of the contacts: (elastic energy, stone contacts counted once (j > i), wall
    contacts, largest overlap ratio of D, its partner: a stone index, or -2 - wall index, -1 none).
    The first contact holding the largest overlap wins (neighbours, then walls), as a serial scan."""
    el_i = 0.0
    ov_i = 0.0
    partner = -1.0
    nc_i = 0
    nw_i = 0
    base = i * (maxnb + 1)
    for k in range(nb[base]):
        j = nb[base + k + 1]
        rj = prop[j][0]
        delta = ri + rj - (ti.Vector([st[j][0], st[j][1]]) - x).norm()
        if delta > 0.0:
            if j > i:  # each pair listed twice; its history is the lower stone's entry
                el_i += 0.5 * (kn * delta * delta + ks * hist[i * maxnb + k][0] ** 2)
                nc_i += 1
            ratio = delta / (2.0 * ti.min(ri, rj))
            if ratio > ov_i:
                ov_i = ratio
                partner = j
    wbase = i * (MAX_WALLS_PER_STONE + 1)
    for k in range(wn[wbase]):
        wi = wn[wbase + k + 1]
        wl = walls[wi]
        q, valid = closest_point(ti.Vector([wl[0], wl[1], wl[2], wl[3]]), ti.cast(wl[4], ti.i32), x)
        delta = ri - (q - x).norm()
        if valid != 0 and delta > 0.0 and wl[5] > 0.5:
            el_i += 0.5 * (kn * delta * delta + ks * wh[i * MAX_WALLS_PER_STONE + k][0] ** 2)
            nw_i += 1
            ratio = delta / (2.0 * ri)
            if ratio > ov_i:
                ov_i = ratio
                partner = -2.0 - wi  # walls as negative partners
    return el_i, nc_i, nw_i, ov_i, partner


@ti.kernel
def _diagnostics(st: V9, prop: V4, nb: I1, hist: V3, wn: I1, wh: V3, walls: V6, par: F1, diag: F1,
                 maxnb: ti.template()):
    """Energies, momentum, largest overlap and speed, first NaN / out-of-domain stone (serial: deterministic)."""
    n = st.shape[0]
    ti.loop_config(serialize=True)
    for k in range(N_DIAG):
        diag[k] = 0.0
        if k == D_NAN_I or k == D_OUT_I or k == D_OV_I or k == D_OV_J or k == D_SPEED_I:
            diag[k] = -1.0
    kn = par[law.P_KN]
    ks = par[law.P_KS]
    g = par[B_G]
    ti.loop_config(serialize=True)
    for i in range(n):
        s = st[i]
        x = ti.Vector([s[0], s[1]])
        v = ti.Vector([s[2] + s[6], s[3] + s[7]])
        w = s[5] + s[8]
        ok = _finite(x[0]) and _finite(x[1]) and _finite(v[0]) and _finite(v[1]) and _finite(w)
        if not ok and diag[D_NAN_I] < 0:
            diag[D_NAN_I] = i
        if ok:
            if (x[0] < par[P_XMIN] or x[0] > par[P_XMAX] or x[1] < par[P_ZMIN] or x[1] > par[P_ZMAX]) \
                    and diag[D_OUT_I] < 0:
                diag[D_OUT_I] = i
            p = prop[i]
            if p[3] < 0.5:
                m = p[1]
                diag[D_KE] += 0.5 * m * v.dot(v)
                diag[D_KE_ROT] += 0.5 * p[2] * w * w
                diag[D_PE] += m * g * x[1]
                diag[D_MOMENTUM_X] += m * v[0]
                diag[D_MOMENTUM_Z] += m * v[1]
                sp = v.norm()
                if sp > diag[D_MAX_SPEED]:
                    diag[D_MAX_SPEED] = sp
                    diag[D_SPEED_I] = i
            el_i, nc_i, nw_i, ov_i, partner = _stone_contacts(i, x, p[0], st, prop, nb, hist, wn, wh, walls, kn, ks,
                                                              maxnb)
            diag[D_ELASTIC] += el_i
            diag[D_CONTACTS] += nc_i
            diag[D_WALL_CONTACTS] += nw_i
            if ov_i > diag[D_MAX_OVERLAP]:
                diag[D_MAX_OVERLAP] = ov_i
                diag[D_OV_I] = i
                diag[D_OV_J] = partner


@ti.kernel
def _diagnostics_parallel(st: V9, prop: V4, nb: I1, hist: V3, wn: I1, wh: V3, walls: V6, par: F1, diag: F1,
                          dsc: V3, maxnb: ti.template(), cap: ti.template()):
    """:func:`_diagnostics` for a GPU: the same values with no loop over all stones in one
    invocation.  Pass 1 (per stone) keeps the stone's speed, largest overlap and its partner in
    ``dsc`` and adds its sums with top-level reductions (per-stone partials, no atomic inside the
    list loops: benchmarks/vulkan_repro.py); pass 2 takes the lowest stone index holding each
    maximum, so the fastest stone and the overlap pair are the serial scan's (the first maximum).
    The sums are float atomics: equal to the serial ones to rounding, in no fixed order."""
    n = st.shape[0]
    kn = par[law.P_KN]
    ks = par[law.P_KS]
    g = par[B_G]
    big = 2147483647
    ke = 0.0
    ke_rot = 0.0
    pe = 0.0
    elastic = 0.0
    mx = 0.0
    mz = 0.0
    vmax = 0.0
    omax = 0.0
    contacts = 0
    wall_contacts = 0
    nan_i = big
    out_i = big
    for i in range(span(n, cap)):
        if ti.static(cap != 0):
            if i >= n:
                continue
        s = st[i]
        x = ti.Vector([s[0], s[1]])
        v = ti.Vector([s[2] + s[6], s[3] + s[7]])
        w = s[5] + s[8]
        ok = _finite(x[0]) and _finite(x[1]) and _finite(v[0]) and _finite(v[1]) and _finite(w)
        ke_i = 0.0
        kr_i = 0.0
        pe_i = 0.0
        mx_i = 0.0
        mz_i = 0.0
        el_i = 0.0
        sp_i = 0.0
        ov_i = 0.0
        partner = -1.0
        nc_i = 0
        nw_i = 0
        outside = False
        if ok:
            outside = x[0] < par[P_XMIN] or x[0] > par[P_XMAX] or x[1] < par[P_ZMIN] or x[1] > par[P_ZMAX]
            p = prop[i]
            if p[3] < 0.5:
                m = p[1]
                ke_i = 0.5 * m * v.dot(v)
                kr_i = 0.5 * p[2] * w * w
                pe_i = m * g * x[1]
                mx_i = m * v[0]
                mz_i = m * v[1]
                sp_i = v.norm()
            el_i, nc_i, nw_i, ov_i, partner = _stone_contacts(i, x, p[0], st, prop, nb, hist, wn, wh, walls, kn, ks,
                                                              maxnb)
        dsc[i] = ti.Vector([sp_i, ov_i, partner])
        # every reduction at the top level of the loop body, unconditional
        ke += ke_i
        ke_rot += kr_i
        pe += pe_i
        mx += mx_i
        mz += mz_i
        elastic += el_i
        contacts += nc_i
        wall_contacts += nw_i
        ti.atomic_max(vmax, sp_i)
        ti.atomic_max(omax, ov_i)
        ti.atomic_min(nan_i, big if ok else i)
        ti.atomic_min(out_i, i if outside else big)
    speed_i = big
    ov_at = big
    for i in range(span(n, cap)):
        if ti.static(cap != 0):
            if i >= n:
                continue
        d = dsc[i]
        ti.atomic_min(speed_i, i if (vmax > 0.0 and d[0] == vmax) else big)
        ti.atomic_min(ov_at, i if (omax > 0.0 and d[1] == omax) else big)
    diag[D_KE] = ke
    diag[D_KE_ROT] = ke_rot
    diag[D_PE] = pe
    diag[D_ELASTIC] = elastic
    diag[D_MOMENTUM_X] = mx
    diag[D_MOMENTUM_Z] = mz
    diag[D_CONTACTS] = contacts
    diag[D_WALL_CONTACTS] = wall_contacts
    diag[D_MAX_SPEED] = vmax
    diag[D_MAX_OVERLAP] = omax
    diag[D_NAN_I] = -1.0 if nan_i == big else nan_i
    diag[D_OUT_I] = -1.0 if out_i == big else out_i
    diag[D_SPEED_I] = -1.0 if speed_i == big else speed_i
    diag[D_OV_I] = -1.0
    diag[D_OV_J] = -1.0
    if ov_at != big:
        diag[D_OV_I] = ov_at
        diag[D_OV_J] = dsc[ov_at][2]


class _Arrays:
    """The ndarrays of one stone set (reallocated when stones are added or removed).

    Double-buffered quantities are pairs swapped on the host: ``st[cur]`` is the state,
    ``nb[lst]`` etc. the current neighbour list.
    """

    PAIRS = ("st", "nb", "hist", "wn", "wh")
    SINGLE = ("prop", "aux")
    CLUMP = ("cl", "bst", "bprop", "dprop")  # saved only where the stones are clumps

    def __init__(self, n, n_walls, maxnb, ncell, nbody=0):
        self.n, self.maxnb, self.nbody = n, maxnb, nbody
        W = MAX_WALLS_PER_STONE
        fv = lambda k: ti.types.vector(k, runtime.real())  # noqa: E731
        self.count = 0

        def a(dt, *shape):
            self.count += 1
            return runtime.ndarray("dem", dt, shape)

        self.st = [a(fv(9), n), a(fv(9), n)]
        self.prop = a(fv(4), n)
        self.aux = a(fv(9), n)
        self.nb = [a("i", n * (maxnb + 1)), a("i", n * (maxnb + 1))]
        self.hist = [a(fv(3), n * maxnb), a(fv(3), n * maxnb)]
        self.wn = [a("i", n * (W + 1)), a("i", n * (W + 1))]
        self.wh = [a(fv(3), n * W), a(fv(3), n * W)]
        # half-list bookkeeping, derived from nb (not saved): the partner's slot of entries j < i,
        # and the pair forces of a step (scratch)
        self.link = a("i", n * maxnb)
        self.pf = a(fv(4), n * maxnb)
        self.walls = a(fv(6), max(n_walls, 1))
        self.par = a("f", NPAR)
        self.cells = a("i", 3, ncell + 1)
        self.items = a("i", 2, n)
        self.fdata = a("f", 1)
        self.diag = np.zeros(N_DIAG, runtime.np_real())
        self.dsc = a(fv(3), n)  # per-stone scratch of _diagnostics_parallel
        # clumps (one element each where the stones are discs): per disc its body, body-frame
        # offset (2) and area share; per body its state (as st) and properties (CB_*); per disc
        # the mass and inertia shares the diagnostics sum (set_clumps), and a step's scratch
        nc = n if nbody else 1
        self.cl = a(fv(4), nc)
        self.bst = a(fv(9), max(nbody, 1))
        self.bprop = a(fv(8), max(nbody, 1))
        self.dprop = a(fv(4), nc)
        self.fb = a(fv(6), nc)

    def zeros(self) -> dict:
        """Blocks of this size, all zero (numpy; pairs stacked on a leading axis of 2)."""
        f, i = runtime.np_real(), np.int32
        n, m, w = self.n, self.maxnb, MAX_WALLS_PER_STONE
        out = dict(st=np.zeros((2, n, 9), f), prop=np.zeros((n, 4), f), aux=np.zeros((n, 9), f),
                   nb=np.zeros((2, n * (m + 1)), i), hist=np.zeros((2, n * m, 3), f),
                   wn=np.zeros((2, n * (w + 1)), i), wh=np.zeros((2, n * w, 3), f))
        if self.nbody:
            out.update(cl=np.zeros((n, 4), f), bst=np.zeros((self.nbody, 9), f), bprop=np.zeros((self.nbody, 8), f),
                       dprop=np.zeros((n, 4), f))
        return out

    @property
    def single(self) -> tuple:
        return self.SINGLE + (self.CLUMP if self.nbody else ())

    def get(self) -> dict:
        out = {k: np.stack([x.to_numpy() for x in getattr(self, k)]) for k in self.PAIRS}
        out.update({k: getattr(self, k).to_numpy() for k in self.single})
        return out

    def put(self, blocks: dict):
        z = self.zeros()
        for k, want in z.items():
            got = np.shape(blocks[k])
            if got != want.shape:
                raise InputError(f"stone state block {k!r} has shape {got}, this model needs {want.shape} "
                                 "(a checkpoint of another stone count, or written before the contact history "
                                 "held the last step's normal force; rerun from the start)")
        for k in self.PAIRS:
            for b in range(2):
                getattr(self, k)[b].from_numpy(np.ascontiguousarray(blocks[k][b], dtype=z[k].dtype))
        for k in self.single:
            getattr(self, k).from_numpy(np.ascontiguousarray(blocks[k], dtype=z[k].dtype))

    def release(self):
        runtime.release_ndarrays("dem", self.count)


class StoneModel:
    """The stone model of a case: build, place stones, step, diagnose, save and restore.

    Parameters
    ----------
    options : tisim.dem.options.StoneOptions
    seed : int
        Seed of the stone placement and grading (``numpy.random.default_rng``).
    flow : object with ``sample`` (see :mod:`tisim.dem.forcing`), optional
        Flow for the Morison forces; by default the case's ``[stones.flow]`` or none.

    The model keeps its own clock (``time`` [s], float64 on the host) and step counter.
    Fields are allocated by :meth:`set_stones` (called by :meth:`build`), never while stepping.
    """

    def __init__(self, options, seed: int = 1, flow=None):
        self.options = options
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.flow = flow
        self.flow_given = flow is not None  # a flow from outside the case: its packing is not cached
        self.dt = options.time_step()
        self.dt_crit = _critical_dt(options)
        self.skin = options.integration.skin * options.max_diameter
        self.time = 0.0
        self.step_count = 0
        self.rebuilds = 0
        self.preparation: dict = {}
        self._a: _Arrays | None = None
        self._n = 0
        self._nbody = 0
        self._clumps = 0
        self._cur = 0
        self._lst = 0
        perm = [w.points for w in options.walls]
        temp = [w.points for w in options.settle.temporary_walls] if options.settle else []
        seg_p, skip_p = segments_from_polylines(perm)
        seg_t, skip_t = segments_from_polylines(temp)
        self._segments = np.concatenate([seg_p.reshape(-1, 4), seg_t.reshape(-1, 4)])
        self._wall_skip = np.concatenate([skip_p, skip_t]).astype(np.int32)
        self._wall_temporary = np.r_[np.zeros(len(seg_p), np.int32), np.ones(len(seg_t), np.int32)]
        self._wall_active = np.ones(len(self._segments), np.int32)
        fo = options.forces
        self._buoyancy = BUOY[fo.buoyancy]
        self._morison = 1 if fo.morison else 0
        self._grid = grid_geometry(options.domain.x, options.domain.z, options.max_diameter + self.skin)

    # ------------------------------------------------------------------ set-up
    @property
    def n(self) -> int:
        return self._n

    kind = "stones"
    variable_dt = False

    def critical_dt(self) -> float:
        """Stable step limit [s] (see :func:`tisim.dem.contact.critical_dt`)."""
        return self.dt_crit

    def describe(self) -> str:
        return f"{self.n} stones, dt = {self.dt:.4g} s (critical {self.dt_crit:.4g} s)"

    def pre_run_problems(self, guards) -> list[str]:
        """Problems of the initial state that forbid the run (overlaps beyond guards.initial_overlap)."""
        bad = self.initial_overlaps(guards.initial_overlap)
        if not bad:
            return []
        listed = "; ".join(f"{a} with {b}: {r:.3g}" for a, b, r in bad[:10])
        more = f"; and {len(bad) - 10} more" if len(bad) > 10 else ""
        return [f"{len(bad)} overlaps above guards.initial_overlap = {guards.initial_overlap:g} "
                f"of the smaller diameter before the run (overlap/diameter): {listed}{more}"]

    def build(self):
        """Place the stones of ``[stones.fill]`` (no settling; see :meth:`prepare`)."""
        from .packing import fill_clumps, fill_stones

        if self.options.shape is not None:
            self.set_clumps(fill_clumps(self.options, self.rng))
            return self
        pos, radius = fill_stones(self.options, self.rng)
        self.set_stones(pos, radius)
        return self

    def prepare(self, log=None):
        """Gravity deposition of ``[stones.settle]``: settle, trim, settle again (or the same
        section from the cache of packed sections, :mod:`tisim.dem.section_cache`)."""
        from .packing import prepare_section
        from .section_cache import prepare_cached

        if self.options.settle is not None:
            prepare_cached(self, prepare_section, log=log)
        return self

    def _make_flow(self):
        if self.flow is not None or self.options.flow is None:
            return self.flow
        f = self.options.flow
        self.flow = AnalyticFlow.from_options(f, self.options.forces.swl, self.options.forces.gravity)
        return self.flow

    def _allocate(self, n: int, nbody: int):
        """Fresh arrays for n discs (nbody clump bodies, 0: discs only) and the launch choices."""
        if self._a is not None:
            self._a.release()
        self._make_flow()
        threads = runtime.info().threads
        # a GPU backend (or a test forcing its algorithms) never runs a one-invocation loop
        self._gpu = runtime.parallel_algorithms()
        below = SERIAL_BELOW_2_THREADS if (threads or os.cpu_count() or 1) <= 2 else SERIAL_BELOW_MORE_THREADS
        self._serial = bool(runtime.is_cpu() and not self._gpu and (n < below or threads == 1))
        # GPU: constant launch sizes (a run-time range launches 65536 invocations on Vulkan)
        self._cap = launch_cap(n) if self._gpu else 0
        self._cell_cap = launch_cap(self._grid[3] * self._grid[4] + 1) if self._gpu else 0
        # the step kernels' clump switch: 0 discs, else the bodies' launch cap + 1 (1: run-time range)
        self._clumps = 0 if nbody == 0 else (launch_cap(nbody) + 1 if self._gpu else 1)
        self._a = _Arrays(n, len(self._segments), self.options.integration.max_neighbours,
                          self._grid[3] * self._grid[4], nbody)
        self._n = n
        self._nbody = nbody

    def set_stones(self, pos, radius, fixed=None, vel=None, omega=None, theta=None):
        """(Re)allocate the arrays for these stones [m, m/s, rad/s, rad] and load them; no contact history."""
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        n = len(pos)
        if n == 0:
            raise StoneError("no stones to place: the fill region holds none (check stones.fill.region)")
        radius = np.broadcast_to(np.asarray(radius, dtype=float), (n,)).copy()
        if np.any(radius <= 0):
            raise StoneError(f"stone radii must be positive; stone {int(np.argmin(radius))} has {radius.min():g} m")
        self._allocate(n, 0)
        mass = self.options.density * np.pi * radius ** 2
        b = self._a.zeros()
        vel = np.zeros((n, 2)) if vel is None else np.asarray(vel, float).reshape(n, 2)
        for k in range(2):
            b["st"][k][:, 0:2] = pos
            b["st"][k][:, 2:4] = vel
            b["st"][k][:, 4] = 0.0 if theta is None else theta
            b["st"][k][:, 5] = 0.0 if omega is None else omega
        b["prop"][:, 0] = radius
        b["prop"][:, 1] = mass
        b["prop"][:, 2] = 0.5 * mass * radius ** 2
        b["prop"][:, 3] = 0 if fixed is None else np.asarray(fixed)
        b["aux"][:, 0:2] = pos
        b["aux"][:, 6] = self.options.forces.swl
        self._a.put(b)
        self._push_setup()
        self._cur, self._lst = 0, 0
        self.rebuild()
        return self

    def set_clumps(self, clumps, vel=None, omega=None, fixed=None):
        """(Re)allocate the arrays for rigid clumps of discs and load them (issue 17).

        ``clumps``: a :class:`tisim.dem.clumps.ClumpSet` (body-frame discs, centroids [m],
        orientations [rad]); ``vel`` [B, 2] m/s, ``omega`` [B] rad/s, ``fixed`` [B] per body.
        Mass and moment of inertia are the union's times the stone density.  The step becomes
        dt_fraction x the clumps' own critical step (:func:`clump_critical_dt`) unless the case
        gives ``integration.dt``; the hash cells are sized for the largest disc."""
        nb = clumps.n_bodies
        if nb == 0:
            raise StoneError("no clumps to place")
        rho_s = self.options.density
        radius = clumps.disc_radii()
        n = len(radius)
        self.dt_crit = clump_critical_dt(self.options, clumps)
        dt_user = self.options.integration.dt
        if dt_user > self.dt_crit:
            raise StoneError(f"stones.integration.dt = {dt_user:g} s is above the clumps' stable limit "
                             f"{self.dt_crit:.4g} s")
        self.dt = dt_user if dt_user > 0 else self.options.integration.dt_fraction * self.dt_crit
        self._size_hash_for_discs(float(radius.max()))
        self._allocate(n, nb)
        b = self._a.zeros()
        vel = np.zeros((nb, 2)) if vel is None else np.asarray(vel, float).reshape(nb, 2)
        omega = np.zeros(nb) if omega is None else np.broadcast_to(np.asarray(omega, float), (nb,))
        fixed = np.zeros(nb) if fixed is None else np.broadcast_to(np.asarray(fixed, float), (nb,))
        first = 0
        for k, c in enumerate(clumps.clumps):
            K = len(c.radii)
            sl = slice(first, first + K)
            M, I = rho_s * c.area, rho_s * c.inertia_area
            t = float(clumps.theta[k])
            R = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
            r = c.offsets @ R.T
            perp = np.stack([-r[:, 1], r[:, 0]], axis=1)
            b["bst"][k, 0:2] = clumps.centres[k]
            b["bst"][k, 2:4] = vel[k]
            b["bst"][k, 4] = t
            b["bst"][k, 5] = omega[k]
            b["bprop"][k, :7] = [M, I, first, K, fixed[k], c.area, 2.0 * c.radii.sum()]
            b["cl"][sl, 0] = k
            b["cl"][sl, 1:3] = c.offsets
            b["cl"][sl, 3] = c.shares
            b["prop"][sl, 0] = c.radii
            b["prop"][sl, 1] = M
            b["prop"][sl, 2] = I
            b["prop"][sl, 3] = fixed[k]
            b["dprop"][sl, 0] = c.radii
            b["dprop"][sl, 1:3] = diagnostic_shares(c, M, I)
            b["dprop"][sl, 3] = fixed[k]
            for q in range(2):
                b["st"][q][sl, 0:2] = clumps.centres[k] + r
                b["st"][q][sl, 2:4] = vel[k] + omega[k] * perp
                b["st"][q][sl, 4] = t
                b["st"][q][sl, 5] = omega[k]
            first += K
        b["aux"][:, 0:2] = b["st"][0][:, 0:2]
        b["aux"][:, 6] = self.options.forces.swl
        self._a.put(b)
        self._push_setup()
        self._cur, self._lst = 0, 0
        self.rebuild()
        return self

    def _size_hash_for_discs(self, max_radius: float):
        """Clumps: hash cells for their largest disc (smaller than a disc stone of the same mass)."""
        o = self.options
        self._grid = grid_geometry(o.domain.x, o.domain.z, 2.0 * max_radius + self.skin)

    def keep_bodies(self, keep):
        """Keep only the clumps where ``keep`` [B] is true, where they are, at rest (no contact
        history, as :meth:`set_stones`)."""
        from .clumps import ClumpSet

        keep = np.asarray(keep, bool)
        b = self.bodies()
        kept = [c for c, k in zip(self._clump_list(), keep) if k]
        self.set_clumps(ClumpSet(kept, b["pos"][keep], b["theta"][keep]), fixed=b["fixed"][keep])

    def _clump_list(self) -> list:
        """The clumps' body-frame geometry, from the arrays (after a restore too)."""
        from .clumps import Clump

        cl, prop, bp = (self._a.cl.to_numpy().astype(float), self._a.prop.to_numpy().astype(float),
                        self._a.bprop.to_numpy().astype(float))
        out = []
        for f, c, area, inertia in zip(bp[:, CB_FIRST].astype(int), bp[:, CB_COUNT].astype(int), bp[:, CB_AREA],
                                       bp[:, CB_INERTIA]):
            sl = slice(f, f + c)
            out.append(Clump(cl[sl, 1:3].copy(), prop[sl, 0].copy(), float(area), float(inertia) / self.options.density,
                             cl[sl, 3].copy()))
        return out

    @property
    def n_bodies(self) -> int:
        """Number of clump bodies (0: the stones are discs)."""
        return self._nbody

    def bodies(self) -> dict:
        """The clump bodies as numpy arrays: pos [B,2] m (centroid), vel [B,2] m/s (full-step
        estimate), theta [B] rad, omega [B] rad/s, mass [B] kg/m, inertia [B] kg m, area [B] m^2,
        diameter [B] m (equivalent sqrt(4A/pi)), first/count [B] (their discs in state())."""
        if not self._nbody:
            raise StoneError("bodies(): the stones are discs, not clumps")
        bs = self._a.bst.to_numpy().astype(float)
        bp = self._a.bprop.to_numpy().astype(float)
        return dict(pos=bs[:, 0:2].copy(), vel=bs[:, 2:4] + bs[:, 6:8], theta=bs[:, 4].copy(),
                    omega=bs[:, 5] + bs[:, 8], mass=bp[:, CB_MASS].copy(), inertia=bp[:, CB_INERTIA].copy(),
                    area=bp[:, CB_AREA].copy(), diameter=np.sqrt(4.0 * bp[:, CB_AREA] / np.pi),
                    first=bp[:, CB_FIRST].astype(np.int64), count=bp[:, CB_COUNT].astype(np.int64),
                    fixed=bp[:, CB_FIXED].astype(np.int32))

    def disc_areas(self) -> np.ndarray:
        """Each disc's area for the water's forces [N] m^2: pi r^2 for a disc alone, a clump's
        disc its share of the union's area (the step kernel's buoyancy and inertia volume)."""
        if not self._nbody:
            r = self._a.prop.to_numpy().astype(float)[:, 0]
            return np.pi * r * r
        return self._a.cl.to_numpy().astype(float)[:, 3].copy()

    def drag_widths(self, rel) -> np.ndarray:
        """Each disc's drag width [N] m for relative flows ``rel`` [N, 2] m/s (the step kernel's
        ``_drag_width``): 2 r for a disc alone; a clump's disc its share, by diameter, of the
        clump's projected width normal to the flow (its own 2 r where the flow is zero)."""
        rel = np.asarray(rel, float).reshape(-1, 2)
        r = self._a.prop.to_numpy().astype(float)[:, 0]
        width = 2.0 * r
        if not self._nbody:
            return width
        pos = self._a.st[self._cur].to_numpy().astype(float)[:, 0:2]
        body = self._a.cl.to_numpy().astype(float)[:, 0].astype(np.int64)
        bp = self._a.bprop.to_numpy().astype(float)
        sp = np.hypot(*rel.T)
        go = (bp[body, CB_COUNT] > 1) & (sp > 0.0)
        nrm = np.stack([-rel[:, 1], rel[:, 0]], axis=1) / np.where(sp > 0.0, sp, 1.0)[:, None]
        # every disc projected on every sibling's normal: a body's discs are contiguous, at most MAX_DISCS
        first = bp[body, CB_FIRST].astype(np.int64)
        count = bp[body, CB_COUNT].astype(np.int64)
        lo, hi = np.full(len(r), np.inf), np.full(len(r), -np.inf)
        for q in range(int(count.max())):
            k = np.minimum(first + q, len(r) - 1)
            has = q < count
            proj = np.einsum("ij,ij->i", pos[k], nrm)
            lo = np.where(has, np.minimum(lo, proj - r[k]), lo)
            hi = np.where(has, np.maximum(hi, proj + r[k]), hi)
        return np.where(go, (hi - lo) * 2.0 * r / bp[body, CB_DIAMETERS], width)

    def track_drag_impulse(self, on: bool = True):
        """Sum each stone's Morison drag impulse in ``aux`` columns 7, 8 [N s/m] while stepping
        (the concurrent coupler's one exchange term); off by default (one write less a step)."""
        if not self.options.forces.morison:
            raise StoneError("track_drag_impulse: the stones have no Morison forces (stones.forces.morison = false)")
        self._morison = 2 if on else 1

    def set_contact(self, **changes):
        """Change contact-law options for the following steps (e.g. ``friction=0.1`` while packing);
        ``set_contact()`` restores the case's values."""
        from dataclasses import replace

        self._contact = replace(self.options.contact, **changes)
        if self._a is not None:
            self._push_setup()

    def _parameters(self) -> np.ndarray:
        o = self.options
        fo = o.forces
        par = np.zeros(NPAR)
        par[: law.N_PARAMS] = law.contact_parameters(getattr(self, "_contact", o.contact))
        ca = (fo.inertia_coefficient - 1.0) if fo.added_mass else 0.0
        par[B_G:B_RHOS + 1] = [fo.gravity, fo.water_density, fo.inertia_coefficient, fo.drag_coefficient, ca,
                               fo.added_inertia_coefficient, fo.swl, o.density]
        if self.flow is not None:
            for slot, value in self.flow.parameters().items():
                par[slot] = value
        par[[H_X0, H_Z0, H_CELL, H_NCX, H_NCZ]] = self._grid
        par[[P_XMIN, P_XMAX, P_ZMIN, P_ZMAX]] = [o.domain.x[0], o.domain.x[1], o.domain.z[0], o.domain.z[1]]
        par[P_SKIN] = self.skin
        return par

    def _push_setup(self):
        a = self._a
        walls = np.zeros((max(len(self._segments), 1), 6))
        nseg = len(self._segments)
        walls[:nseg, :4] = self._segments
        walls[:nseg, 4] = self._wall_skip
        walls[:nseg, 5] = self._wall_active
        a.walls.from_numpy(walls.astype(runtime.np_real()))
        a.par.from_numpy(self._parameters().astype(runtime.np_real()))

    def remove_temporary_walls(self):
        """Drop the settling walls (``[stones.settle].temporary_walls``)."""
        self._wall_active = np.where(self._wall_temporary == 1, 0, self._wall_active).astype(np.int32)
        if self._a is not None:
            self._push_setup()
            self.rebuild()

    @property
    def active_walls(self) -> np.ndarray:
        """Segments [W, 4] (x0, z0, x1, z1) currently active."""
        return self._segments[self._wall_active == 1]

    # ------------------------------------------------------------------ stepping
    def rebuild(self):
        """Rebuild the neighbour lists now (normally automatic)."""
        new = 1 - self._lst
        a = self._a
        c, o = self._cur, self._lst
        over = _rebuild(a.st[c], a.prop, a.aux, a.nb[o], a.hist[o], a.wn[o], a.wh[o], a.nb[new], a.hist[new],
                        a.wn[new], a.wh[new], a.walls, a.par, a.cells, a.items, a.cl, a.maxnb, self._serial,
                        (self._cap, self._cell_cap) if self._gpu else 0, 1 if self._clumps else 0)
        self._lst = new
        self.rebuilds += 1
        if over > 0:
            raise StoneError(
                f"neighbour list overflow at t = {self.time:.6g} s (step {self.step_count}): {over} candidate "
                f"contacts did not fit; raise stones.integration.max_neighbours "
                f"(now {self.options.integration.max_neighbours}) or lower stones.integration.skin")
        self._link()

    def _link(self):
        """The half list's partner slots of the current lists (after a rebuild or a restore)."""
        a = self._a
        missing = _link_pairs(a.nb[self._lst], a.link, a.maxnb, self._serial, self._cap)
        if missing:
            raise StoneError(f"neighbour lists not symmetric at t = {self.time:.6g} s: {missing} entries "
                             "have no reverse entry (a damaged checkpoint?)")

    def step(self, dt: float | None = None):
        """Advance one step of ``dt`` [s] (default: the model's step)."""
        if dt is None:
            dt = self.dt
        elif dt > self.dt_crit:
            raise StoneError(f"time step {dt:g} s is above the stable limit {self.dt_crit:.4g} s of the contact law")
        every = self.options.integration.flow_update_every
        update = 1 if self.step_count % every == 0 else 0
        moved = self._kernel_step(dt, update)
        self._cur = 1 - self._cur
        self.time += dt
        self.step_count += 1
        if moved:
            self.rebuild()

    def _flow_args(self):
        if self.flow is None:
            return self._a.fdata, FLOW_NONE
        data = self.flow.data()
        return (self._a.fdata if data is None else data), self.flow.code

    def _kernel_step(self, dt, update):
        a = self._a
        fdata, code = self._flow_args()
        c, l = self._cur, self._lst
        return _step(a.st[c], a.st[1 - c], a.prop, a.aux, a.nb[l], a.hist[l], a.link, a.pf, a.wn[l], a.wh[l],
                     a.walls, a.par, fdata, a.cl, a.bst, a.bprop, a.fb, float(dt), self.time, update, a.maxnb,
                     self._serial, self._buoyancy, self._morison, code, self._cap, self._clumps)

    def advance(self, n_steps: int, dt: float | None = None):
        """Advance ``n_steps`` steps of ``dt`` [s] (in few kernel launches where the model is small)."""
        n_steps = int(n_steps)
        if not self._serial or n_steps < 4:
            for _ in range(n_steps):
                self.step(dt)
            return
        dt = self.dt if dt is None else dt
        if dt > self.dt_crit:
            raise StoneError(f"time step {dt:g} s is above the stable limit {self.dt_crit:.4g} s of the contact law")
        a = self._a
        fdata, code = self._flow_args()
        while n_steps > 0:
            c, l = self._cur, self._lst
            r = _step_many(a.st[c], a.st[1 - c], a.prop, a.aux, a.nb[l], a.hist[l], a.link, a.pf, a.wn[l],
                           a.wh[l], a.walls, a.par, fdata, a.cl, a.bst, a.bprop, a.fb, float(dt), self.time,
                           min(n_steps, 100000), self.step_count, self.options.integration.flow_update_every, a.maxnb,
                           self._buoyancy, self._morison, code, self._clumps)
            k, hit = divmod(r, 2)
            for _ in range(k):
                self.time += dt
            self.step_count += k
            n_steps -= k
            if k % 2 == 1:
                self._cur = 1 - self._cur
            if hit:
                self.rebuild()

    # ------------------------------------------------------------------ reading
    def state(self) -> dict:
        """Current stones as numpy arrays: pos [N,2] m, vel [N,2] m/s, omega [N] rad/s, theta [N] rad,
        radius [N] m, mass [N] kg/m, fixed [N]."""
        st = self._a.st[self._cur].to_numpy().astype(float)
        prop = self._a.prop.to_numpy().astype(float)
        return dict(pos=st[:, 0:2].copy(), vel=st[:, 2:4] + st[:, 6:8], theta=st[:, 4].copy(), omega=st[:, 5] + st[:, 8],
                    radius=prop[:, 0].copy(), mass=prop[:, 1].copy(), fixed=prop[:, 3].astype(np.int32))

    def diagnostics(self) -> dict:
        """Energies [J/m], momentum [kg m/s per m], largest overlap (fraction of the smaller
        diameter) and speed [m/s], first NaN / out-of-domain stone (-1: none)."""
        a = self._a
        c, l = self._cur, self._lst
        d = a.diag
        prop = a.dprop if self._nbody else a.prop  # clumps: the discs' shares of their body's mass and inertia
        if self._gpu:
            _diagnostics_parallel(a.st[c], prop, a.nb[l], a.hist[l], a.wn[l], a.wh[l], a.walls, a.par, d, a.dsc,
                                  a.maxnb, self._cap)
        else:
            _diagnostics(a.st[c], prop, a.nb[l], a.hist[l], a.wn[l], a.wh[l], a.walls, a.par, d, a.maxnb)
        d = d.astype(float)
        return dict(kinetic_energy=d[D_KE], rotational_energy=d[D_KE_ROT], potential_energy=d[D_PE],
                    elastic_energy=d[D_ELASTIC], max_overlap=d[D_MAX_OVERLAP],
                    overlap_pair=(int(d[D_OV_I]), int(d[D_OV_J])), max_speed=d[D_MAX_SPEED],
                    fastest_stone=int(d[D_SPEED_I]), nan_stone=int(d[D_NAN_I]),
                    outside_stone=int(d[D_OUT_I]), contacts=int(d[D_CONTACTS]),
                    wall_contacts=int(d[D_WALL_CONTACTS]), momentum=(d[D_MOMENTUM_X], d[D_MOMENTUM_Z]))

    def neighbour_pairs(self) -> np.ndarray:
        """Pairs (i < j) in the current neighbour list, sorted [P, 2]."""
        nb = self._a.nb[self._lst].to_numpy().reshape(self.n, -1)
        pairs = [(i, j) for i in range(self.n) for j in nb[i, 1: nb[i, 0] + 1] if i < j]
        return np.array(sorted(pairs), dtype=np.int64).reshape(-1, 2)

    def check(self, guards) -> dict:
        """Diagnostics; raises :class:`StoneError` naming the stone, step and time if a guard fails."""
        d = self.diagnostics()
        where = f"at t = {self.time:.6g} s (step {self.step_count})"
        if d["nan_stone"] >= 0:
            raise StoneError(f"NaN or Inf in the state of stone {d['nan_stone']} {where}")
        if d["outside_stone"] >= 0:
            s = d["outside_stone"]
            x = self.state()["pos"][s]
            o = self.options.domain
            raise StoneError(f"stone {s} left the domain {where}: at ({x[0]:.4g}, {x[1]:.4g}) m, "
                             f"domain x {list(o.x)}, z {list(o.z)} m")
        if d["max_overlap"] > guards.max_overlap:
            i, j = d["overlap_pair"]
            other = f"stone {j}" if j >= 0 else f"wall segment {-j - 2}"
            raise StoneError(f"overlap of stone {i} with {other} is {d['max_overlap']:.3g} of the diameter {where}, "
                             f"above guards.max_overlap = {guards.max_overlap:g}: the step or stiffness is "
                             f"too small for the impact (stones may pass through each other)")
        if d["max_speed"] > guards.max_speed:
            raise StoneError(f"runaway kinetic energy: stone {d['fastest_stone']} moves at {d['max_speed']:.4g} m/s "
                             f"{where}, above guards.max_speed = {guards.max_speed:g} m/s")
        return d

    def initial_overlaps(self, tolerance: float) -> list[tuple[str, str, float]]:
        """Stone-stone and stone-wall overlaps above ``tolerance`` x the smaller diameter, as
        ("stone i", "stone j" | "wall segment w", overlap/diameter) (checked before a run)."""
        from .walls import distance_to_polyline

        s = self.state()
        pos, rad = s["pos"], s["radius"]
        out = []
        for i, j in self.neighbour_pairs():
            dist = np.linalg.norm(pos[j] - pos[i])
            ratio = (rad[i] + rad[j] - dist) / (2 * min(rad[i], rad[j]))
            if ratio > tolerance:
                out.append((f"stone {i}", f"stone {j}", float(ratio)))
        for w, seg in enumerate(self._segments):
            if not self._wall_active[w]:
                continue
            ratio = (rad - distance_to_polyline(seg.reshape(2, 2), pos[:, 0], pos[:, 1])) / (2 * rad)
            for i in np.nonzero(ratio > tolerance)[0]:
                out.append((f"stone {i}", f"wall segment {w}", float(ratio[i])))
        return out

    # ------------------------------------------------------------------ checkpoint
    def state_dict(self) -> dict:
        """Everything needed to continue bit for bit: blocks, buffers, lists, history, clock, RNG."""
        arrays = self._a.get()
        arrays["wall_active"] = self._wall_active.copy()
        scalars = dict(time=self.time, step_count=self.step_count, rebuilds=self.rebuilds, cur=self._cur,
                       lst=self._lst, n=self.n, dt=self.dt)
        if self._nbody:
            scalars["dt_crit"] = self.dt_crit
        return dict(arrays=arrays, scalars=scalars, rng=self.rng.bit_generator.state)

    def load_state_dict(self, sd: dict):
        """Restore a :meth:`state_dict` (reallocates the fields for its number of stones)."""
        a = sd["arrays"]
        self._wall_active = np.asarray(a["wall_active"], np.int32)
        st, prop = np.asarray(a["st"]), np.asarray(a["prop"])
        if "bst" in a:  # clumps: the arrays hold the bodies
            self._size_hash_for_discs(float(prop[:, 0].max()))
            self._allocate(len(prop), len(a["bst"]))
            self.dt_crit = float(sd["scalars"]["dt_crit"])
        else:
            self.set_stones(st[int(sd["scalars"]["cur"])][:, 0:2], prop[:, 0])
        self._restore(sd)
        self.rng.bit_generator.state = sd["rng"]

    def _restore(self, sd: dict):
        a, s = sd["arrays"], sd["scalars"]
        self._a.put(a)
        self._wall_active = np.asarray(a["wall_active"], np.int32)
        self._push_setup()
        self._cur, self._lst = int(s["cur"]), int(s["lst"])
        self.time, self.step_count, self.rebuilds = float(s["time"]), int(s["step_count"]), int(s["rebuilds"])
        self.dt = float(s["dt"])
        self._link()

    def warmup(self):
        """Compile the step and diagnostics kernels without changing the state (a step, then undo)."""
        sd = self.state_dict()
        self._kernel_step(self.dt, 1)
        self.diagnostics()
        self._restore(sd)

    def release(self):
        """Free the Taichi fields of this model."""
        if self._a is not None:
            self._a.release()
            self._a = None
