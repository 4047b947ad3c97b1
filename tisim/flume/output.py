"""What the flume writes into result.h5: grid and porosity, field snapshots, diagnostics.

Frames and plots of the flume are drawn by ``tisim.render.model_frames`` (a model never imports rendering)."""
from __future__ import annotations

import json

import numpy as np

SNAPSHOT_UNITS = {"F": "", "p": "Pa", "u": "m/s", "w": "m/s"}
# where each snapshot array lives on the staggered MAC grid
SNAPSHOT_LOCATION = {"F": "cell centre", "p": "cell centre", "u": "x-face", "w": "z-face"}
DIAG_UNITS = {"dt": "s", "volume": "m^2 (m^3 per m width)", "volume_error": "fraction of the initial volume",
              "cut_loss": "m^2", "cut_gain": "m^2", "boundary_inflow": "m^2", "max_speed": "m/s",
              "courant": "", "iterations": "", "residual": "", "step": ""}


def initial_reference(model, previous_result=None):
    return None


def write_static(writer, model):
    g, por, o = model.grid, model.porosity, model.options
    writer.write_array("flume/xc", g.xc(), "m", note="cell centres")
    writer.write_array("flume/zc", g.zc(), "m")
    writer.write_array("flume/xf", g.xf(), "m", note="x-faces (u)")
    writer.write_array("flume/zf", g.zf(), "m", note="z-faces (w)")
    writer.write_array("flume/gamma_v", por.gv, "", note="cell porosity")
    writer.write_array("flume/gamma_x", por.gx, "", note="x-face permeability")
    writer.write_array("flume/gamma_z", por.gz, "", note="z-face permeability")
    writer.write_array("flume/c_m", por.cm, "")
    writer.write_array("flume/solid", por.solid.astype(np.int8), "")
    writer.write_array("flume/initial_F", model.fields()["F"], "")
    writer.set_attrs("flume", nx=g.nx, nz=g.nz, dx=g.dx, dz=g.dz, x0=g.x0, z0=g.z0, volume0=model.volume0,
                     grid="staggered MAC: u on the left x-face of cell i, w on the bottom z-face of cell k",
                     obstacles=json.dumps([list(map(list, ob.polygon)) for ob in o.obstacles]),
                     porous=json.dumps([list(map(list, z.polygon)) for z in o.porous]))


def write_snapshot(writer, model):
    f = model.fields()
    writer.append("flume/snapshots", model.time, units=SNAPSHOT_UNITS, F=f["F"].astype(np.float32),
                  p=f["p"].astype(np.float32), u=f["u"].astype(np.float32), w=f["w"].astype(np.float32))
    writer.set_attrs("flume/snapshots", location=SNAPSHOT_LOCATION)


def write_diagnostics(writer, model, d):
    writer.append("flume/diagnostics", model.time, units=DIAG_UNITS, step=np.int64(model.step_count), dt=d["dt"],
                  volume=d["volume"], volume_error=d["volume_error"], cut_loss=d["cut_loss"], cut_gain=d["cut_gain"],
                  boundary_inflow=d["boundary_inflow"], max_speed=d["max_speed"], courant=d["courant"],
                  iterations=np.int64(d["iterations"]), residual=d["residual"])
