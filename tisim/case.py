"""A case: the validated options of a case file, with its text kept for provenance."""
from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from .dem.options import StoneOptions
from .flume.options import FlumeOptions
from .options import (REQUIRED, CaseError, GuardOptions, OutputOptions, RunOptions, opt, parse, read_toml,
                      section, to_dict)

SCENES = Path(__file__).parent / "scenes"


@dataclass(frozen=True, kw_only=True)
class CaseOptions:
    """A whole case file: what to run, what to write, and the models it declares."""

    run: RunOptions = opt(REQUIRED, doc="run length and progress")
    output: OutputOptions = section(OutputOptions)
    guards: GuardOptions = section(GuardOptions)
    flume: Optional[FlumeOptions] = opt(None, doc="the porous-body VOF wave flume")
    stones: Optional[StoneOptions] = opt(None, doc="the stone model (DEM)")

    def check(self):
        if self.stones is None and self.flume is None:
            yield "the case declares no model: add a [flume] or a [stones] section"
        if self.stones is not None and self.flume is not None:
            yield "[flume] and [stones] together need the flume-stone coupler, which this version does not have yet"

    @property
    def models(self) -> list[str]:
        return [name for name in ("flume", "stones") if getattr(self, name) is not None]


@dataclass(frozen=True)
class Case:
    """Validated options plus the source text, name and raw table of a case file."""

    options: CaseOptions
    text: str
    name: str
    table: dict
    quick: bool = False

    def resolved_json(self) -> str:
        return json.dumps(to_dict(self.options), sort_keys=True)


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
    Raises :class:`tisim.options.CaseError` listing every problem.
    """
    src = source
    if isinstance(source, str) and "\n" not in source and not Path(source).exists():
        cand = SCENES / (source if source.endswith(".toml") else source + ".toml")
        if cand.exists():
            src = cand
    data, text, name = read_toml(src)
    quick_table = data.pop("quick", {})
    if quick:
        data = _merge(data, quick_table)
    if overrides:
        data = _merge(data, overrides)
    errors: list[str] = []
    options = parse(CaseOptions, data, "", errors)
    if errors:
        raise CaseError(errors, name)
    return Case(options=options, text=text, name=name, table=data, quick=quick)


def packaged_scenes() -> list[str]:
    """Names of the case files shipped in ``tisim/scenes``."""
    return sorted(p.stem for p in SCENES.glob("*.toml"))
