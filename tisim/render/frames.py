"""Offscreen PNG frames with axes in metres: discs coloured by a quantity, walls, vectors, labels.

Uses matplotlib's object API with the Agg canvas directly (no pyplot state, no display).
A :class:`Frame` has a fixed pixel size for a given view, so frames of one run stack into an
animation, and :meth:`Frame.pixel` maps (x, z) in metres to a (row, column) of the image.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.figure import Figure

DPI = 100


class Frame:
    """One image of the x-z plane.

    Parameters
    ----------
    view : (x_min, x_max, z_min, z_max) in m
    width_px : image width in pixels (height follows the view's aspect ratio plus margins)
    title : text above the axes
    """

    def __init__(self, view, width_px: int = 960, title: str = "", colorbar: bool = True, exaggeration: float = 1.0):
        x0, x1, z0, z1 = map(float, view)
        self.view = (x0, x1, z0, z1)
        self.exaggeration = float(exaggeration)
        aspect = self.exaggeration * (z1 - z0) / (x1 - x0)
        w_in = width_px / DPI
        ax_w = 0.78 if colorbar else 0.88
        h_in = max(2.0, w_in * ax_w * aspect / 0.80)
        self.fig = Figure(figsize=(w_in, h_in), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes([0.09, 0.12, ax_w - 0.05, 0.76])
        self.ax.set_xlim(x0, x1)
        self.ax.set_ylim(z0, z1)
        self.ax.set_aspect(self.exaggeration, adjustable="box")
        self.ax.set_xlabel("x (m)")
        self.ax.set_ylabel("z (m)")
        if title:
            self.ax.set_title(title + (f" (vertical scale x{self.exaggeration:g})" if self.exaggeration != 1 else ""),
                              fontsize=10)
        self._colorbar = colorbar

    def stones(self, pos, radius, color=None, *, label: str = "", cmap: str = "viridis", clim=None,
               facecolor="0.55", edgecolor="0.2"):
        """Discs at ``pos`` [N, 2] of ``radius`` [N]; coloured by ``color`` [N] if given."""
        pos = np.asarray(pos, float).reshape(-1, 2)
        d = 2.0 * np.broadcast_to(np.asarray(radius, float), (len(pos),))
        coll = EllipseCollection(d, d, np.zeros(len(pos)), units="xy", offsets=pos,
                                 offset_transform=self.ax.transData, edgecolors=edgecolor, linewidths=0.3)
        if color is not None:
            c = np.asarray(color, float)
            coll.set_array(c)
            coll.set_cmap(cmap)
            if clim is None:
                lo, hi = (float(np.nanmin(c)), float(np.nanmax(c))) if len(c) else (0.0, 1.0)
                clim = (lo, hi if hi > lo else lo + 1e-12)
            coll.set_clim(*clim)
        else:
            coll.set_facecolor(facecolor)
        self.ax.add_collection(coll)
        if color is not None and self._colorbar:
            cb = self.fig.colorbar(coll, ax=self.ax, fraction=0.04, pad=0.02)
            cb.set_label(label)
        return coll

    def walls(self, segments, color="k", width: float = 1.5):
        """Line segments [W, 4] (x0, z0, x1, z1)."""
        seg = np.asarray(segments, float).reshape(-1, 4)
        if len(seg):
            self.ax.add_collection(LineCollection(seg.reshape(-1, 2, 2), colors=color, linewidths=width))

    def polyline(self, points, color="tab:blue", width: float = 1.0, style="-", label=None):
        p = np.asarray(points, float)
        self.ax.plot(p[:, 0], p[:, 1], style, color=color, lw=width, label=label)

    def vectors(self, x, z, u, w, scale: float | None = None, color="tab:blue", key: float | None = None,
                key_label: str = "m/s"):
        """Arrows (u, w) at (x, z); ``scale`` in (m/s) per metre of arrow; an optional key arrow."""
        q = self.ax.quiver(x, z, u, w, color=color, angles="xy", scale_units="xy",
                           scale=scale, width=0.002)
        if key:
            self.ax.quiverkey(q, 0.9, 1.02, key, f"{key:g} {key_label}", labelpos="E", coordinates="axes")
        return q

    def label(self, text: str, x: float = 0.01, y: float = 0.98, size: float = 10):
        """Text in axes coordinates (0-1), top-left by default."""
        self.ax.text(x, y, text, transform=self.ax.transAxes, va="top", ha="left", fontsize=size,
                     bbox=dict(facecolor="white", alpha=0.7, edgecolor="none"))

    def to_array(self) -> np.ndarray:
        """RGBA image [H, W, 4] uint8."""
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba()).copy()

    def pixel(self, x: float, z: float) -> tuple[int, int]:
        """(row, column) of the point (x, z) [m] in :meth:`to_array`."""
        self.canvas.draw()
        px, py = self.ax.transData.transform((x, z))
        h = self.canvas.get_width_height()[1]
        return int(round(h - py - 0.5)), int(round(px - 0.5))

    def save(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.canvas.draw()
        self.fig.savefig(path, dpi=DPI)
        return path


COLOR_LABELS = {"speed": "speed (m/s)", "radius": "radius (m)", "displacement": "displacement (m)",
                "omega": "angular velocity (rad/s)", "fixed": "fixed (1) / free (0)"}


def stone_color(quantity: str, state: dict, initial_pos=None):
    if quantity == "none":
        return None
    if quantity == "speed":
        return np.linalg.norm(state["vel"], axis=1)
    if quantity == "radius":
        return state["radius"]
    if quantity == "omega":
        return state["omega"]
    if quantity == "fixed":
        return state["fixed"].astype(float)
    if quantity == "displacement":
        ref = state["pos"] if initial_pos is None else initial_pos
        return np.linalg.norm(state["pos"] - ref, axis=1)
    raise ValueError(f"unknown frame colour quantity {quantity!r}")


def auto_view(pos, radius, segments=None, pad: float = 0.05):
    pts = [np.asarray(pos, float).reshape(-1, 2)]
    if segments is not None and len(segments):
        pts.append(np.asarray(segments, float).reshape(-1, 2))
    p = np.concatenate(pts)
    r = float(np.max(radius)) if len(np.atleast_1d(radius)) else 0.0
    lo, hi = p.min(axis=0) - r, p.max(axis=0) + r
    span = np.maximum(hi - lo, 1e-6)
    lo, hi = lo - pad * span, hi + pad * span
    return (lo[0], hi[0], lo[1], hi[1])


def stone_frame(path, state: dict, *, time: float | None = None, quantity: str = "speed", segments=None,
                view=None, width_px: int = 960, title: str = "", initial_pos=None, clim=None, extra_label=""):
    """Render the stones of ``state`` (as returned by ``StoneModel.state()``) to a PNG."""
    view = view or auto_view(state["pos"], state["radius"], segments)
    fr = Frame(view, width_px=width_px, title=title, colorbar=quantity != "none")
    fr.stones(state["pos"], state["radius"], stone_color(quantity, state, initial_pos),
              label=COLOR_LABELS.get(quantity, quantity), clim=clim)
    if segments is not None:
        fr.walls(segments)
    text = f"t = {time:.3f} s" if time is not None else ""
    if extra_label:
        text = f"{text}   {extra_label}" if text else extra_label
    if text:
        fr.label(text)
    return fr.save(path)
