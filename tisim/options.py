"""Case files (TOML) <-> frozen, typed options, validated once before anything is allocated.

Every option is a field of a frozen dataclass declared with :func:`opt`, which carries its
unit, bounds, allowed choices and a one-line description.  :func:`parse` walks a TOML
table against such a dataclass and collects *every* problem (unknown key with the nearest
valid key, missing required key, wrong type, value out of range) into one
:class:`CaseError`.  Model packages declare their own sections (``tisim.dem.options``);
this module holds the mechanism and the run-level sections shared by all cases.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import os
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

import tomli_w

from .errors import InputError, InputFileError

REQUIRED = dataclasses.MISSING

Point = tuple[float, float]
Polyline = tuple[Point, ...]


class CaseError(InputError):
    """A case file with problems; ``problems`` lists one line per problem."""

    def __init__(self, problems: list[str], source: str = "case"):
        self.problems = list(problems)
        n = len(problems)
        head = f"{source} has {n} problem{'s' if n != 1 else ''}:"
        super().__init__(head + "".join(f"\n  - {p}" for p in problems))


def opt(default=REQUIRED, *, unit: str = "", doc: str = "", gt=None, ge=None, lt=None, le=None,
        choices: tuple | None = None, length: int | None = None, min_length: int | None = None):
    """Declare one option: default (or required), unit, bounds, choices, description."""
    meta = dict(unit=unit, doc=doc, gt=gt, ge=ge, lt=lt, le=le, choices=choices,
                length=length, min_length=min_length)
    if isinstance(default, (list, dict)):
        raise TypeError("use tuples for sequence defaults")
    if dataclasses.is_dataclass(default) and isinstance(default, type):
        return field(default_factory=default, metadata=meta)
    if default is REQUIRED:
        return field(metadata=meta)
    return field(default=default, metadata=meta)


def section(cls):
    """Declare a nested section that is always present (filled with defaults when absent)."""
    return field(default_factory=cls, metadata=dict(unit="", doc=cls.__doc__ or ""))


# --------------------------------------------------------------------------- parsing
def _unit(meta) -> str:
    return f" (unit: {meta['unit']})" if meta.get("unit") else ""


def _fmt(v) -> str:
    if isinstance(v, float):
        return repr(v)
    return repr(v)


def _tname(v) -> str:
    return {bool: "boolean", int: "integer", float: "number", str: "string", list: "array",
            dict: "table"}.get(type(v), type(v).__name__)


def _bounds_text(meta) -> str:
    parts = []
    for key, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if meta.get(key) is not None:
            parts.append(f"{sym} {meta[key]:g}")
    return " and ".join(parts)


def _check_bounds(path, value, meta, errors) -> None:
    for key, ok in (("gt", lambda a, b: a > b), ("ge", lambda a, b: a >= b),
                    ("lt", lambda a, b: a < b), ("le", lambda a, b: a <= b)):
        b = meta.get(key)
        if b is not None and not ok(value, b):
            errors.append(f"{path}: got {_fmt(value)}; must be {_bounds_text(meta)}{_unit(meta)}")
            return


def _is_optional(tp):
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return True, args[0]
    return False, tp


def _parse_value(path: str, value: Any, tp, meta: dict, errors: list[str]):
    """Convert one TOML value to ``tp``; append problems to ``errors``; return value or None."""
    optional, tp = _is_optional(tp)
    if optional and value is None:
        return None
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            errors.append(f"{path}: got {_fmt(value)} ({_tname(value)}); expected a table [{path}]")
            return None
        return parse(tp, value, path, errors)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            errors.append(f"{path}: got {_fmt(value)} ({_tname(value)}); expected a number{_unit(meta)}")
            return None
        value = float(value)
        if not math.isfinite(value):
            errors.append(f"{path}: got {_fmt(value)}; expected a finite number{_unit(meta)}")
            return None
        _check_bounds(path, value, meta, errors)
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            errors.append(f"{path}: got {_fmt(value)} ({_tname(value)}); expected an integer{_unit(meta)}")
            return None
        _check_bounds(path, value, meta, errors)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            errors.append(f"{path}: got {_fmt(value)} ({_tname(value)}); expected true or false")
            return None
        return value
    if tp is str:
        if not isinstance(value, str):
            errors.append(f"{path}: got {_fmt(value)} ({_tname(value)}); expected a string")
            return None
        choices = meta.get("choices")
        if choices and value not in choices:
            close = difflib.get_close_matches(value, choices, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            errors.append(f"{path}: got {value!r}; allowed: {', '.join(repr(c) for c in choices)}{hint}")
            return None
        return value
    origin = typing.get_origin(tp)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list):
            errors.append(f"{path}: got {_fmt(value)} ({_tname(value)}); expected an array")
            return None
        if len(args) == 2 and args[1] is Ellipsis:
            item_tp = args[0]
            n_exp = meta.get("length")
            if n_exp is not None and len(value) != n_exp:
                errors.append(f"{path}: got {len(value)} values; expected {n_exp}{_unit(meta)}")
                return None
            n_min = meta.get("min_length")
            if n_min is not None and len(value) < n_min:
                errors.append(f"{path}: got {len(value)} entries; expected at least {n_min}")
                return None
            sub_meta = dict(meta, length=None, min_length=None)
            n_before = len(errors)
            out = tuple(_parse_value(f"{path}[{k}]", v, item_tp, sub_meta, errors)
                        for k, v in enumerate(value))
            return None if len(errors) > n_before else out
        # fixed-length tuple, e.g. Point
        if len(value) != len(args):
            errors.append(f"{path}: got {len(value)} values; expected {len(args)}{_unit(meta)}")
            return None
        n_before = len(errors)
        out = tuple(_parse_value(f"{path}[{k}]", v, a, meta, errors) for k, (v, a) in enumerate(zip(value, args)))
        return None if len(errors) > n_before else out
    raise TypeError(f"unsupported option type {tp!r} at {path}")


def parse(cls, data: dict, path: str = "", errors: list[str] | None = None):
    """Build dataclass ``cls`` from the table ``data``.

    With ``errors`` given, problems are appended there and None may be returned; without it a
    :class:`CaseError` is raised listing every problem.
    """
    own = errors is None
    errors = [] if own else errors
    n_start = len(errors)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    values = {}
    prefix = f"{path}." if path else ""
    for key in data:
        if key not in fields:
            close = difflib.get_close_matches(key, list(fields), n=1, cutoff=0.6)
            if close:
                errors.append(f"{prefix}{key}: unknown key; did you mean '{prefix}{close[0]}'?")
            else:
                errors.append(f"{prefix}{key}: unknown key; allowed here: {', '.join(sorted(fields))}")
    for name, f in fields.items():
        meta = dict(f.metadata)
        if name in data:
            values[name] = _parse_value(prefix + name, data[name], hints[name], meta, errors)
        elif f.default is REQUIRED and f.default_factory is REQUIRED:
            what = f" ({meta['doc']})" if meta.get("doc") else ""
            errors.append(f"{prefix}{name}: missing required key{what}{_unit(meta)}")
    try:
        obj = cls(**{k: v for k, v in values.items() if v is not None or _is_optional(hints[k])[0]})
    except TypeError:
        obj = None  # some required value failed to parse; already reported
    if obj is not None and hasattr(obj, "check") and len(errors) == n_start:
        # cross-field checks only on a table whose own values are all valid
        for problem in obj.check():
            errors.append(f"{prefix}{problem}" if not problem.startswith(prefix) else problem)
    if own and errors:
        raise CaseError(errors)
    return obj


# --------------------------------------------------------------------------- output
def to_dict(obj) -> dict:
    """Options -> plain dict (None sections dropped), ready for TOML or JSON."""
    out = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if v is None:
            continue
        out[f.name] = _plain(v)
    return out


def _plain(v):
    if dataclasses.is_dataclass(v):
        return to_dict(v)
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


def to_toml(obj) -> str:
    return tomli_w.dumps(to_dict(obj))


def constraints(meta: dict, tp=None) -> str:
    """What a value must be, in words: ``> 0 and <= 1``, ``one of 'gif', 'mp4', 'none'``,
    ``at least 3 points [x, z]``, ``2 numbers``; '' when anything of its type goes."""
    parts = []
    each = ""
    tp = _is_optional(tp)[1] if tp is not None else None
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            item = args[0]
            what = "points [x, z]" if item == Point else ("polygons" if item == Polyline else "values")
            if meta.get("length") is not None:
                parts.append(f"{meta['length']} {what}")
            elif meta.get("min_length") is not None:
                parts.append(f"at least {meta['min_length']} {what}")
            elif what != "values":
                parts.append(f"a list of {what}")
        else:
            parts.append(f"{len(args)} numbers")
        each = "each "
    bounds = _bounds_text(meta)
    if bounds:
        parts.append(f"{each}{bounds}")
    if meta.get("choices"):
        parts.append("one of " + ", ".join(repr(c) for c in meta["choices"]))
    return "; ".join(parts)


def describe(cls, path: str = "") -> list[str]:
    """One line per option: key, default, unit, constraints, description (for docs and
    ``tisim options``), e.g. ``  output.animation = 'gif' (one of 'gif', 'mp4', 'none')  ...``."""
    lines = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        key = f"{path}.{f.name}" if path else f.name
        optional, tp = _is_optional(hints[f.name])
        if typing.get_origin(tp) is tuple and dataclasses.is_dataclass(typing.get_args(tp)[0]):
            item = typing.get_args(tp)[0]
            lines.append(f"[[{key}]] (array of tables)  {(item.__doc__ or '').strip().splitlines()[0]}")
            lines.extend(describe(item, key))
            continue
        if dataclasses.is_dataclass(tp):
            lines.append(f"[{key}]{' (optional)' if optional else ''}  {(tp.__doc__ or '').strip().splitlines()[0]}")
            lines.extend(describe(tp, key))
            continue
        if f.default is not REQUIRED:
            d = repr(f.default)
        elif f.default_factory is not REQUIRED:
            d = repr(f.default_factory())
        else:
            d = "required"
        unit = f" [{f.metadata.get('unit')}]" if f.metadata.get("unit") else ""
        rule = constraints(dict(f.metadata), hints[f.name])
        rule = f" ({rule})" if rule else ""
        lines.append(f"  {key} = {d}{unit}{rule}  {f.metadata.get('doc', '')}")
    return lines


# magic numbers of files given by mistake for a case file: (offset, bytes, what it is)
_MAGIC = (
    (0, b"\x89HDF\r\n\x1a\n", "an HDF5 file (a tisim result or checkpoint?)"),
    (0, b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (0, b"GIF8", "a GIF image"),
    (0, b"\xff\xd8\xff", "a JPEG image"),
    (0, b"%PDF", "a PDF document"),
    (0, b"PK\x03\x04", "a zip archive"),
    (0, b"\x1f\x8b", "a gzip archive"),
    (4, b"ftyp", "an MP4 video"),
)
_MAX_CASE_BYTES = 64 * 2**20  # a case file with long polylines is some hundred kB


def sniff_file(head: bytes) -> str | None:
    """What a file is, from its first bytes, when that is not text: 'a PNG image', ...; or None."""
    for offset, magic, what in _MAGIC:
        if head[offset:offset + len(magic)] == magic:
            return what
    if b"\x00" in head[:8192]:
        return "a binary file"
    return None


def is_path_like(source) -> bool:
    """Whether ``source`` names a file rather than holding TOML text."""
    if isinstance(source, Path):
        return True
    s = str(source)
    if "\n" in s or not s.strip():
        return False
    if path_exists(Path(s)) or s.strip().lower().endswith(".toml"):
        return True
    return not s.strip().startswith("[") and "=" not in s


def path_exists(p: Path) -> bool:
    """``p.exists()``, False for names the system refuses (too long, ...)."""
    try:
        return p.exists()
    except (OSError, ValueError):
        return False


def read_case_file(path) -> str:
    """The text of the case file ``path``; :class:`InputFileError` (one line) if it is missing,
    a folder, unreadable, binary, an image, an HDF5 file, too large or not UTF-8."""
    p = Path(path)
    if not path_exists(p):
        raise InputFileError(p, "no such case file")
    if p.is_dir():
        raise InputFileError(p, "is a folder, not a case file")
    try:
        with open(p, "rb") as fh:
            raw = fh.read(8192)
            if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
                raise InputFileError(p, "is UTF-16 text; a case file is TOML in UTF-8 (save it as UTF-8)")
            what = sniff_file(raw)
            if what is None and p.suffix.lower() in (".h5", ".hdf5", ".he5"):
                what = "an HDF5 file (a tisim result or checkpoint?)"
            if what is not None:
                raise InputFileError(p, f"is {what}, not a TOML case file")
            size = os.fstat(fh.fileno()).st_size
            if size > _MAX_CASE_BYTES:
                raise InputFileError(p, f"is {size / 2**20:.0f} MiB, too large for a TOML case file")
            raw += fh.read()
    except OSError as exc:
        raise InputFileError(p, f"cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(p, f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
                                "a case file is TOML in UTF-8") from None
    # as Path.read_text: universal newlines; a UTF-8 byte order mark dropped
    return text.removeprefix("\ufeff").replace("\r\n", "\n").replace("\r", "\n")


def read_toml(source: str | Path) -> tuple[dict, str, str]:
    """Read a case file: (table, text, name).  ``source`` is a path or TOML text.

    A file that is missing, a folder, unreadable, binary, an image, an HDF5 file or not UTF-8
    raises :class:`~tisim.errors.InputFileError`; text that is not valid TOML a :class:`CaseError`.
    """
    if is_path_like(source):
        text = read_case_file(source)
        name = str(source)
    else:
        text, name = str(source), "case text"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError([f"not valid TOML: {exc}"], name) from None
    return data, text, name


# --------------------------------------------------------------------------- run sections
@dataclass(frozen=True, kw_only=True)
class RunOptions:
    """How long to run and how to report progress."""

    name: str = opt("case", doc="case name used in output names")
    description: str = opt("", doc="one line saying what the case is")
    end_time: float = opt(REQUIRED, unit="s", ge=0.0, doc="simulated time to stop at")
    max_steps: int = opt(0, ge=0, doc="stop after this many steps (0: no limit)")
    wall_limit: float = opt(0.0, unit="s", ge=0.0, doc="stop after this wall-clock time (0: no limit)")
    seed: int = opt(1, ge=0, doc="random seed for stone placement and grading")
    progress: str = opt("auto", choices=("auto", "bar", "log", "none"),
                        doc="progress display: a bar on a terminal, log lines otherwise")
    progress_interval: float = opt(10.0, unit="s", gt=0.0, doc="wall time between progress log lines")


@dataclass(frozen=True, kw_only=True)
class OutputOptions:
    """What the run writes, and how often."""

    state_every: float = opt(0.0, unit="s", ge=0.0, doc="stone states into result.h5 every this simulated time (0: start and end only)")
    diagnostics_every: int = opt(100, ge=1, doc="energy/overlap diagnostics into result.h5 every N steps")
    frames_every: float = opt(0.0, unit="s", ge=0.0, doc="PNG frames every this simulated time (0: none)")
    frame_color: str = opt("speed", choices=("speed", "radius", "displacement", "omega", "fixed", "none"),
                           doc="quantity the discs are coloured by")
    frame_field: str = opt("F", choices=("F", "p", "speed", "porosity"), doc="flume field shown in frames")
    frame_vectors: bool = opt(True, doc="velocity vectors on flume frames")
    frame_view: tuple[float, ...] = opt((), unit="m", doc="x_min, x_max, z_min, z_max of frames (empty: the stones' extent)")
    frame_width_px: int = opt(960, ge=64, le=8192, doc="frame width in pixels")
    frame_exaggeration: float = opt(1.0, gt=0.0, le=100.0, doc="vertical exaggeration of frames (long flumes)")
    animation: str = opt("gif", choices=("gif", "mp4", "none"), doc="animation made from the frames at the end")
    checkpoint_every: float = opt(0.0, unit="s", ge=0.0, doc="checkpoint every this simulated time (0: at the end only)")
    checkpoint_wall_every: float = opt(600.0, unit="s", ge=0.0, doc="checkpoint every this wall time (0: never by wall time)")

    def check(self):
        if self.frame_view and (len(self.frame_view) != 4 or self.frame_view[0] >= self.frame_view[1]
                                or self.frame_view[2] >= self.frame_view[3]):
            yield (f"frame_view: got {list(self.frame_view)}; expected [x_min, x_max, z_min, z_max] "
                   "with x_min < x_max and z_min < z_max (unit: m)")


@dataclass(frozen=True, kw_only=True)
class GuardOptions:
    """Checks that stop a run cleanly, saying where and when."""

    check_every: int = opt(50, ge=1, doc="steps between guard checks")
    max_overlap: float = opt(0.1, gt=0.0, lt=1.0, doc="largest allowed overlap, as a fraction of the smaller diameter of the pair")
    max_speed: float = opt(50.0, unit="m/s", gt=0.0, doc="largest allowed stone or water speed (runaway kinetic energy)")
    initial_overlap: float = opt(0.02, ge=0.0, lt=1.0, doc="largest overlap allowed in the initial state, as a fraction of the smaller diameter")
