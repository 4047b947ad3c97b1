"""Wave theories (public API): ``Stokes5``, ``LinearWave``, ``StreamFunctionWave``.  See
:mod:`tisim.flume.waves`."""
from .flume.waves import LinearWave, StreamFunctionWave, Stokes5, WaveValidityWarning, linear_wavenumber, make_wave

__all__ = ["Stokes5", "LinearWave", "StreamFunctionWave", "WaveValidityWarning", "linear_wavenumber", "make_wave"]
