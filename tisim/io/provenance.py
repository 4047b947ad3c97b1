"""Where a result came from: versions, machine, arch, precision, command line."""
from __future__ import annotations

import datetime as _dt
import platform
import socket
import sys


def versions() -> dict:
    import h5py
    import imageio
    import numpy
    import taichi

    from .. import __version__

    return {"tisim": __version__, "taichi": ".".join(map(str, taichi.__version__)) if isinstance(taichi.__version__, tuple) else str(taichi.__version__),
            "numpy": numpy.__version__, "h5py": h5py.__version__, "hdf5": h5py.version.hdf5_version,
            "imageio": imageio.__version__, "python": sys.version.split()[0]}


def provenance(case=None, command_line: str | None = None) -> dict:
    """A flat dict of strings for the results file's ``/provenance`` attributes."""
    from .. import runtime

    info = runtime.info()
    out = {"created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
           "host": socket.gethostname(), "platform": platform.platform(),
           "command_line": command_line if command_line is not None else " ".join(sys.argv)}
    out.update({f"version_{k}": v for k, v in versions().items()})
    if info is not None:
        out.update(arch_requested=info.requested_arch, arch=info.arch, precision=info.precision, device=info.device)
    if case is not None:
        out.update(case_name=case.name, case_text=case.text, case_resolved=case.resolved_json(),
                   seed=str(case.options.run.seed), quick=str(case.quick))
    return out
