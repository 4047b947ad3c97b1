"""Packed sections cached by what made them: gravity deposition runs once per set of options.

The paper's section takes 43 s to pack on two cores, on every run of the case; the result
depends only on the ``[stones]`` options, the seed, the backend (arch, precision, serial or
parallel algorithms) and the code.  After packing, the stone model's full state (the same
``state_dict`` a checkpoint holds: positions, velocities, neighbour lists, contact history,
walls) is written to ``<cache>/<key>.h5`` as a verified checkpoint; a later run with the same
key loads it instead of packing, and continues bit for bit as the packing run did.

* key: SHA-256 over the resolved ``[stones]`` section, the seed, arch, precision, the
  serial/parallel choice, the tisim and Taichi versions and the source of ``tisim/dem/`` (a
  change of the DEM code packs again);
* folder: ``$TISIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/tisim/sections``, else
  ``~/.cache/tisim/sections``; ``TISIM_CACHE=off`` turns the cache off;
* an entry that fails its checksum (or cannot be read) is ignored, said so, and replaced;
* processes sharing the folder pack a section once: the one packing holds a lock on
  ``<key>.lock`` (POSIX ``flock``), the others wait for it and then read its entry.
"""
from __future__ import annotations

import hashlib
import json
import os
import time as _time
from contextlib import contextmanager
from pathlib import Path

from .. import runtime

_SOURCE_DIGEST: str | None = None


def cache_folder() -> Path | None:
    """Where packed sections are kept (None: the cache is off)."""
    if os.environ.get("TISIM_CACHE", "").strip().lower() in ("0", "off", "no", "false"):
        return None
    if os.environ.get("TISIM_CACHE_DIR"):
        return Path(os.environ["TISIM_CACHE_DIR"])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "tisim" / "sections"


def _source_digest() -> str:
    global _SOURCE_DIGEST
    if _SOURCE_DIGEST is None:
        h = hashlib.sha256()
        here = Path(__file__).resolve().parent
        for p in sorted(here.glob("*.py")) + [here.parent / "runtime.py", here.parent / "options.py"]:
            h.update(p.name.encode())
            h.update(p.read_bytes())
        _SOURCE_DIGEST = h.hexdigest()
    return _SOURCE_DIGEST


def section_key(model) -> str:
    """What the packing of ``model`` depends on, as 24 hex digits."""
    import taichi as ti

    from .. import __version__
    from ..options import to_dict

    info = runtime.info()
    what = dict(stones=to_dict(model.options), seed=int(model.seed), arch=info.arch, precision=info.precision,
                serial=bool(model._serial), parallel=bool(model._gpu), tisim=__version__,
                taichi=".".join(map(str, ti.__version__)), source=_source_digest())
    return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:24]


@contextmanager
def _packing_lock(path: Path):
    """Hold ``<key>.lock`` while an entry is looked up and, if missing, packed and stored."""
    try:
        import fcntl

        path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(path.with_suffix(".lock"), "w")
    except (ImportError, OSError):  # not POSIX, or a read-only folder: at worst two processes pack it
        yield
        return
    with fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def prepare_cached(model, prepare, log=None) -> dict:
    """``prepare(model, log)`` (the packing recipe), or its cached result; returns the
    preparation info (with ``cache``: 'hit', 'stored' or 'off', and the entry's path)."""
    folder = cache_folder()
    if folder is None or model.flow_given:
        info = prepare(model, log=log)
        info["cache"] = "off"
        return info
    path = folder / f"{section_key(model)}.h5"
    with _packing_lock(path):
        return _cached_or_packed(model, prepare, path, log)


def _cached_or_packed(model, prepare, path: Path, log) -> dict:
    from ..errors import InputFileError
    from ..io.checkpoint import load_checkpoint, save_checkpoint

    if path.exists():
        try:
            ck = load_checkpoint(path)
            model.load_state_dict(ck["models"]["stones"])
            info = dict(ck["simulation"]["preparation"], cache="hit", cache_entry=str(path))
            model.preparation = info
            if log:
                log(f"packed section from the cache ({path.name}: {model.n} stones, packed in "
                    f"{info.get('wall_s', float('nan')):.1f} s on {ck['simulation'].get('date', '?')})")
            return info
        except (InputFileError, KeyError, OSError) as exc:
            if log:
                log(f"cache entry {path} unusable ({exc}); packing again")
    t0 = _time.perf_counter()
    info = prepare(model, log=log)
    info["wall_s"] = _time.perf_counter() - t0
    try:
        save_checkpoint(path, {"stones": model.state_dict()},
                        dict(preparation=info, date=_time.strftime("%Y-%m-%d %H:%M:%S")))
        info.update(cache="stored", cache_entry=str(path))
    except OSError as exc:  # a read-only or full cache folder costs the next run a packing, nothing more
        info["cache"] = f"not stored ({exc})"
    model.preparation = info
    return info
