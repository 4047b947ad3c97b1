"""Offscreen rendering (matplotlib's Agg backend: no display, no GPU): frames, animations, plots."""
from .animation import write_animation
from .frames import Frame, stone_frame

__all__ = ["Frame", "stone_frame", "write_animation"]
