"""A result folder belongs to one run of one case.

``claim_output_folder`` is called before anything is allocated: it refuses an ``--out`` that is
a file, lies under a file or cannot be written, and a folder that already holds a result
(unless ``overwrite``).  ``clear_previous_run`` removes what a previous run wrote there (only
tisim's own files), once the new run is about to write.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import h5py

from ..errors import InputError

OWN_FILES = ("result.h5", "calibration.json", "checkpoint.h5", "checkpoint.h5.tmp", "animation.gif", "animation.mp4", "profiles.png",
             "x_e.png", "evolution.gif", "porosity.png", "gauges.png")
OWN_GLOBS = ("checkpoint_stage*.h5", "fig5_stage*.png", "frames/frame_*.png")


def _result_summary(path: Path) -> str:
    try:
        with h5py.File(path, "r") as f:
            prov = f.get("provenance")
            name = str(f.attrs.get("name", "")) or (str(prov.attrs.get("case_name", "")) if prov is not None else "")
            t = f.attrs.get("time_reached", None)
            parts = [f"status {f.attrs.get('status', 'unknown')}"]
            if name:
                parts.append(f"case {name}")
            if t is not None:
                parts.append(f"t = {float(t):.4g} s")
            return ", ".join(parts)
    except OSError:
        return "unreadable"


def check_writable(out) -> Path:
    """Refuse an output folder that is a file, lies under a file or cannot be written."""
    out = Path(out)
    for parent in [out, *out.parents]:
        if parent.exists() and not parent.is_dir():
            what = "is a file" if parent == out else f"lies under {parent}, which is a file"
            raise InputError(f"--out {out}: {what}; give a folder")
        if parent.exists():
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out, prefix=".tisim-write-test")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write there ({exc.strerror or exc})") from None
    return out


def claim_output_folder(out, overwrite: bool = False, restart: bool = False) -> Path:
    """Check ``out`` before a new run (``restart=False``) or a continued one."""
    out = check_writable(out)
    result = out / "result.h5"
    if not restart and result.exists() and not overwrite:
        raise InputError(f"--out {out}: the folder already holds a result ({_result_summary(result)}); choose another "
                         f"--out, continue it with `tisim run --restart {out / 'checkpoint.h5'}`, or replace it with "
                         f"--overwrite")
    if not restart and result.exists() and overwrite:
        from .results import open_results

        with open_results(result) as res:  # a damaged or foreign result.h5, or one a run still writes: refused
            status = res.status
        if status == "running":
            raise InputError(f"--out {out}: its result.h5 says status running (a run still going, or one killed "
                             "without a word); --overwrite will not replace it: stop that run, or remove the file "
                             "yourself if it is dead")
    return out


def clear_previous_run(out: Path):
    """Remove what an earlier run wrote into ``out`` (its result, checkpoints, frames, figures:
    tisim's own file names only; anything else in the folder stays)."""
    for name in OWN_FILES:
        p = out / name
        if p.is_file():
            p.unlink()
    for pattern in OWN_GLOBS:
        for p in out.glob(pattern):
            if p.is_file():
                p.unlink()
    frames = out / "frames"
    if frames.is_dir() and not any(frames.iterdir()):
        frames.rmdir()
