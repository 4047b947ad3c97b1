"""One HDF5 file per run, written as the run goes and flushed after every write.

Layout (all SI; every dataset carries a ``units`` attribute):

    /                   attrs: format, status (see STATUSES), message
    /provenance         attrs: case text, resolved options, versions, arch, precision, seed, command
    /<group>/time       [S] s        extendable time axis of a record (e.g. /stones/snapshots)
    /<group>/<name>     [S, ...]     extendable along the first axis, one row per time
    /<group>/...        fixed arrays (e.g. /stones/radius) written once

A crash leaves every row written so far readable (the file is flushed after each append).
"""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from ..errors import InputFileError
from .checkpoint import FORMAT as CHECKPOINT_FORMAT, _refuse_unopenable

FORMAT = "tisim-results-1"
# "running" while written (or when the writer died without closing it), then how the run ended
STATUSES = ("running", "finished", "interrupted", "stopped", "failed")


class ResultsWriter:
    """Append-as-you-go HDF5 writer.  ``mode="a"`` continues an existing file (restart)."""

    def __init__(self, path, mode: str = "w"):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.f = h5py.File(self.path, mode)
        if mode == "w":
            self.f.attrs["format"] = FORMAT
            self.f.attrs["status"] = "running"
        self.f.flush()

    # -------------------------------------------------------------- metadata
    def set_attrs(self, path: str = "/", **attrs):
        obj = self.f.require_group(path) if path != "/" else self.f
        for k, v in attrs.items():
            if isinstance(v, (dict, list, tuple)) and not isinstance(v, np.ndarray):
                v = json.dumps(v)
            obj.attrs[k] = v
        self.f.flush()

    def write_array(self, path: str, data, units: str = "", **attrs):
        """A fixed array (replaced if present)."""
        if path in self.f:
            del self.f[path]
        d = self.f.create_dataset(path, data=np.asarray(data))
        d.attrs["units"] = units
        for k, v in attrs.items():
            d.attrs[k] = v
        self.f.flush()

    # -------------------------------------------------------------- records
    def append(self, group: str, time: float, units: dict | None = None, **arrays):
        """Append one row at ``time`` [s] to each array of ``group`` (created on first use)."""
        g = self.f.require_group(group)
        units = units or {}
        items = {"time": np.asarray(time, dtype=np.float64)}
        items.update({k: np.asarray(v) for k, v in arrays.items()})
        for name, value in items.items():
            if name not in g:
                chunk_rows = max(1, min(64, int(2 ** 20 // max(value.nbytes, 1))))
                g.create_dataset(name, shape=(0,) + value.shape, maxshape=(None,) + value.shape,
                                 dtype=value.dtype, chunks=(chunk_rows,) + value.shape,
                                 compression="gzip" if value.size > 64 else None)
                g[name].attrs["units"] = "s" if name == "time" else units.get(name, "")
            ds = g[name]
            if ds.shape[1:] != value.shape:
                raise ValueError(f"results: {group}/{name} has rows of shape {ds.shape[1:]}, got {value.shape}")
            k = ds.shape[0]
            ds.resize(k + 1, axis=0)
            ds[k] = value
        self.f.flush()

    def append_many(self, group: str, times, units: dict | None = None, **arrays):
        """Append several rows at once (times [R], each array [R, ...])."""
        g = self.f.require_group(group)
        units = units or {}
        items = {"time": np.asarray(times, dtype=np.float64)}
        items.update({k: np.asarray(v) for k, v in arrays.items()})
        rows = len(items["time"])
        if rows == 0:
            return
        for name, value in items.items():
            if name not in g:
                row_shape = value.shape[1:]
                g.create_dataset(name, shape=(0,) + row_shape, maxshape=(None,) + row_shape, dtype=value.dtype,
                                 chunks=(max(1, min(4096, int(2 ** 20 // max(value[0].nbytes, 1)))),) + row_shape)
                g[name].attrs["units"] = "s" if name == "time" else units.get(name, "")
            ds = g[name]
            k = ds.shape[0]
            ds.resize(k + rows, axis=0)
            ds[k:] = value
        self.f.flush()

    def truncate_after(self, time: float, eps: float = 1e-9):
        """Drop rows later than ``time`` in every record (used when restarting from a checkpoint)."""
        def visit(name, obj):
            if isinstance(obj, h5py.Group) and "time" in obj:
                t = obj["time"][...]
                keep = int(np.searchsorted(t, time + eps, side="right"))
                for ds in obj.values():
                    if isinstance(ds, h5py.Dataset) and ds.maxshape and ds.maxshape[0] is None:
                        ds.resize(min(keep, ds.shape[0]), axis=0)
        self.f.visititems(visit)
        self.f.flush()

    def close(self, status: str | None = None, message: str = ""):
        if self.f.id.valid:
            if status is not None:
                self.f.attrs["status"] = status
                self.f.attrs["message"] = message
            self.f.flush()
            self.f.close()


class Results:
    """Read access to a results file (see the module docstring for the layout).

    Use :func:`open_results`, which refuses what is not a tisim result; ``Results(path)`` opens
    any HDF5 file."""

    def __init__(self, path):
        self.path = Path(path)
        self.f = h5py.File(self.path, "r")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.f.close()

    @property
    def status(self) -> str:
        """How the run ended: one of STATUSES ("running" also for a run that died unclosed)."""
        return _text(self.f.attrs.get("status", "unknown"))

    @property
    def message(self) -> str:
        return _text(self.f.attrs.get("message", ""))

    @property
    def provenance(self) -> dict:
        g = self.f.get("provenance")
        return {} if g is None else {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}

    @property
    def case_text(self) -> str:
        return str(self.provenance.get("case_text", ""))

    def attrs(self, path: str = "/") -> dict:
        return dict(self.f[path].attrs)

    def __contains__(self, path):
        return path in self.f

    def __getitem__(self, path):
        return self.f[path]

    def read(self, path: str, index=Ellipsis):
        """``self[path][index]`` as numpy; a read that fails (a damaged file) raises
        :class:`~tisim.errors.InputFileError` naming the file and the dataset."""
        try:
            return self.f[path][index]
        except Exception as exc:  # noqa: BLE001 - OSError, KeyError, ... from a damaged or incomplete file
            raise InputFileError(self.path, f"is damaged or incomplete: reading /{path.lstrip('/')} failed "
                                            f"({_one_line(exc)})") from None

    def times(self, group: str) -> np.ndarray:
        return self.f[group]["time"][...]

    def series(self, group: str) -> dict:
        """Every extendable dataset of a record as a numpy array."""
        return {k: v[...] for k, v in self.f[group].items() if isinstance(v, h5py.Dataset)}

    def row(self, group: str, k: int) -> dict:
        """Row ``k`` of every dataset in a record (negative k counts from the end)."""
        return {name: ds[k] for name, ds in self.f[group].items()
                if isinstance(ds, h5py.Dataset) and ds.maxshape and ds.maxshape[0] is None}


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


def open_results(path) -> Results:
    """Open a results file written by a tisim run (read-only).

    Raises :class:`~tisim.errors.InputFileError` (one line naming the file) for a path that is
    missing, a folder, a TOML case file, not HDF5, truncated, locked by a writer, a tisim
    checkpoint, or an HDF5 file of something else.  Any status opens (a run that failed,
    stopped or was interrupted keeps what it wrote)."""
    path = Path(path)
    try:
        res = Results(path)
    except Exception as exc:  # noqa: BLE001 - OSError mostly; any failure to open is a bad file
        _refuse_unopenable(path, exc, "result", "result.h5")
    try:
        fmt = res.f.attrs.get("format")
    except Exception as exc:  # noqa: BLE001 - a damaged superblock or root
        res.close()
        raise InputFileError(path, f"is truncated or damaged: its attributes cannot be read "
                                   f"({_one_line(exc)})") from None
    fmt = _text(fmt) if fmt is not None else None
    if fmt == FORMAT:
        return res
    res.close()
    if fmt == CHECKPOINT_FORMAT:
        raise InputFileError(path, "is a tisim checkpoint, not a result; the run's result is the result.h5 "
                                   "beside it (a checkpoint continues a run: tisim run --restart)")
    raise InputFileError(path, f"is an HDF5 file but not a tisim result (format {fmt!r}, expected {FORMAT!r})")
