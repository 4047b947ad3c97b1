"""The stone model: 2D discrete elements (discs) with spring-dashpot contacts."""
from .model import StoneError, StoneModel
from .options import StoneOptions

__all__ = ["StoneModel", "StoneOptions", "StoneError"]
