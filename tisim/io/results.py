"""One HDF5 file per run, written as the run goes and flushed after every write.

Layout (all SI; every dataset carries a ``units`` attribute):

    /                   attrs: format, status (see STATUSES), message
    /provenance         attrs: case text, resolved options, versions, arch, precision, seed, command
    /<group>/time       [S] s        extendable time axis of a record (e.g. /stones/snapshots)
    /<group>/<name>     [S, ...]     extendable along the first axis, one row per time
    /<group>/...        fixed arrays (e.g. /stones/radius) written once

Dimensions (xarray, netCDF readers): every dataset names its axes in a ``dims`` attribute (a
JSON list; a record's first axis is ``time``) and may carry a CF-style ``long_name``.  The
coordinate arrays (a record's ``time``, the flume's ``xc``, ``zc``, ``xf``, ``zf``, the
section's ``x``) are HDF5 dimension scales, named by their dimension (attribute ``dimension``),
and the axes of the other datasets are attached to them, so netCDF readers (h5netcdf) see
the coordinates; :meth:`Results.to_xarray` builds an ``xarray.Dataset`` of one group.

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
        self._coords = coordinate_paths(self.f)  # dimension name -> path of its coordinate array
        self.f.flush()

    # -------------------------------------------------------------- metadata
    def set_attrs(self, path: str = "/", **attrs):
        obj = self.f.require_group(path) if path != "/" else self.f
        for k, v in attrs.items():
            if isinstance(v, (dict, list, tuple)) and not isinstance(v, np.ndarray):
                v = json.dumps(v)
            obj.attrs[k] = v
        self.f.flush()

    def write_array(self, path: str, data, units: str = "", dims=None, long_name: str | None = None, **attrs):
        """A fixed array (replaced if present); ``dims`` names its axes (default name_dim0, ...)."""
        if path in self.f:
            del self.f[path]
        data = np.asarray(data)
        d = self.f.create_dataset(path, data=data)
        d.attrs["units"] = units
        _name_axes(d, dims, long_name)
        for k, v in attrs.items():
            d.attrs[k] = v
        self._attach(d)
        self.f.flush()

    def coordinate(self, path: str, data, units: str, dim: str, long_name: str):
        """A coordinate array: a 1-D dimension scale of dimension ``dim`` that later datasets with
        an axis ``dim`` are attached to."""
        self.write_array(path, data, units, dims=(dim,), long_name=long_name, dimension=dim)
        d = self.f[path]
        d.make_scale(dim)
        self._coords[dim] = d.name
        self.f.flush()

    def _attach(self, ds):
        """Attach the axes of ``ds`` to the coordinate arrays of their dimensions, where there are."""
        if "dimension" in ds.attrs:
            return
        for k, dim in enumerate(json.loads(ds.attrs["dims"])):
            path = self._coords.get(dim)
            if path is not None and self.f[path].shape[0] == ds.shape[k]:
                ds.dims[k].attach_scale(self.f[path])

    # -------------------------------------------------------------- records
    def _record_dataset(self, g, name, row_shape, dtype, chunk_rows, compression, units, dims, long_names,
                        time_units, time_long_name):
        """Create the extendable dataset ``name`` of record group ``g`` with its names and scales."""
        ds = g.create_dataset(name, shape=(0,) + row_shape, maxshape=(None,) + row_shape, dtype=dtype,
                              chunks=(chunk_rows,) + row_shape, compression=compression)
        if name == "time":
            ds.attrs["units"] = time_units
            _name_axes(ds, None, time_long_name, record=False, default=("time",))
            ds.attrs["dimension"] = "time"
            ds.make_scale("time")
        else:
            ds.attrs["units"] = units.get(name, "")
            _name_axes(ds, (dims or {}).get(name), (long_names or {}).get(name), record=True)
            ds.dims[0].attach_scale(g["time"])
            self._attach(ds)  # the row axes ("time" has no coordinate array there)
        return ds

    def append(self, group: str, time: float, units: dict | None = None, dims: dict | None = None,
               long_names: dict | None = None, time_units: str = "s", time_long_name: str = "time", **arrays):
        """Append one row at ``time`` to each array of ``group`` (created on first use).  ``dims``
        names the axes of a row per array (the first axis is ``time``); ``time_units`` and
        ``time_long_name`` describe the time axis (a record over wave periods says so)."""
        g = self.f.require_group(group)
        units = units or {}
        items = {"time": np.asarray(time, dtype=np.float64)}
        items.update({k: np.asarray(v) for k, v in arrays.items()})
        for name, value in items.items():
            if name not in g:
                chunk_rows = max(1, min(64, int(2 ** 20 // max(value.nbytes, 1))))
                self._record_dataset(g, name, value.shape, value.dtype, chunk_rows,
                                     "gzip" if value.size > 64 else None, units, dims, long_names, time_units,
                                     time_long_name)
            ds = g[name]
            if ds.shape[1:] != value.shape:
                raise ValueError(f"results: {group}/{name} has rows of shape {ds.shape[1:]}, got {value.shape}")
            k = ds.shape[0]
            ds.resize(k + 1, axis=0)
            ds[k] = value
        self.f.flush()

    def append_many(self, group: str, times, units: dict | None = None, dims: dict | None = None,
                    long_names: dict | None = None, **arrays):
        """Append several rows at once (times [R] s, each array [R, ...])."""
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
                self._record_dataset(g, name, row_shape, value.dtype,
                                     max(1, min(4096, int(2 ** 20 // max(value[0].nbytes, 1)))), None, units, dims,
                                     long_names, "s", "time")
            ds = g[name]
            k = ds.shape[0]
            ds.resize(k + rows, axis=0)
            ds[k:] = value
        self.f.flush()

    def append_log(self, time: float, message: str):
        """One line of the run's log into the ``/log`` record: ``time`` (simulated, s) and
        ``message`` (UTF-8 text).  A restart appends to it; nothing in it is ever dropped."""
        g = self.f.require_group("log")
        if "message" not in g:
            self._record_dataset(g, "time", (), np.float64, 256, None, {}, None, None, "s", "simulated time")
            self._record_dataset(g, "message", (), h5py.string_dtype(), 256, None, {}, None,
                                 {"message": "log line"}, "s", "")
        for name, value in (("time", float(time)), ("message", str(message))):
            ds = g[name]
            k = ds.shape[0]
            ds.resize(k + 1, axis=0)
            ds[k] = value
        self.f.flush()

    def truncate_after(self, time: float, eps: float = 1e-9):
        """Drop rows later than ``time`` in every record but the log (used when restarting from a
        checkpoint: the log keeps what the interrupted run said)."""
        def visit(name, obj):
            if name == "log":
                return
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

    def to_xarray(self, group: str):
        """The datasets of ``group`` as an ``xarray.Dataset`` with named dimensions: a record's
        ``time`` and the coordinate arrays its axes name (the flume's cell centres and faces,
        the section's x, wherever in the file they are) as coordinates, ``units`` and
        ``long_name`` as attributes, the group's attributes on the Dataset.  Sub-groups are not
        included (open them by their own path).  Needs xarray (``pip install tisim[xarray]``)."""
        try:
            import xarray as xr
        except ImportError as e:  # pragma: no cover - the test extra has it
            raise ImportError("Results.to_xarray needs xarray: pip install xarray (or tisim[xarray])") from e
        g = self.f[group]
        coords_at = coordinate_paths(self.f)
        data, coords = {}, {}
        for name, ds in g.items():
            if not isinstance(ds, h5py.Dataset):
                continue
            if "dims" in ds.attrs:
                dims = json.loads(ds.attrs["dims"])
            else:  # a dataset written without names (by hand, or by an older tisim)
                record = bool(ds.maxshape and ds.maxshape[0] is None and name != "time")
                dims = ["time"] * record + [f"{name}_dim{k}" for k in range(ds.ndim - record)]
            attrs = {k: _attr(v) for k, v in ds.attrs.items() if k not in ("dims", "DIMENSION_LIST", "CLASS",
                                                                            "NAME", "REFERENCE_LIST")}
            var = xr.Variable(dims, ds[...], attrs=attrs)
            if "dimension" in ds.attrs and len(dims) == 1:
                coords[dims[0]] = var
            else:
                data[name] = var
        used = {d for v in data.values() for d in v.dims}
        for dim in sorted(used - set(coords)):
            if dim in coords_at:
                c = self.f[coords_at[dim]]
                coords[dim] = xr.Variable((dim,), c[...], attrs={k: _attr(v) for k, v in c.attrs.items()
                                                               if k in ("units", "long_name", "note")})
        gattrs = {k: _attr(v) for k, v in g.attrs.items()}
        return xr.Dataset(data, coords=coords, attrs=gattrs)

    def row(self, group: str, k: int) -> dict:
        """Row ``k`` of every dataset in a record (negative k counts from the end)."""
        return {name: ds[k] for name, ds in self.f[group].items()
                if isinstance(ds, h5py.Dataset) and ds.maxshape and ds.maxshape[0] is None}


def _name_axes(ds, dims, long_name, record: bool = False, default=None):
    """The ``dims`` attribute (axis names; a record's first is ``time``) and ``long_name``."""
    n = ds.ndim - (1 if record else 0)
    if dims is None:
        dims = default if default is not None else tuple(f"{ds.name.rsplit('/', 1)[-1]}_dim{k}" for k in range(n))
    dims = tuple(dims)
    if len(dims) != n:
        raise ValueError(f"results: {ds.name} has {n} axes, dims names {len(dims)}: {dims}")
    ds.attrs["dims"] = json.dumps((["time"] if record else []) + list(dims))
    if long_name:
        ds.attrs["long_name"] = long_name


def coordinate_paths(f) -> dict:
    """Dimension name -> path of its coordinate array (datasets with a ``dimension`` attribute,
    a record's ``time`` excepted: each record has its own)."""
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and "dimension" in obj.attrs and obj.attrs["dimension"] != "time":
            out[str(obj.attrs["dimension"])] = "/" + name
    f.visititems(visit)
    return out


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _attr(v):
    """An HDF5 attribute as a plain Python / numpy value (bytes decoded)."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "SO":
        return [x.decode() if isinstance(x, bytes) else x for x in v.tolist()]
    return v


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
