"""``tisim render RESULT.h5``: frames and an animation again from a results file."""
from __future__ import annotations

import json
from pathlib import Path


from ..io.results import open_results
from .animation import write_animation
from .frames import auto_view, stone_frame


def render_results(result, out=None, every: int = 1, quantity: str | None = None) -> Path:
    """Frames (and the case's animation) from the snapshots of a results file, into ``out``
    (default: ``replay/`` beside the file)."""
    result = Path(result)
    out = Path(out) if out else result.parent / "replay"
    out.mkdir(parents=True, exist_ok=True)
    with open_results(result) as res:
        if res.attrs().get("kind") == "staggered_coupling":
            from .coupled import render_coupled

            return render_coupled(result, out)
        if "flume/snapshots" in res:
            return _render_flume(res, out, every, quantity)
        if "stones/snapshots" not in res:
            raise ValueError(f"{result} holds no stone or flume snapshots to render")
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


def _render_flume(res, out: Path, every: int, quantity: str | None) -> Path:
    from ..case import load_case
    from ..flume.geometry import build_porosity
    from .model_frames import flume_frame
    from ..grid import Grid

    case = load_case(res.case_text)
    fo = case.options.flume
    grid = Grid.covering(fo.x, fo.z, fo.dx, fo.dz)
    porosity = build_porosity(grid, fo)
    view = tuple(case.options.output.frame_view) if case.options.output.frame_view else (grid.x0, grid.x1, grid.z0, grid.z1)
    snaps = res["flume/snapshots"]
    times = snaps["time"][...]
    frames = []
    for k in range(0, len(times), max(1, every)):
        fields = {name: snaps[name][k].astype(float) for name in ("F", "p", "u", "w")}
        fr = flume_frame(fields, grid, porosity, view, time=float(times[k]),
                         quantity=quantity or case.options.output.frame_field,
                         vectors=case.options.output.frame_vectors, options=fo, title=case.options.run.name,
                         exaggeration=case.options.output.frame_exaggeration)
        frames.append(fr.save(out / f"frame_{k:05d}.png"))
    anim = case.options.output.animation
    if anim != "none" and len(frames) > 1:
        write_animation(frames, out / f"animation.{anim}")
    return out
