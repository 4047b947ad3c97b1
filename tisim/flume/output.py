"""What the flume writes into result.h5: grid and porosity, field snapshots, diagnostics.

Frames and plots of the flume are drawn by ``tisim.render.model_frames`` (a model never imports rendering)."""
from __future__ import annotations

import json

import numpy as np

SNAPSHOT_UNITS = {"F": "", "p": "Pa", "u": "m/s", "w": "m/s"}
# where each snapshot array lives on the staggered MAC grid
SNAPSHOT_LOCATION = {"F": "cell centre", "p": "cell centre", "u": "x-face", "w": "z-face"}
SNAPSHOT_DIMS = {"F": ("xc", "zc"), "p": ("xc", "zc"), "u": ("xf", "zc"), "w": ("xc", "zf")}
SNAPSHOT_NAMES = {"F": "VOF fraction of water", "p": "pressure", "u": "horizontal velocity",
                  "w": "vertical velocity"}
DIAG_UNITS = {"dt": "s", "volume": "m^2 (m^3 per m width)", "volume_error": "fraction of the initial volume",
              "cut_loss": "m^2", "cut_gain": "m^2", "boundary_inflow": "m^2", "max_speed": "m/s",
              "courant": "", "iterations": "", "residual": "", "step": ""}


def initial_reference(model, previous_result=None):
    return None


def write_static(writer, model):
    g, por, o = model.grid, model.porosity, model.options
    writer.coordinate("flume/xc", g.xc(), "m", "xc", "x of the cell centres")
    writer.coordinate("flume/zc", g.zc(), "m", "zc", "z of the cell centres")
    writer.coordinate("flume/xf", g.xf(), "m", "xf", "x of the x-faces (u)")
    writer.coordinate("flume/zf", g.zf(), "m", "zf", "z of the z-faces (w)")
    writer.write_array("flume/gamma_v", por.gv, "", dims=("xc", "zc"), long_name="cell porosity gamma_v")
    writer.write_array("flume/gamma_x", por.gx, "", dims=("xf", "zc"), long_name="x-face permeability gamma_x")
    writer.write_array("flume/gamma_z", por.gz, "", dims=("xc", "zf"), long_name="z-face permeability gamma_z")
    writer.write_array("flume/c_m", por.cm, "", dims=("xc", "zc"), long_name="inertia coefficient C_M")
    writer.write_array("flume/solid", por.solid.astype(np.int8), "", dims=("xc", "zc"), long_name="obstacle cell (1)")
    writer.write_array("flume/initial_F", model.fields()["F"], "", dims=("xc", "zc"),
                       long_name="initial VOF fraction F")
    writer.set_attrs("flume", nx=g.nx, nz=g.nz, dx=g.dx, dz=g.dz, x0=g.x0, z0=g.z0, volume0=model.volume0,
                     grid="staggered MAC: u on the left x-face of cell i, w on the bottom z-face of cell k",
                     obstacles=json.dumps([list(map(list, ob.polygon)) for ob in o.obstacles]),
                     porous=json.dumps([list(map(list, z.polygon)) for z in o.porous]))


def write_snapshot(writer, model):
    f = model.fields()
    writer.append("flume/snapshots", model.time, units=SNAPSHOT_UNITS, dims=SNAPSHOT_DIMS, long_names=SNAPSHOT_NAMES,
                  F=f["F"].astype(np.float32),
                  p=f["p"].astype(np.float32), u=f["u"].astype(np.float32), w=f["w"].astype(np.float32))
    writer.set_attrs("flume/snapshots", location=SNAPSHOT_LOCATION)


def write_diagnostics(writer, model, d):
    writer.append("flume/diagnostics", model.time, units=DIAG_UNITS, step=np.int64(model.step_count), dt=d["dt"],
                  volume=d["volume"], volume_error=d["volume_error"], cut_loss=d["cut_loss"], cut_gain=d["cut_gain"],
                  boundary_inflow=d["boundary_inflow"], max_speed=d["max_speed"], courant=d["courant"],
                  iterations=np.int64(d["iterations"]), residual=d["residual"])
