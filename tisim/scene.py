"""Scene: a case file turned into the models it declares, and nothing more.

A case with ``[stones]`` and no ``[flume]`` builds only the stone model; no Taichi field is
allocated for a part the case does not declare (``tisim.runtime.allocated_fields(owner)``).
A case with ``[coupling]`` builds the staggered coupler (or the concurrent one, ``coupling.mode``),
which builds its flume and stones itself, phase by phase.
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
        self.coupler = None

    @classmethod
    def from_case(cls, source, quick: bool = False, overrides: dict | None = None) -> "Scene":
        """Validate a case file (path, packaged name or TOML text); nothing is allocated yet."""
        return cls(load_case(source, quick=quick, overrides=overrides))

    def build(self, place: bool = True) -> "Scene":
        """Allocate the declared models (and place the initial stones unless ``place=False``)."""
        runtime.ensure_init()
        o = self.options
        if o.coupling is not None:
            from .coupling.concurrent import ConcurrentCoupler
            from .coupling.coupler import StaggeredCoupler

            kind = ConcurrentCoupler if o.coupling.mode == "concurrent" else StaggeredCoupler
            self.coupler = kind(self.case)
            return self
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
        if self.coupler is not None:
            self.coupler.prepare(log=log)
        elif self.stones is not None:
            self.stones.prepare(log=log)
        return self

    @property
    def models(self) -> dict:
        if self.coupler is not None:
            return {"coupler": self.coupler}
        return {k: v for k, v in (("flume", self.flume), ("stones", self.stones)) if v is not None}

    def state_dicts(self) -> tuple[dict, dict | None]:
        """(every model's state_dict by name, the primary's own state or None) for a checkpoint."""
        if self.coupler is not None:
            return self.coupler.model_states(), self.coupler.own_state()
        return {name: m.state_dict() for name, m in self.models.items()}, None

    def load_state_dicts(self, models: dict, own: dict | None = None, result_path=None):
        """Restore what :meth:`state_dicts` saved (``result_path``: the run's results, which a
        coupled run reads its current record from)."""
        if self.coupler is not None:
            self.coupler.restore(models, own, result_path)
            return
        for name, model in self.models.items():
            model.load_state_dict(models[name])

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
        self.coupler = None
