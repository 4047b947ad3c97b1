"""Export a result for ParaView: XDMF 3 time series with their heavy data in one HDF5 file.

``export_xdmf(result, prefix)`` writes, beside ``prefix``:

* ``PREFIX.h5``            the arrays the XDMF files point at;
* ``PREFIX_flume.xdmf``    the flume's snapshots (``/flume/snapshots``): the grid as quadrilateral
                           cells in the x-y plane of ParaView (y = the flume's z), cell data F,
                           p [Pa], velocity [m/s] (u and w averaged from the faces to the cell
                           centre, w as the second component), gamma_v; one grid per stored time;
* ``PREFIX_stones.xdmf``   the stones' snapshots (``/stones/snapshots``): points (x, z, 0) per
                           time with point data radius [m] (for ParaView's Glyph filter: scale by
                           radius), velocity [m/s], omega [rad/s], and the position itself.

A coupled result stores its stones per stage and wave (``/stages/K/states``, times in wave
periods): ``stones`` then holds those, time = K - 1 + t/T of the stage (a monotone axis over the
whole run).  XDMF 3 and HDF5 are what ParaView's XDMF readers (and meshio) read; the files refer
to ``PREFIX.h5`` by its name, so keep them together.  Returns the files written and the number
of times in each.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..errors import InputError


def _item(h5name: str, path: str, shape, number_type: str = "Float", precision: int = 8) -> str:
    dims = " ".join(str(int(s)) for s in shape)
    return (f'<DataItem Dimensions="{dims}" NumberType="{number_type}" Precision="{precision}" '
            f'Format="HDF">{h5name}:{path}</DataItem>')


def _attribute(name: str, center: str, kind: str, item: str) -> str:
    return f'<Attribute Name="{name}" AttributeType="{kind}" Center="{center}">{item}</Attribute>'


def _grid(name: str, t: float, topology: str, geometry: str, attributes: list[str]) -> str:
    """One time of a series: a uniform grid with its Time, Topology, Geometry and Attributes."""
    return (f'<Grid Name="{name}" GridType="Uniform"><Time Value="{float(t)!r}"/>{topology}'
            f'<Geometry GeometryType="XYZ">{geometry}</Geometry>' + "".join(attributes) + "</Grid>")


def _xdmf(name: str, grids: list[str]) -> str:
    return ('<?xml version="1.0"?>\n<Xdmf Version="3.0">\n<Domain>\n'
            f'<Grid Name="{name}" GridType="Collection" CollectionType="Temporal">\n' + "\n".join(grids)
            + "\n</Grid>\n</Domain>\n</Xdmf>\n")


def _flume(res, out: h5py.File, h5name: str) -> tuple[str, int] | None:
    if "flume/snapshots" not in res:
        return None
    xf, zf = res["flume/xf"][...], res["flume/zf"][...]
    nx, nz = len(xf) - 1, len(zf) - 1
    X, Z = np.meshgrid(xf, zf, indexing="ij")  # nodes [nx+1, nz+1]
    points = np.c_[X.ravel(), Z.ravel(), np.zeros(X.size)]
    i, k = np.meshgrid(np.arange(nx), np.arange(nz), indexing="ij")
    n0 = (i * (nz + 1) + k).ravel()  # node (i, k); cell (i, k) counter-clockwise in (x, z)
    cells = np.c_[n0, n0 + (nz + 1), n0 + (nz + 1) + 1, n0 + 1].astype(np.int64)
    out["flume/points"] = points
    out["flume/cells"] = cells
    out["flume/gamma_v"] = res["flume/gamma_v"][...].ravel()
    snap = res["flume/snapshots"]
    times = snap["time"][...]
    nc = nx * nz
    topology = (f'<Topology TopologyType="Quadrilateral" NumberOfElements="{nc}">'
                f'{_item(h5name, "/flume/cells", cells.shape, "Int")}</Topology>')
    grids = []
    for j, t in enumerate(times):
        u, w = snap["u"][j].astype(float), snap["w"][j].astype(float)
        vel = np.zeros((nx, nz, 3))
        vel[..., 0] = 0.5 * (u[:-1, :] + u[1:, :])
        vel[..., 1] = 0.5 * (w[:, :-1] + w[:, 1:])
        g = out.require_group(f"flume/step{j:06d}")
        g["F"] = snap["F"][j].astype(float).ravel()
        g["p"] = snap["p"][j].astype(float).ravel()
        g["velocity"] = vel.reshape(nc, 3)
        attrs = [_attribute("F", "Cell", "Scalar", _item(h5name, g["F"].name, (nc,))),
                 _attribute("p", "Cell", "Scalar", _item(h5name, g["p"].name, (nc,))),
                 _attribute("velocity", "Cell", "Vector", _item(h5name, g["velocity"].name, (nc, 3))),
                 _attribute("gamma_v", "Cell", "Scalar", _item(h5name, "/flume/gamma_v", (nc,)))]
        grids.append(_grid("flume", t, topology, _item(h5name, "/flume/points", points.shape), attrs))
    return _xdmf("flume", grids), len(times)


def _stone_rows(res):
    """(time, pos [N,2], vel [N,2], omega [N]) per stored stone state, and the radii."""
    if "stones/snapshots" in res:
        s = res["stones/snapshots"]
        rows = [(float(t), s["pos"][j], s["vel"][j], s["omega"][j]) for j, t in enumerate(s["time"][...])]
        return rows, res["stones/radius"][...]
    if "stages" in res:
        rows = []
        for name in sorted(res["stages"], key=int):
            g = res[f"stages/{name}"]
            if "states" not in g:
                continue
            s = g["states"]
            rows += [(int(name) - 1 + float(t), s["pos"][j], s["vel"][j], s["omega"][j])
                     for j, t in enumerate(s["time"][...])]
        return rows, res["section/radius"][...]
    return [], None


def _stones(res, out: h5py.File, h5name: str) -> tuple[str, int] | None:
    rows, radius = _stone_rows(res)
    if not rows:
        return None
    n = len(radius)
    out["stones/radius"] = np.asarray(radius, float)
    out["stones/topology"] = np.arange(n, dtype=np.int64)
    topology = (f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1">'
                f'{_item(h5name, "/stones/topology", (n,), "Int")}</Topology>')
    grids = []
    for j, (t, pos, vel, om) in enumerate(rows):
        g = out.require_group(f"stones/step{j:06d}")
        g["points"] = np.c_[pos, np.zeros(n)].astype(float)
        g["velocity"] = np.c_[vel, np.zeros(n)].astype(float)
        g["omega"] = np.asarray(om, float)
        attrs = [_attribute("radius", "Node", "Scalar", _item(h5name, "/stones/radius", (n,))),
                 _attribute("velocity", "Node", "Vector", _item(h5name, g["velocity"].name, (n, 3))),
                 _attribute("omega", "Node", "Scalar", _item(h5name, g["omega"].name, (n,))),
                 _attribute("position", "Node", "Vector", _item(h5name, g["points"].name, (n, 3)))]
        grids.append(_grid("stones", t, topology, _item(h5name, g["points"].name, (n, 3)), attrs))
    return _xdmf("stones", grids), len(rows)


def _has_stones(res) -> bool:
    return "stones/snapshots" in res or ("stages" in res and any("states" in res[f"stages/{k}"]
                                                                 for k in res["stages"]))


def _refuse_foreign(path: Path, result: Path, h5name: str):
    """Refuse to write over the result itself or over a file that is not an earlier export."""
    if not path.exists():
        return
    if path.resolve() == result.resolve():
        raise InputError(f"export: {path} is the result being exported; choose another --out")
    if path.suffix == ".h5":
        try:
            with h5py.File(path, "r") as f:
                ours = "tisim_export" in f.attrs
        except OSError:
            ours = False
    else:
        text = path.read_text(errors="replace")[:4000]
        ours = '<Xdmf Version="3.0">' in text and f"{h5name}:" in text
    if not ours:
        raise InputError(f"export: {path} exists and is not an earlier tisim export; choose another --out "
                         "(nothing was written)")


def export_xdmf(result, prefix) -> dict:
    """Write PREFIX.h5, PREFIX_flume.xdmf and / or PREFIX_stones.xdmf from ``result`` (a
    result.h5); returns {"files": [...], "flume_times": n, "stone_times": n}.  Refused before
    anything is written (:class:`~tisim.errors.InputError`) when the result has nothing to
    export or a target file is the result itself or not an earlier export (an export of the same
    prefix is replaced)."""
    from .results import open_results

    result, prefix = Path(result), Path(prefix)
    h5path = prefix.parent / f"{prefix.name}.h5"
    targets = {"flume": prefix.parent / f"{prefix.name}_flume.xdmf",
               "stones": prefix.parent / f"{prefix.name}_stones.xdmf"}
    with open_results(result) as res:
        wanted = [name for name, has in (("flume", "flume/snapshots" in res), ("stones", _has_stones(res))) if has]
    if not wanted:
        raise InputError(f"{result}: no flume or stone snapshots to export (/flume/snapshots, /stones/snapshots "
                         "or /stages/K/states)")
    for path in [h5path] + [targets[n] for n in wanted]:
        _refuse_foreign(path, result, h5path.name)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    written, counts = [], {}
    with open_results(result) as res, h5py.File(h5path, "w") as out:
        out.attrs["tisim_export"] = str(result)
        for name, build in (("flume", _flume), ("stones", _stones)):
            if name not in wanted:
                continue
            text, n = build(res, out, h5path.name)
            targets[name].write_text(text)
            written.append(targets[name])
            counts[f"{'flume' if name == 'flume' else 'stone'}_times"] = n
    return dict(files=[h5path] + written, **counts)
