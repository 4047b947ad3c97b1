"""Flume <-> stones: the one-period flow record, the section, and the staggered coupler
(the paper's hand-over and procedure).

:class:`~tisim.coupling.record.FlowRecord` (capture from a flume, HDF5, sampled by the stone
kernel), :mod:`~tisim.coupling.section` (profile, x_e, areas, porous polygon) and
:class:`~tisim.coupling.coupler.StaggeredCoupler` (``flow_period``, ``dem_wave``,
``update_section``, ``run``, ``restart``); :class:`~tisim.coupling.stone_porosity.StonePorosity`
(the stones' solid fractions on the flume grid, for the concurrent coupler to come).
"""
from .coupler import CouplingError, StaggeredCoupler
from .record import FlowRecord
from .section import change_areas, moved_more_than, porous_polygon, profile, swl_crossing, x_e
from .stone_porosity import StonePorosity

__all__ = ["CouplingError", "FlowRecord", "StaggeredCoupler", "StonePorosity", "change_areas", "moved_more_than", "porous_polygon",
           "profile", "swl_crossing", "x_e"]
