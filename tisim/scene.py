"""Scene: a case file turned into the models it declares, and nothing more.

A case with ``[stones]`` and no ``[flume]`` builds only the stone model; no Taichi field is
allocated for a part the case does not declare (``tisim.runtime.allocated_fields(owner)``).
"""
from __future__ import annotations

from . import runtime
from .case import Case, load_case


class Scene:
    """The models of a case.  ``Scene.from_case("column_collapse")`` then ``build()``."""

    def __init__(self, case: Case):
        self.case = case
        self.options = case.options
        self.stones = None
        self.flume = None

    @classmethod
    def from_case(cls, source, quick: bool = False, overrides: dict | None = None) -> "Scene":
        """Validate a case file (path, packaged name or TOML text); nothing is allocated yet."""
        return cls(load_case(source, quick=quick, overrides=overrides))

    def build(self, place: bool = True) -> "Scene":
        """Allocate the declared models (and place the initial stones unless ``place=False``)."""
        runtime.ensure_init()
        o = self.options
        if o.flume is not None:
            from .flume.model import FlumeModel

            self.flume = FlumeModel(o.flume)
        if o.stones is not None:
            from .dem.model import StoneModel

            self.stones = StoneModel(o.stones, seed=o.run.seed)
            if place:
                self.stones.build()
        return self

    def prepare(self, log=None) -> "Scene":
        """Work done before t = 0: gravity deposition of the stones."""
        if self.stones is not None:
            self.stones.prepare(log=log)
        return self

    @property
    def models(self) -> dict:
        return {k: v for k, v in (("flume", self.flume), ("stones", self.stones)) if v is not None}

    @property
    def primary(self):
        """The model whose clock drives the run."""
        models = list(self.models.values())
        if not models:
            raise RuntimeError("the scene has no model: call build() first")
        return models[0]

    def release(self):
        for m in self.models.values():
            m.release()
        self.stones = None
        self.flume = None
