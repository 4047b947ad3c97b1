"""A case: the validated options of a case file, with its text kept for provenance."""
from __future__ import annotations

import copy
import difflib
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from .coupling.options import CouplingOptions
from .dem.options import StoneOptions
from .flume.options import FlumeOptions
from .errors import InputFileError
from .options import (REQUIRED, CaseError, GuardOptions, OutputOptions, RunOptions, is_path_like, opt, parse,
                      path_exists, read_toml, section, to_dict)

SCENES = Path(__file__).parent / "scenes"


@dataclass(frozen=True, kw_only=True)
class CaseOptions:
    """A whole case file: what to run, what to write, and the models it declares."""

    run: RunOptions = opt(REQUIRED, doc="run length and progress")
    output: OutputOptions = section(OutputOptions)
    guards: GuardOptions = section(GuardOptions)
    flume: Optional[FlumeOptions] = opt(None, doc="the porous-body VOF wave flume")
    stones: Optional[StoneOptions] = opt(None, doc="the stone model (DEM)")
    coupling: Optional[CouplingOptions] = opt(None, doc="the staggered flume-stone coupler (needs [flume] and [stones])")

    def check(self):
        if self.stones is None and self.flume is None:
            yield "the case declares no model: add a [flume] or a [stones] section"
        if self.coupling is None:
            if self.stones is not None and self.flume is not None:
                yield "[flume] and [stones] together need a [coupling] section (the staggered coupler)"
            return
        if self.stones is None or self.flume is None:
            yield "coupling: a coupled case needs both a [flume] and a [stones] section"
            return
        yield from coupled_case_problems(self.coupling, self.flume, self.stones)

    @property
    def models(self) -> list[str]:
        return [name for name in ("flume", "stones") if getattr(self, name) is not None]


def coupled_case_problems(c, flume, stones):
    """Cross-checks of a coupled case, before anything is allocated: the section inside the
    flume, the record region covering the stones and inside the flume, the same water."""
    if flume.waves is None:
        yield "coupling: the flume needs a wave maker ([flume.waves]); the record is one wave period"
    elif flume.waves.theory == "irregular" and c.mode == "staggered":
        yield ("flume.waves.theory: got 'irregular' with coupling.mode = 'staggered'; the staggered coupler drives the "
               "stones with one recorded wave period, which an irregular sea does not have: use coupling.mode = "
               "'concurrent'")
    elif flume.waves.steps and c.mode == "concurrent":
        w, cc = flume.waves, c.concurrent
        need = w.step_start + len(w.steps) * w.step_duration          # the last step's end [s]
        have = (cc.spin_up_periods + cc.periods) * w.period
        if have < need - 1e-6 * need:
            yield (f"coupling.concurrent.periods: got {cc.periods} (with {cc.spin_up_periods} spin-up periods of "
                   f"{w.period:g} s: {have:g} s); the sea's {len(w.steps)} steps of {w.step_duration:g} s from "
                   f"t = {w.step_start:g} s end at {need:g} s: give periods >= "
                   f"{math.ceil(need / w.period - 1e-9) - cc.spin_up_periods}")
    names = [z.name for z in flume.porous]
    if c.porous_zone not in names:
        yield (f"coupling.porous_zone: got {c.porous_zone!r}; expected the name of a [[flume.porous]] zone "
               f"({', '.join(map(repr, names)) or 'none declared'})")
    fx0, fx1 = flume.x
    fz0, fz1 = flume.z
    # the initial section: the fill region, cut at the trim profile's top
    pts = list(stones.fill.region)
    z_top = max(z for _, z in pts)
    if stones.settle is not None and stones.settle.trim_above:
        z_top = min(z_top, max(z for _, z in stones.settle.trim_above))
    sx0, sx1 = min(x for x, _ in pts), max(x for x, _ in pts)
    sz0 = min(z for _, z in pts)
    if sx0 + c.x_toe < fx0 or sx1 + c.x_toe > fx1 or sz0 < fz0 or z_top > fz1:
        yield (f"coupling.x_toe: the section (stones' fill x {sx0:g}..{sx1:g} m, z {sz0:g}..{z_top:g} m) at "
               f"x_toe = {c.x_toe:g} m lies at flume x {sx0 + c.x_toe:g}..{sx1 + c.x_toe:g} m, outside the flume "
               f"(x {fx0:g}..{fx1:g} m, z {fz0:g}..{fz1:g} m)")
    r = c.record_region
    if len(r) == 4:
        if r[0] > sx0 or r[1] < sx1 or r[2] > sz0 or r[3] < z_top:
            yield (f"coupling.record_region: got {list(r)} m; it must cover the stones' initial section "
                   f"(x {sx0:g}..{sx1:g} m, z {sz0:g}..{z_top:g} m), or they would feel no waves")
        if r[0] + c.x_toe < fx0 or r[1] + c.x_toe > fx1 or r[2] < fz0 or r[3] > fz1:
            yield (f"coupling.record_region: got {list(r)} m (section x), flume x {r[0] + c.x_toe:g}..{r[1] + c.x_toe:g} m; "
                   f"it must lie inside the flume (x {fx0:g}..{fx1:g} m, z {fz0:g}..{fz1:g} m)")
    if not stones.forces.morison:
        yield "stones.forces.morison: a coupled case needs the wave forces on (true)"
    if abs(stones.forces.water_density - flume.density) > 1e-9:
        yield (f"stones.forces.water_density: got {stones.forces.water_density:g} kg/m^3; expected the flume's "
               f"density {flume.density:g} kg/m^3 (one water)")
    if flume.water.level is not None and abs(stones.forces.swl - flume.water.level) > 1e-9:
        yield (f"stones.forces.swl: got {stones.forces.swl:g} m; expected the flume's still water level "
               f"{flume.water.level:g} m")
    gx = c.steady.gauge_x + c.x_toe
    if not fx0 < gx < fx1:
        yield f"coupling.steady.gauge_x: got {c.steady.gauge_x:g} m (flume x {gx:g} m); outside the flume (x {fx0:g}..{fx1:g} m)"


@dataclass(frozen=True)
class Case:
    """Validated options plus the source text, name and raw table of a case file."""

    options: CaseOptions
    text: str
    name: str
    table: dict
    quick: bool = False
    has_quick: bool = False   # the file has a [quick] table

    def resolved_json(self) -> str:
        return json.dumps(to_dict(self.options), sort_keys=True)

    def fingerprint(self) -> str:
        """16 hex digits of SHA-256 over what the run computes: the resolved model sections
        (quick overrides applied) and the seed.  Run length, outputs and guards are left out,
        so that a run may be continued longer or with other outputs, never with other physics."""
        d = to_dict(self.options)
        physics = {k: v for k, v in d.items() if k not in ("run", "output", "guards")}
        physics["seed"] = self.options.run.seed
        return hashlib.sha256(json.dumps(physics, sort_keys=True).encode()).hexdigest()[:16]


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_case(source, quick: bool = False, overrides: dict | None = None) -> Case:
    """Read and validate a case file (path, packaged scene name, or TOML text).

    A ``[quick]`` table in the file holds overrides applied with ``quick=True`` (shorter runs
    for demos and ``tisim run --quick``); ``overrides`` (a nested dict) is applied last.
    Raises :class:`tisim.options.CaseError` listing every problem, or
    :class:`tisim.errors.InputFileError` (one line) for a name that is no case file and no
    packaged case, or a file that is no TOML text (a folder, an image, an HDF5 file, ...).
    """
    data, text, name = read_toml(_resolve(source))
    quick_table = data.pop("quick", {})
    if quick:
        data = _merge(data, quick_table)
    if overrides:
        data = _merge(data, overrides)
    errors: list[str] = []
    options = parse(CaseOptions, data, "", errors)
    if errors:
        raise CaseError(errors, name)
    return Case(options=options, text=text, name=name, table=data, quick=quick, has_quick=bool(quick_table))


def _resolve(source):
    """The file a case name stands for: an existing file, else a packaged scene of that name
    (``revetment`` or ``revetment.toml``), else an existing folder (refused by read_toml);
    TOML text is passed on as it is."""
    if not isinstance(source, (str, Path)) or (isinstance(source, str) and not is_path_like(source)):
        return source
    p = Path(source)
    if path_exists(p) and not p.is_dir():
        return p
    s = str(source).strip()
    if s and "/" not in s and "\\" not in s:
        cand = SCENES / (s if s.endswith(".toml") else s + ".toml")
        if cand.is_file():
            return cand
    if path_exists(p):
        return p
    names = packaged_scenes()
    stem = p.name[:-5] if p.name.endswith(".toml") else p.name
    close = difflib.get_close_matches(stem, names, n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise InputFileError(source, f"no such case file or packaged case (packaged: {', '.join(names)}){hint}")


def packaged_scenes() -> list[str]:
    """Names of the case files shipped in ``tisim/scenes``."""
    return sorted(p.stem for p in SCENES.glob("*.toml"))
