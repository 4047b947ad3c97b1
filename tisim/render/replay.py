"""``tisim render RESULT.h5``: frames and an animation again from a results file.

Everything given is checked before anything is written: the results file (through
:func:`~tisim.io.results.open_results`), ``every`` and the colour quantity; a refusal is an
:class:`~tisim.errors.InputError` (one line) and leaves the output folder as it was.
"""
from __future__ import annotations

import dataclasses
import difflib
import json
import numbers
from pathlib import Path

from ..errors import InputError, InputFileError
from ..io.results import open_results
from .animation import write_animation
from .frames import auto_view, stone_frame


def frame_quantities(kind: str) -> tuple[str, ...]:
    """The quantities frames of a ``"stones"`` or ``"flume"`` result can be coloured by (the
    choices of ``output.frame_color`` and ``output.frame_field``)."""
    from ..options import OutputOptions

    name = {"stones": "frame_color", "flume": "frame_field"}[kind]
    return next(f.metadata["choices"] for f in dataclasses.fields(OutputOptions) if f.name == name)


def _check_quantity(quantity, kind: str):
    if quantity is None:
        return
    allowed = frame_quantities(kind)
    if quantity not in allowed:
        close = difflib.get_close_matches(str(quantity), allowed, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise InputError(f"--color: got {quantity!r}; a {kind} result's frames are coloured by one of "
                         f"{', '.join(map(repr, allowed))}{hint}")


def _check_every(every):
    if isinstance(every, bool) or not isinstance(every, numbers.Integral) or every < 1:
        raise InputError(f"--every: got {every!r}; expected an integer >= 1 (use every k-th snapshot)")


def render_results(result, out=None, every: int = 1, quantity: str | None = None) -> Path:
    """Frames (and the case's animation) from the snapshots of a results file, into ``out``
    (default: ``replay/`` beside the file).

    Raises :class:`~tisim.errors.InputFileError` for a results file that is missing, not a tisim
    result or damaged, or holds no snapshots; :class:`~tisim.errors.InputError` for ``every`` < 1
    or a ``quantity`` frames of the result cannot be coloured by (``--color``); in either case
    before anything is written."""
    _check_every(every)
    every = int(every)
    result = Path(result)
    out = Path(out) if out else result.parent / "replay"
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} is a file, not a folder")
    with open_results(result) as res:
        if res.attrs().get("kind") == "staggered_coupling":
            if quantity is not None:
                raise InputError(f"--color: got {quantity!r}; the figures of a coupled result have fixed colours "
                                 "(drop --color)")
            from .coupled import render_coupled

            out.mkdir(parents=True, exist_ok=True)
            return render_coupled(result, out)
        if "flume/snapshots" in res:
            _check_quantity(quantity, "flume")
            return _render_flume(res, result, out, every, quantity)
        if "stones/snapshots" not in res:
            raise InputFileError(result, "holds no stone or flume snapshots to render (the run wrote none: "
                                         "output.state_every sets how often it does)")
        _check_quantity(quantity, "stones")
        times = _times(res, result, "stones/snapshots")
        radius = res.read("stones/radius")
        fixed = res.read("stones/fixed")
        walls = res.read("stones/walls")
        init = res.read("stones/initial_pos")
        try:
            opts = json.loads(res.provenance.get("case_resolved", "{}")).get("output", {})
        except (ValueError, AttributeError, OSError) as exc:
            raise InputFileError(result, f"is damaged: its provenance/case_resolved cannot be read ({exc})") from None
        q = quantity or opts.get("frame_color", "speed")
        view = tuple(opts["frame_view"]) if opts.get("frame_view") else auto_view(init, radius, walls)
        out.mkdir(parents=True, exist_ok=True)
        frames = []
        for k in range(0, len(times), every):
            state = {name: res.read(f"stones/snapshots/{name}", k) for name in ("pos", "vel", "omega", "theta")}
            state.update(radius=radius, fixed=fixed)
            frames.append(stone_frame(out / f"frame_{k:05d}.png", state, time=float(times[k]), quantity=q,
                                      segments=walls, view=view, initial_pos=init))
        anim = opts.get("animation", "gif")
        if anim != "none" and len(frames) > 1:
            write_animation(frames, out / f"animation.{anim}")
    return out


def _times(res, result: Path, group: str):
    times = res.read(f"{group}/time")
    if len(times) == 0:
        raise InputFileError(result, f"holds no snapshots to render ({group} has no rows: the run ended before "
                                     "writing one)")
    return times


def _render_flume(res, result: Path, out: Path, every: int, quantity: str | None) -> Path:
    from ..case import load_case
    from ..flume.geometry import build_porosity
    from .model_frames import flume_frame
    from ..grid import Grid

    times = _times(res, result, "flume/snapshots")
    try:
        case = load_case(res.case_text)
    except InputError as exc:
        raise InputFileError(result, "its case text (provenance/case_text) does not rebuild the flume: "
                                     + "; ".join(ln.strip(" -") for ln in str(exc).splitlines())) from None
    if case.options.flume is None:
        raise InputFileError(result, "holds flume snapshots, but its case text (provenance/case_text) has no [flume]")
    fo = case.options.flume
    grid = Grid.covering(fo.x, fo.z, fo.dx, fo.dz)
    porosity = build_porosity(grid, fo)
    view = tuple(case.options.output.frame_view) if case.options.output.frame_view else (grid.x0, grid.x1, grid.z0, grid.z1)
    out.mkdir(parents=True, exist_ok=True)
    frames = []
    for k in range(0, len(times), every):
        fields = {name: res.read(f"flume/snapshots/{name}", k).astype(float) for name in ("F", "p", "u", "w")}
        fr = flume_frame(fields, grid, porosity, view, time=float(times[k]),
                         quantity=quantity or case.options.output.frame_field,
                         vectors=case.options.output.frame_vectors, options=fo, title=case.options.run.name,
                         exaggeration=case.options.output.frame_exaggeration)
        frames.append(fr.save(out / f"frame_{k:05d}.png"))
    anim = case.options.output.animation
    if anim != "none" and len(frames) > 1:
        write_animation(frames, out / f"animation.{anim}")
    return out
