"""What the stone model writes into result.h5: static arrays, state snapshots, diagnostics.

Frames of the stones are drawn by ``tisim.render.model_frames`` (a model never imports rendering)."""
from __future__ import annotations

import numpy as np

SNAPSHOT_UNITS = {"pos": "m", "vel": "m/s", "omega": "rad/s", "theta": "rad"}
SNAPSHOT_DIMS = {"pos": ("stone", "xz"), "vel": ("stone", "xz"), "omega": ("stone",), "theta": ("stone",)}
SNAPSHOT_NAMES = {"pos": "position (x, z)", "vel": "velocity (u, w)", "omega": "angular velocity",
                  "theta": "rotation angle"}
DIAG_UNITS = {"kinetic_energy": "J/m", "rotational_energy": "J/m", "potential_energy": "J/m",
              "elastic_energy": "J/m", "max_overlap": "fraction of diameter", "max_speed": "m/s",
              "contacts": "", "wall_contacts": "", "step": ""}


def initial_reference(model, previous_result=None):
    """Positions displacements are measured from: the initial ones (from the results file on a restart)."""
    if previous_result is not None:
        from ..io.results import open_results

        with open_results(previous_result) as res:
            if "stones/initial_pos" in res:
                return res["stones/initial_pos"][...]
    return model.state()["pos"]


def write_static(writer, model):
    s = model.state()
    writer.write_array("stones/radius", s["radius"], "m", dims=("stone",), long_name="stone radius")
    writer.write_array("stones/mass", s["mass"], "kg/m", dims=("stone",), long_name="stone mass", note="per metre width")
    writer.write_array("stones/fixed", s["fixed"], "", dims=("stone",), long_name="fixed stone (1)")
    writer.write_array("stones/walls", model.active_walls, "m", dims=("wall", "end_xz"), long_name="wall segments",
                       columns="x0, z0, x1, z1")
    writer.write_array("stones/initial_pos", s["pos"], "m", dims=("stone", "xz"), long_name="initial position (x, z)")
    o = model.options
    writer.set_attrs("stones", time_step=model.dt, critical_time_step=model.critical_dt(), n_stones=model.n,
                     diameter=o.diameter, density=o.density, domain_x=list(o.domain.x), domain_z=list(o.domain.z),
                     coordinates="x horizontal (toward the shore), z up; per metre width",
                     preparation=getattr(model, "preparation", {}))


def write_snapshot(writer, model):
    s = model.state()
    writer.append("stones/snapshots", model.time, units=SNAPSHOT_UNITS, dims=SNAPSHOT_DIMS, long_names=SNAPSHOT_NAMES,
                  pos=s["pos"], vel=s["vel"], omega=s["omega"], theta=s["theta"])


def write_diagnostics(writer, model, d):
    writer.append("stones/diagnostics", model.time, units=DIAG_UNITS, step=np.int64(model.step_count),
                  kinetic_energy=d["kinetic_energy"], rotational_energy=d["rotational_energy"],
                  potential_energy=d["potential_energy"], elastic_energy=d["elastic_energy"],
                  max_overlap=d["max_overlap"], max_speed=d["max_speed"], contacts=np.int64(d["contacts"]),
                  wall_contacts=np.int64(d["wall_contacts"]))
