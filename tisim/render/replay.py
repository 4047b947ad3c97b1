"""``tisim render RESULT.h5``: frames and an animation again from a results file."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io.results import open_results
from .animation import write_animation
from .frames import auto_view, stone_frame


def render_results(result, out=None, every: int = 1, quantity: str | None = None) -> Path:
    result = Path(result)
    out = Path(out) if out else result.parent / "replay"
    out.mkdir(parents=True, exist_ok=True)
    with open_results(result) as res:
        if "stones/snapshots" not in res:
            raise ValueError(f"{result} holds no stone snapshots to render")
        radius = res["stones/radius"][...]
        fixed = res["stones/fixed"][...]
        walls = res["stones/walls"][...]
        init = res["stones/initial_pos"][...]
        snaps = res["stones/snapshots"]
        times = snaps["time"][...]
        opts = json.loads(res.provenance.get("case_resolved", "{}")).get("output", {})
        q = quantity or opts.get("frame_color", "speed")
        view = tuple(opts["frame_view"]) if opts.get("frame_view") else auto_view(init, radius, walls)
        frames = []
        for k in range(0, len(times), max(1, every)):
            state = dict(pos=snaps["pos"][k], vel=snaps["vel"][k], omega=snaps["omega"][k],
                         theta=snaps["theta"][k], radius=radius, fixed=fixed)
            frames.append(stone_frame(out / f"frame_{k:05d}.png", state, time=float(times[k]), quantity=q,
                                      segments=walls, view=view, initial_pos=init))
        anim = opts.get("animation", "gif")
        if anim != "none" and len(frames) > 1:
            write_animation(frames, out / f"animation.{anim}")
    return out
