"""Checkpoints: the full state of every model plus clock, schedules and RNG, in one HDF5 file.

Written to ``<path>.tmp`` and renamed, so a crash while writing never destroys the previous
checkpoint.  Layout: ``/models/<name>/arrays/*`` (datasets), ``/models/<name>`` attrs
(scalars, RNG state as JSON), ``/`` attrs (format, case text, simulation state as JSON, the
caller's extra attributes, and ``checksum``).

``checksum`` is the last thing written: the SHA-256 of every attribute and every dataset (its
path, dtype, shape and bytes), object by object in sorted order (see :func:`_digest`).  A
checkpoint is verified before anything in it is used, so a truncated, damaged or edited file is
refused (:class:`~tisim.errors.InputFileError`) instead of restarting a run from wrong state.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import h5py
import numpy as np

from ..errors import InputFileError

FORMAT = "tisim-checkpoint-1"
RESULTS_FORMAT = "tisim-results-1"  # tisim.io.results.FORMAT (not imported: no cycle, no h5 writer)
# root attributes of the layout; the caller's extra attributes are every other one
_RESERVED = ("format", "case_text", "simulation", "checksum", "json_attrs")
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"

DAMAGED = ("its contents do not match the checksum written with it: the file was changed or damaged "
           "after it was written; use another checkpoint (checkpoint_stage<k>.h5) or rerun")


# --------------------------------------------------------------------------- checksum
def _chunk(h, tag: str, data: bytes):
    """A tagged, length-prefixed piece: no two different sequences of pieces hash alike."""
    h.update(tag.encode())
    h.update(len(data).to_bytes(8, "little"))
    h.update(data)


def _value_bytes(v) -> bytes:
    """An attribute or dataset value as bytes, with its type: str, bytes, or dtype + shape + data."""
    if isinstance(v, str):
        return b"s" + v.encode("utf-8", "surrogatepass")
    if isinstance(v, bytes):
        return b"b" + v
    a = np.asarray(v)
    if a.dtype.kind == "O":  # variable-length strings
        return b"o" + repr([x.decode() if isinstance(x, bytes) else x for x in a.ravel().tolist()]).encode() \
            + repr(a.shape).encode()
    a = np.ascontiguousarray(a)
    return b"n" + a.dtype.str.encode() + repr(a.shape).encode() + b":" + a.tobytes()


def _digest(f: h5py.File, collect: dict | None = None) -> str:
    """SHA-256 (hex) over the whole file but the root ``checksum``: each group and dataset by
    path in sorted order (so: root attributes, then model by model), its attributes sorted by
    name, a dataset's dtype, shape and bytes.  ``collect`` (a dict) receives every dataset read,
    by path, so that loading reads the arrays once."""
    h = hashlib.sha256()

    def walk(obj, path: str):
        _chunk(h, "path", path.encode())
        for k in sorted(obj.attrs.keys()):
            if path == "/" and k == "checksum":
                continue
            _chunk(h, "attr", k.encode())
            _chunk(h, "value", _value_bytes(obj.attrs[k]))
        if isinstance(obj, h5py.Dataset):
            data = obj[...]
            _chunk(h, "data", _value_bytes(data))
            if collect is not None:
                collect[path] = data
            return
        for k in sorted(obj.keys()):
            walk(obj[k], f"{path.rstrip('/')}/{k}")

    walk(f, "/")
    return h.hexdigest()


# --------------------------------------------------------------------------- writing
def save_checkpoint(path, models: dict, sim_state: dict, case_text: str = "", **attrs) -> Path:
    """Write a checkpoint (``<path>.tmp`` renamed to ``path``).  ``attrs``: extra root attributes
    (str, int, float, bool, or a list/dict stored as JSON), returned by :func:`load_checkpoint`
    in ``out["attrs"]``."""
    bad = [k for k in attrs if k in _RESERVED]
    if bad:
        raise TypeError(f"save_checkpoint: {', '.join(bad)} is a name of the checkpoint layout, not an extra attribute")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    as_json = sorted(k for k, v in attrs.items() if isinstance(v, (dict, list, tuple)) or v is None)
    with h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["case_text"] = case_text
        f.attrs["simulation"] = json.dumps(sim_state)
        f.attrs["json_attrs"] = json.dumps(as_json)
        for k, v in attrs.items():
            f.attrs[k] = json.dumps(v) if k in as_json else v
        for name, sd in models.items():
            g = f.create_group(f"models/{name}")
            for k, v in sd["arrays"].items():
                g.create_dataset(f"arrays/{k}", data=np.asarray(v))
            g.attrs["scalars"] = json.dumps(sd["scalars"])
            g.attrs["rng"] = json.dumps(sd.get("rng"))
        f.flush()
        f.attrs["checksum"] = _digest(f)  # last: over what the file holds, read back
    os.replace(tmp, path)
    return path


# --------------------------------------------------------------------------- reading
def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


def _looks_like_toml(path: Path) -> bool:
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
        text = head.decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    return bool(lines) and (lines[0].startswith("[") or "=" in lines[0])


_ADVICE = {"checkpoint": "use another checkpoint (checkpoint_stage<k>.h5) or rerun",
           "result": "rerun the case to write it again"}


def _refuse_unopenable(path: Path, exc: BaseException, what: str, beside: str):
    """The InputFileError for a file h5py cannot open: missing, a folder, text, TOML, not HDF5,
    truncated or damaged, or locked by a writer."""
    if not path.exists():
        raise InputFileError(path, f"no such {what} file") from None
    if path.is_dir():
        hint = f"; the run's {what} is {path / beside}" if (path / beside).is_file() else ""
        raise InputFileError(path, f"is a folder, not a {what} file{hint}") from None
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError as e:
        raise InputFileError(path, f"cannot be read ({e.strerror or e})") from None
    if path.suffix.lower() == ".toml" or _looks_like_toml(path):
        raise InputFileError(path, f"is a TOML case file, not a {what} (a run writes its {what} as {beside} in "
                                   "its output folder)") from None
    reason = _one_line(exc)
    if "unable to lock" in reason.lower():
        raise InputFileError(path, f"is open for writing by another process (a run still going?); "
                                   f"try again when it has finished ({reason})") from None
    if head != _HDF5_SIGNATURE and not h5py.is_hdf5(path):
        raise InputFileError(path, f"is not an HDF5 file, so not a tisim {what}") from None
    m = re.search(r"truncated file: eof = (\d+).*stored_eof = (\d+)", reason)
    if m:
        raise InputFileError(path, f"is truncated: {m.group(1)} of its {m.group(2)} bytes are there (the writing "
                                   f"or a copy stopped early); {_ADVICE[what]}") from None
    raise InputFileError(path, f"is damaged: HDF5 cannot open it ({reason}); {_ADVICE[what]}") from None


def _open(path: Path) -> h5py.File:
    try:
        return h5py.File(path, "r")
    except Exception as exc:  # noqa: BLE001 - OSError mostly; any failure to open is a bad file
        _refuse_unopenable(path, exc, "checkpoint", "checkpoint.h5")


def _check(path: Path, f: h5py.File, collect: dict | None = None):
    """Refuse a file that is no tisim checkpoint or does not match its checksum."""
    try:
        fmt = f.attrs.get("format")
        fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
        if fmt == RESULTS_FORMAT:
            raise InputFileError(path, "is a tisim result (result.h5), not a checkpoint; continue a run with "
                                       "the checkpoint.h5 beside it")
        if fmt != FORMAT:
            raise InputFileError(path, f"is an HDF5 file but not a tisim checkpoint (format {fmt!r}, "
                                       f"expected {FORMAT!r})")
        stored = f.attrs.get("checksum")
        if stored is None:
            raise InputFileError(path, "has no checksum (written by an older tisim, or its writing did not finish), "
                                       "so it cannot be verified; rerun, or use a checkpoint written with a checksum")
        actual = _digest(f, collect)
    except InputFileError:
        raise
    except Exception as exc:  # noqa: BLE001 - a read that fails in a damaged file (OSError, KeyError, ...)
        raise InputFileError(path, f"is truncated or damaged: reading it failed ({_one_line(exc)}); use another "
                                   "checkpoint (checkpoint_stage<k>.h5) or rerun") from None
    if str(stored) != actual:
        raise InputFileError(path, DAMAGED)


def _header(path: Path, f: h5py.File) -> dict:
    """Case text, simulation state and extra attributes of a verified checkpoint."""
    try:
        root = dict(f.attrs)
        as_json = set(json.loads(root.get("json_attrs", "[]")))
        attrs = {}
        for k, v in root.items():
            if k in _RESERVED:
                continue
            if isinstance(v, np.generic):
                v = v.item()
            attrs[k] = json.loads(v) if k in as_json else v
        return dict(format=FORMAT, case_text=str(root["case_text"]), simulation=json.loads(root["simulation"]),
                    checksum=str(root["checksum"]), attrs=attrs)
    except Exception as exc:  # noqa: BLE001 - verified, yet not the layout: written by something else
        raise InputFileError(path, f"is not a complete tisim checkpoint ({_one_line(exc)})") from None


def verify_checkpoint(path) -> dict:
    """Check that ``path`` is a tisim checkpoint whose contents match its checksum, without
    keeping its arrays.  Returns ``{'case_text', 'simulation', 'attrs', 'checksum', 'format'}``;
    raises :class:`~tisim.errors.InputFileError` (one line naming the file) otherwise."""
    path = Path(path)
    f = _open(path)
    with f:
        _check(path, f)
        return _header(path, f)


def load_checkpoint(path) -> dict:
    """{'case_text', 'simulation', 'attrs', 'checksum', 'format', 'models': {name: state_dict}},
    after verifying the file (:func:`verify_checkpoint`); the arrays are read once."""
    path = Path(path)
    f = _open(path)
    with f:
        data: dict = {}
        _check(path, f, collect=data)
        out = _header(path, f)
        out["models"] = {}
        try:
            for name, g in f["models"].items():
                prefix = f"/models/{name}/arrays/"
                arrays = {p[len(prefix):]: v for p, v in data.items() if p.startswith(prefix)}
                out["models"][name] = dict(arrays=arrays, scalars=json.loads(g.attrs["scalars"]),
                                           rng=json.loads(g.attrs["rng"]))
        except Exception as exc:  # noqa: BLE001 - verified, yet not the layout
            raise InputFileError(path, f"is not a complete tisim checkpoint ({_one_line(exc)})") from None
    return out
