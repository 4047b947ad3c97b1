"""What the flume writes: grid and porosity, field snapshots, diagnostics, probes, frames."""
from __future__ import annotations

import json

import numpy as np

from ..render.frames import Frame

SNAPSHOT_UNITS = {"F": "", "p": "Pa", "u": "m/s", "w": "m/s"}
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


def write_diagnostics(writer, model, d):
    writer.append("flume/diagnostics", model.time, units=DIAG_UNITS, step=np.int64(model.step_count), dt=d["dt"],
                  volume=d["volume"], volume_error=d["volume_error"], cut_loss=d["cut_loss"], cut_gain=d["cut_gain"],
                  boundary_inflow=d["boundary_inflow"], max_speed=d["max_speed"], courant=d["courant"],
                  iterations=np.int64(d["iterations"]), residual=d["residual"])


def frame_view(model, output):
    if output.frame_view:
        return tuple(output.frame_view)
    g = model.grid
    return (g.x0, g.x1, g.z0, g.z1)


def flume_frame(fields, grid, porosity, view, *, time=None, quantity="F", vectors=True, width_px=960, title="",
                options=None, label="", exaggeration=1.0):
    """A frame of the flume: the field ``quantity`` as an image, obstacles black, porous zones
    outlined, velocity vectors where there is water."""
    fr = Frame(view, width_px=width_px, title=title, exaggeration=exaggeration)
    F = fields["F"]
    if quantity == "F":
        img, cmap, lab, clim = F, "Blues", "F (water fraction)", (0.0, 1.0)
    elif quantity == "p":
        img, cmap, lab = np.where(F > 0, fields["p"], np.nan), "viridis", "p (Pa)"
        clim = (np.nanmin(img) if np.isfinite(img).any() else 0.0, np.nanmax(img) if np.isfinite(img).any() else 1.0)
    elif quantity == "speed":
        uc = 0.5 * (fields["u"][:-1] + fields["u"][1:])
        wc = 0.5 * (fields["w"][:, :-1] + fields["w"][:, 1:])
        img, cmap, lab = np.where(F > 0.01, np.hypot(uc, wc), np.nan), "magma", "speed (m/s)"
        clim = (0.0, max(float(np.nanmax(img)) if np.isfinite(img).any() else 1.0, 1e-6))
    else:
        img, cmap, lab, clim = porosity.gv, "copper", "porosity gamma_v", (0.0, 1.0)
    im = fr.ax.imshow(np.ma.masked_invalid(img).T, origin="lower", extent=(grid.x0, grid.x1, grid.z0, grid.z1),
                      cmap=cmap, vmin=clim[0], vmax=clim[1], interpolation="nearest", aspect="auto")
    solid = np.ma.masked_where(~porosity.solid, np.ones_like(F))
    fr.ax.imshow(solid.T, origin="lower", extent=(grid.x0, grid.x1, grid.z0, grid.z1), cmap="gray_r",
                 vmin=0, vmax=1.5, interpolation="nearest", aspect="auto")
    fr.ax.set_aspect(exaggeration, adjustable="box")
    fr.ax.set_xlim(view[0], view[1])
    fr.ax.set_ylim(view[2], view[3])
    cb = fr.fig.colorbar(im, ax=fr.ax, fraction=0.04, pad=0.02)
    cb.set_label(lab)
    if options is not None:
        for ob in options.obstacles:
            fr.polyline(list(ob.polygon) + [ob.polygon[0]], color="k", width=0.8)
        for z in options.porous:
            fr.polyline(list(z.polygon) + [z.polygon[0]], color="tab:orange", width=1.0, style="--")
    if vectors:
        xc, zc = grid.xc(), grid.zc()
        uc = 0.5 * (fields["u"][:-1] + fields["u"][1:])
        wc = 0.5 * (fields["w"][:, :-1] + fields["w"][:, 1:])
        si = max(1, grid.nx // 40)
        sk = max(1, int(round(si * grid.dx / grid.dz)))
        wet = F[::si, ::sk] > 0.5
        X, Z = np.meshgrid(xc[::si], zc[::sk], indexing="ij")
        U, W = uc[::si, ::sk], wc[::si, ::sk]
        if wet.any():
            vmax = float(np.max(np.hypot(U[wet], W[wet]))) or 1.0
            key = float(f"{vmax:.1g}")
            fr.vectors(X[wet], Z[wet], U[wet], W[wet] * exaggeration, scale=vmax / (si * grid.dx * 1.5), key=key)
    text = f"t = {time:.3f} s" if time is not None else ""
    if label:
        text = f"{text}   {label}" if text else label
    if text:
        fr.label(text)
    return fr


def final_outputs(out_dir, result_path, title=""):
    """gauges.png: eta(t) at every probe."""
    from ..io.results import open_results
    from ..render.plots import gauge_plot

    with open_results(result_path) as res:
        return gauge_plot(res, out_dir / "gauges.png", title=title)


def static_frames(out_dir, model, output, title=""):
    """porosity.png: gamma_v of every cell with the obstacle and porous polygons (the mapping)."""
    fr = flume_frame(model.fields(), model.grid, model.porosity, frame_view(model, output), quantity="porosity",
                     vectors=False, width_px=output.frame_width_px, title=f"{title}: porosity", options=model.options,
                     exaggeration=output.frame_exaggeration)
    return fr.save(out_dir / "porosity.png")


def render_frame(path, model, output, view, initial=None, title=""):
    fr = flume_frame(model.fields(), model.grid, model.porosity, view, time=model.time, quantity=output.frame_field,
                     vectors=output.frame_vectors, width_px=output.frame_width_px, title=title, options=model.options,
                     exaggeration=output.frame_exaggeration)
    return fr.save(path)
