"""tisim: a coupled porous-VOF wave flume and 2D DEM of stones, on Taichi.

Public API: ``init``, ``load_case``, ``Scene``, ``Simulation``, ``open_results``.
"""
import os as _os

__version__ = "0.1.0"
_os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")  # keep stdout for tisim's own output

from .runtime import init, info as runtime_info  # noqa: E402,F401
from .case import load_case  # noqa: E402,F401
from .io.results import open_results  # noqa: E402,F401
from .scene import Scene  # noqa: E402,F401
from .simulation import Simulation, SimulationError  # noqa: E402,F401

__all__ = ["init", "runtime_info", "load_case", "Scene", "Simulation", "SimulationError", "open_results"]
