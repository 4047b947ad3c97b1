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
        grids.append(f'<Grid Name="flume" GridType="Uniform"><Time Value="{float(t)!r}"/>'
                     f'<Topology TopologyType="Quadrilateral" NumberOfElements="{nc}">'
                     f'{_item(h5name, "/flume/cells", cells.shape, "Int")}</Topology>'
                     f'<Geometry GeometryType="XYZ">{_item(h5name, "/flume/points", points.shape)}</Geometry>'
                     + "".join(attrs) + "</Grid>")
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
        grids.append(f'<Grid Name="stones" GridType="Uniform"><Time Value="{float(t)!r}"/>'
                     f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1">'
                     f'{_item(h5name, "/stones/topology", (n,), "Int")}</Topology>'
                     f'<Geometry GeometryType="XYZ">{_item(h5name, g["points"].name, (n, 3))}</Geometry>'
                     + "".join(attrs) + "</Grid>")
    return _xdmf("stones", grids), len(rows)


def export_xdmf(result, prefix) -> dict:
    """Write PREFIX.h5, PREFIX_flume.xdmf and / or PREFIX_stones.xdmf from ``result`` (a
    result.h5); returns {"files": [...], "flume_times": n, "stone_times": n}."""
    from .results import open_results

    prefix = Path(prefix)
    prefix.parent.mkdir(parents=True, exist_ok=True)
    h5path = prefix.with_suffix(".h5")
    written, counts = [], {}
    with open_results(result) as res, h5py.File(h5path, "w") as out:
        for name, build in (("flume", _flume), ("stones", _stones)):
            got = build(res, out, h5path.name)
            if got is None:
                continue
            text, n = got
            path = prefix.parent / f"{prefix.name}_{name}.xdmf"
            path.write_text(text)
            written.append(path)
            counts[f"{'flume' if name == 'flume' else 'stone'}_times"] = n
    if not written:
        h5path.unlink(missing_ok=True)
        raise InputError(f"{result}: no flume or stone snapshots to export (/flume/snapshots, /stones/snapshots "
                         "or /stages/K/states)")
    return dict(files=[h5path] + written, **counts)
