"""Results (HDF5), checkpoints and provenance."""
from .checkpoint import load_checkpoint, save_checkpoint
from .results import Results, ResultsWriter, open_results

__all__ = ["Results", "ResultsWriter", "open_results", "save_checkpoint", "load_checkpoint"]
