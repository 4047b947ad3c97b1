"""Small coupled set-ups with closed-form answers, shared by the tests and benchmarks/gpu_check.py."""
from __future__ import annotations

import math

import numpy as np

from ..options import parse

G = 9.81


def current_flume(U: float = 0.5):
    """A 40 m flume 10 m deep (0.5 m x 0.25 m cells) with a uniform current U [m/s]: let in at
    the left and taken out at the right over the whole depth (both ends "inflow" at U), the
    water moving at U from the start (started from rest, the ends' surge sloshes on undamped)."""
    from ..flume.layout import F_U
    from ..flume.model import FlumeModel
    from ..flume.options import FlumeOptions

    f = FlumeModel(parse(FlumeOptions, dict(x=[0.0, 40.0], z=[-10.0, 1.0], dx=0.5, dz=0.25, density=1000.0,
                                            left="inflow", right="inflow", inflow_velocity=U, inflow_top=0.0,
                                            water={"level": 0.0})))
    X = f.X.to_numpy()
    X[F_U] = np.where(f.grid.zc()[None, :] < 0.0, U, 0.0)
    f.X.from_numpy(X)
    return f


def stone_in_current(U: float = 0.5, D: float = 0.1, s: float = 2.65, cd: float = 1.0, duration: float = 3.0,
                     settle: float = 5.0, overlap: bool = False, exchange: bool = False,
                     clump: tuple | None = None) -> dict:
    """A stone of diameter D [m] and relative density s released at rest 1 m under the surface of
    :func:`current_flume`'s current after ``settle`` [s], stepped inside the flume's steps on the flow the
    flume computes (:class:`~tisim.coupling.live_flow.LiveFlow`, one-way) for ``duration`` [s].
    Returns its velocity, the flume's velocity at it (as the stone kernel reads it), the
    terminal sinking speed w_t = sqrt((s - 1) g pi D / (2 C_D)) and the error
    |v - (u + (0, -w_t))| / w_t, the sub-steps taken, the water's force on it
    (``exchange.stone_fluid_forces``) and its buoyant weight (rho_s - rho) g pi D^2 / 4 [N/m],
    and its state (``state``: ``StoneModel.state()``).  ``clump``: (shape, elongation) of the
    clump library (tisim/dem/clumps.py) instead of a disc, of equivalent diameter D, its long
    axis horizontal: then the velocity is the body's, w_t = sqrt(2 (s - 1) g A / (C_D W)) with A
    the union's area and W its horizontal extent (the projected width normal to the vertical
    relative flow), the force the sum over its discs, and ``theta`` its final orientation [rad].
    ``overlap``: the stone steps in a second
    process (``FlumeStoneLoop``'s overlapped advance).  ``exchange``: two-way by the one drag term
    (:class:`~tisim.coupling.exchange.DragExchange`): then ``impulse_given`` (the stone's drag
    impulse over the run, x and z [N s/m]), ``impulse_kept`` (the water's: minus it where kept) and
    ``impulse_held`` (the last step's, which the water takes in its next step)."""
    from ..dem.model import StoneModel
    from ..dem.options import StoneOptions
    from .concurrent import FlumeStoneLoop
    from .live_flow import LiveFlow

    f = current_flume(U)
    while f.time < settle:
        f.step()
    live = LiveFlow(f.grid, (0.0, 40.0, -10.0, 1.0))
    live.start(f)
    o = parse(StoneOptions, dict(diameter=D, density=1000.0 * s, domain={"x": [0.0, 40.0], "z": [-10.0, 5.0]},
                                 fill={"region": [[9.0, -2.0], [11.0, -2.0], [11.0, 0.0], [9.0, 0.0]]},
                                 forces={"buoyancy": "swl", "morison": True, "inertia_coefficient": 1.2,
                                         "drag_coefficient": cd, "water_density": 1000.0, "swl": 0.0},
                                 flow={"kind": "still"}))
    m = StoneModel(o)
    area, width = math.pi * D * D / 4.0, D
    if clump is None:
        m.set_stones([[10.0, -1.0]], 0.5 * D)
    else:
        from ..dem.clumps import ClumpSet, make_clump, shape_template

        c = make_clump(*shape_template(clump[0], clump[1]), diameter=D)
        m.set_clumps(ClumpSet([c], np.array([[10.0, -1.0]]), np.zeros(1)))
        area = c.area
        width = float(np.max(c.offsets[:, 0] + c.radii) - np.min(c.offsets[:, 0] - c.radii))
    loop = FlumeStoneLoop(f, m, live, overlap=overlap)
    if exchange:
        from .exchange import DragExchange

        m.track_drag_impulse()
        loop.drag_exchange = DragExchange(f.grid)
        loop.drag_exchange.start(m._a.aux.to_numpy())
    try:
        loop.advance(duration=duration)
    finally:
        loop.close()
    st = m.state()
    body = m.bodies() if clump is not None else st
    u, w = live.sample_now(*body["pos"][0])
    wt = math.sqrt(2.0 * (s - 1) * G * area / (cd * width))
    want = np.array([float(u), float(w) - wt])
    v = body["vel"][0]
    from .exchange import stone_fluid_forces

    inertia, drag = (p.sum(axis=0) for p in stone_fluid_forces(m, parts=True))
    force = inertia + drag
    return dict(vx=float(v[0]), vz=float(v[1]), u=float(u), w=float(w), w_t=wt,
                error=float(np.hypot(*(v - want)) / wt), substeps=loop.substeps, dt_stones=m.dt,
                force_x=float(force[0]), force_z=float(force[1]), inertia_force=float(np.hypot(*inertia)),
                buoyant_weight=float((s - 1.0) * 1000.0 * G * area), state=st, time=m.time,
                theta=float(body["theta"][0]),
                flume_time=f.time, impulse_given=loop.drag_exchange.given if exchange else None,
                impulse_kept=loop.drag_exchange.applied if exchange else None,
                impulse_held=np.array([loop.drag_exchange.jx.sum(), loop.drag_exchange.jz.sum()]) if exchange else None)
