"""Frames and plots of a running model, for the simulation's frame writer and its end of run.

The models say what they hold (``fields()``, ``state()``, ``grid``, ``porosity``); drawing
lives here, so that no import runs from a model up to rendering.  Dispatch is on
``model.kind``: ``"flume"``, ``"stones"`` or ``"staggered_coupling"``.
"""
from __future__ import annotations

import numpy as np

from .frames import Frame, auto_view, stone_frame


def frame_view(model, output):
    """The view (x_min, x_max, z_min, z_max) [m] of every frame of a run."""
    return {"flume": _flume_view, "stones": _stones_view}[model.kind](model, output)


def render_frame(path, model, output, view, initial=None, title=""):
    """One frame of the model now, into ``path`` (PNG)."""
    fn = {"flume": _flume_frame_of, "stones": _stones_frame_of}[model.kind]
    return fn(path, model, output, view, initial, title=title)


def static_frames(out_dir, model, output, title=""):
    """Pictures drawn once at the start (the flume's porosity map)."""
    if model.kind == "flume":
        return _flume_static(out_dir, model, output, title)
    return None


def final_outputs(kind, out_dir, result_path, title=""):
    """Figures drawn from the results at the end (gauges for a flume; Figs. 5-8 for a coupled run)."""
    if kind == "flume":
        return _flume_final(out_dir, result_path, title)
    if kind in ("staggered_coupling", "concurrent_coupling"):
        from .coupled import render_coupled

        return render_coupled(result_path, out_dir)
    return None


def has_frames(kind) -> bool:
    return kind in ("flume", "stones")


def _stones_view(model, output):
    """The view of every frame of a run: the case's, or the initial stones and walls."""
    if output.frame_view:
        return tuple(output.frame_view)
    s = model.state()
    return auto_view(s["pos"], s["radius"], model.active_walls)


def _stones_frame_of(path, model, output, view, initial_pos=None, title=""):
    return stone_frame(path, model.state(), time=model.time, quantity=output.frame_color,
                       segments=model.active_walls, view=view, width_px=output.frame_width_px, title=title,
                       initial_pos=initial_pos)


def _flume_view(model, output):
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


def _flume_final(out_dir, result_path, title=""):
    """gauges.png: eta(t) at every probe."""
    from ..io.results import open_results
    from .plots import gauge_plot

    with open_results(result_path) as res:
        return gauge_plot(res, out_dir / "gauges.png", title=title)


def _flume_static(out_dir, model, output, title=""):
    """porosity.png: gamma_v of every cell with the obstacle and porous polygons (the mapping)."""
    fr = flume_frame(model.fields(), model.grid, model.porosity, _flume_view(model, output), quantity="porosity",
                     vectors=False, width_px=output.frame_width_px, title=f"{title}: porosity", options=model.options,
                     exaggeration=output.frame_exaggeration)
    return fr.save(out_dir / "porosity.png")


def _flume_frame_of(path, model, output, view, initial=None, title=""):
    fr = flume_frame(model.fields(), model.grid, model.porosity, view, time=model.time, quantity=output.frame_field,
                     vectors=output.frame_vectors, width_px=output.frame_width_px, title=title, options=model.options,
                     exaggeration=output.frame_exaggeration)
    return fr.save(path)
