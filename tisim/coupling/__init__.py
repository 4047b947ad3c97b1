"""Flume <-> stones: the one-period flow record and the section (the paper's hand-over).

The staggered coupler that alternates the two models is not built yet (issue 5); what is here
is tested on its own: :class:`~tisim.coupling.record.FlowRecord` (capture from a flume, HDF5,
sampled by the stone kernel) and :mod:`~tisim.coupling.section` (profile, x_e, areas, porous
polygon).
"""
from .record import FlowRecord
from .section import change_areas, moved_more_than, porous_polygon, profile, swl_crossing, x_e

__all__ = ["FlowRecord", "change_areas", "moved_more_than", "porous_polygon", "profile", "swl_crossing", "x_e"]
