"""Plots written by runs: gauge records eta(t)."""
from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def gauge_plot(results, path, names=None, title: str = "") -> Path | None:
    """eta(t) of every gauge and u, w (t) of every point probe (or of ``names``), a panel each; SI units."""
    if "flume/probes" not in results:
        return None
    names = names or list(results["flume/probes"].keys())
    if not names:
        return None
    fig = Figure(figsize=(9.6, 1.8 * len(names) + 0.6), dpi=100)
    FigureCanvasAgg(fig)
    for j, name in enumerate(names):
        s = results.series(f"flume/probes/{name}")
        ax = fig.add_subplot(len(names), 1, j + 1)
        if results[f"flume/probes/{name}"].attrs.get("kind", "gauge") == "point":
            ax.plot(s["time"], s["u"], lw=0.8, label="u")
            ax.plot(s["time"], s["w"], lw=0.8, label="w")
            ax.set_ylabel("u, w (m/s)")
            ax.legend(fontsize=8, loc="upper left")
        else:
            ax.plot(s["time"], s["eta"], lw=0.8)
            ax.set_ylabel("eta (m)")
        ax.set_title(name, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
        if j == len(names) - 1:
            ax.set_xlabel("t (s)")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    return path
