"""Options of the staggered flume-stone coupler (the ``[coupling]`` section of a case file).

The stones live in *section* coordinates (x = 0 at the toe of the deformable rubble, z = 0 at
SWL, as the paper's figures); the flume in its own (x = 0 at the wave maker).  ``x_toe`` is the
flume x of the section's origin; every x in this section is a section x.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..options import REQUIRED, opt, section


@dataclass(frozen=True, kw_only=True)
class SteadyOptions:
    """When the waves at the structure are steady, so that one period can be recorded.

    The water level at ``gauge_x`` is followed period by period (from the wave maker's
    down-crossing phase); the waves are steady when, between two consecutive periods, the
    height (max - min) changes by less than ``tolerance`` of itself and the mean level by less
    than ``tolerance`` of the height.
    """

    gauge_x: float = opt(-10.0, unit="m", doc="section x of the gauge in front of the structure")
    min_periods: int = opt(7, ge=2, doc="periods run before steadiness is tested (the first waves take ~8 T to reach the structure)")
    max_periods: int = opt(14, ge=2, doc="record after this many periods even if not steady (said in the log and the results)")
    tolerance: float = opt(0.03, gt=0.0, lt=1.0, doc="relative change of height and mean level between consecutive periods")
    warm_start: bool = opt(True, doc="from the second stage on, the flume keeps its water and waves and only its porous zone changes (false: from rest, as the first)")
    warm_min_periods: int = opt(3, ge=2, doc="periods run on a warm-started flume before steadiness is tested")
    hot_start: bool = opt(True, doc="the first stage starts from the maker's incident wave up to the foot of the structure instead of still water (FlumeModel.hot_start)")
    hot_min_periods: int = opt(4, ge=2, doc="periods run on a hot-started flume before steadiness is tested")

    def check(self):
        if self.max_periods < self.min_periods:
            yield f"max_periods: got {self.max_periods}; expected >= min_periods = {self.min_periods}"


@dataclass(frozen=True, kw_only=True)
class DemWaveOptions:
    """How many times one record is applied to the stones (one DEM wave = one period)."""

    min_waves: int = opt(4, ge=1, doc="DEM waves before x_e may count as settled")
    max_waves: int = opt(10, ge=1, doc="DEM waves at most per stage (the paper: 10)")
    window: int = opt(3, ge=2, doc="x_e has settled when its last `window` values lie within `tolerance`")
    tolerance: float = opt(0.5, gt=0.0, unit="D", doc="spread of x_e over the window, in stone diameters")
    states_per_wave: int = opt(4, ge=1, le=64, doc="stone states kept per DEM wave (4: the quarter periods of Fig. 5)")

    def check(self):
        if self.max_waves < self.min_waves:
            yield f"max_waves: got {self.max_waves}; expected >= min_waves = {self.min_waves}"


@dataclass(frozen=True, kw_only=True)
class StageOptions:
    """How many flume-DEM passes: until the section no longer changes under its own record."""

    max_stages: int = opt(3, ge=1, doc="flume-DEM passes at most (the paper needed 3)")
    min_stages: int = opt(1, ge=1, doc="passes before the section may count as unchanged")
    tolerance: float = opt(0.5, gt=0.0, unit="D", doc="unchanged when x_e moved less than this over a stage and fewer than `max_moved` stones moved more than D")
    max_moved: int = opt(5, ge=0, doc="stones allowed to move more than D in an unchanged stage")

    def check(self):
        if self.max_stages < self.min_stages:
            yield f"max_stages: got {self.max_stages}; expected >= min_stages = {self.min_stages}"


@dataclass(frozen=True, kw_only=True)
class ConcurrentOptions:
    """The concurrent coupler (``mode = "concurrent"``): the flume and the stones in one loop."""

    spin_up_periods: int = opt(4, ge=0, doc="wave periods the flume runs first with the stones held, so that the waves reach the structure (4: the staggered case's hot start)")
    periods: int = opt(30, ge=1, doc="wave periods run together after the spin-up (30: the staggered case's 3 stages of 10 DEM waves at most)")
    smoothing: float = opt(0.5, ge=0.0, unit="D", doc="sigma of the Gaussian the stones' solid fractions are smoothed with on the flume grid, in stone diameters")
    porosity_every: int = opt(1, ge=1, doc="flume steps between hand-overs of the stones' porosity to the flume (1: every step; 4: the change of 4 steps in one, a quarter of the host-side hand-overs, ~20 ms each at the paper grid)")
    overlap: str = opt("auto", choices=("auto", "on", "off"), doc="the stones step in a second process while the flume makes its next step (the porosity the flume sees one step further behind); auto: on a CPU backend with 2 or more cores unless tisim runs on one thread (a sweep's members); off: one process")
    exchange: str = opt("porous", choices=("porous", "drag"), doc="porous: the water feels the stones' zone through the porous law's resistance (calibrated on rubble), the stones Morison's forces, the mismatch measured; drag: one term, the water of each face takes minus the Morison drag the stones beside it received (unresolved CFD-DEM), the zone adds no resistance")


@dataclass(frozen=True, kw_only=True)
class CouplingOptions:
    """The paper's alternation: flume period -> DEM waves until x_e settles -> section back."""

    mode: str = opt("staggered", choices=("staggered", "concurrent"),
                    doc="staggered: the paper's alternation of flume periods and DEM waves; concurrent: the flume and the stones advance together, the stones' porosity moving with them")
    x_toe: float = opt(REQUIRED, unit="m", doc="flume x of the section's origin (x = 0 of [stones])")
    record_region: tuple[float, ...] = opt(REQUIRED, unit="m", doc="x_min, x_max, z_min, z_max (section x) of the flow record")
    record_samples: int = opt(250, ge=8, le=5000, doc="samples of the record per period (T/250: 0.028 s at T = 7 s)")
    porous_zone: str = opt(REQUIRED, doc="name of the [[flume.porous]] zone replaced each stage by the rubble under the stones' profile")
    profile_dx: float = opt(0.05, unit="m", gt=0.0, doc="spacing of the profile's x grid")
    steady: SteadyOptions = section(SteadyOptions)
    waves: DemWaveOptions = section(DemWaveOptions)
    stages: StageOptions = section(StageOptions)
    concurrent: ConcurrentOptions = section(ConcurrentOptions)

    def check(self):
        r = self.record_region
        if len(r) != 4 or r[0] >= r[1] or r[2] >= r[3]:
            yield (f"record_region: got {list(r)}; expected [x_min, x_max, z_min, z_max] with x_min < x_max "
                   "and z_min < z_max (unit: m)")
