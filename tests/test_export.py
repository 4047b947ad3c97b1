"""ParaView export (issue 16, part 2): `tisim export RESULT` writes XDMF 3 time series with HDF5
heavy data; read back with an independent reader (meshio's XDMF time-series reader), the times
and values are the result's."""
import numpy as np
import pytest

meshio = pytest.importorskip("meshio")

from tisim.cli import main  # noqa: E402
from tisim.io.results import open_results  # noqa: E402
from tisim.scene import Scene  # noqa: E402
from tisim.simulation import Simulation  # noqa: E402

from test_results_xarray import STONES  # noqa: E402


def read_series(path):
    """meshio's reading: points, cells, and (time, point_data, cell_data) per stored time."""
    with meshio.xdmf.TimeSeriesReader(path) as r:
        points, cells = r.read_points_cells()
        steps = [r.read_data(k) for k in range(r.num_steps)]
    return points, cells, steps


def test_flume_export_reads_back_with_meshio(tmp_path, capsys):
    from tisim.case import load_case

    Simulation(Scene(load_case("dam_break", quick=True)).build(), tmp_path / "f", log=lambda m: None).run()
    result = tmp_path / "f" / "result.h5"
    assert main(["export", str(result), "--out", str(tmp_path / "pv" / "db")]) == 0
    assert "flume times" in capsys.readouterr().out
    points, cells, steps = read_series(tmp_path / "pv" / "db_flume.xdmf")
    with open_results(result) as r:
        snap = r.to_xarray("flume/snapshots")
        nx, nz = r.attrs("flume")["nx"], r.attrs("flume")["nz"]
        gv = r["flume/gamma_v"][...]
    assert cells[0].type == "quad" and len(cells[0].data) == nx * nz
    assert points.shape == ((nx + 1) * (nz + 1), 3)
    assert [t for t, _, _ in steps] == pytest.approx(snap["time"].values.tolist(), abs=0.0), "every stored time"
    last_t, _, cd = steps[-1]
    F = snap["F"].isel(time=-1).values.ravel()
    assert np.array_equal(cd["F"][0], F.astype(float)), "F per cell as stored (cell i, k in x-major order)"
    assert np.array_equal(cd["gamma_v"][0], gv.ravel())
    u = snap["u"].isel(time=-1).values.astype(float)
    assert np.allclose(cd["velocity"][0][:, 0], (0.5 * (u[:-1] + u[1:])).ravel()), "u at the cell centre"
    # the quad of cell (i, k) spans its faces: x from xf[i] to xf[i+1], z from zf[k] to zf[k+1]
    q = cells[0].data[3 * nz + 2]
    assert points[q][:, 0].min() == pytest.approx(snap["xf"].values[3]) and \
        points[q][:, 1].max() == pytest.approx(snap["zf"].values[3])


def test_stone_export_reads_back_with_meshio(tmp_path):
    Simulation(Scene.from_case(STONES).build(), tmp_path / "s", log=lambda m: None).run()
    result = tmp_path / "s" / "result.h5"
    assert main(["export", str(result), "--out", str(tmp_path / "pv" / "st")]) == 0
    assert not (tmp_path / "pv" / "st_flume.xdmf").exists(), "a stone result has no flume file"
    points, cells, steps = read_series(tmp_path / "pv" / "st_stones.xdmf")
    with open_results(result) as r:
        snap = r.to_xarray("stones/snapshots")
        radius = r["stones/radius"][...]
    assert [t for t, _, _ in steps] == pytest.approx(snap["time"].values.tolist(), abs=0.0)
    for k, (t, pd, _) in enumerate(steps):
        assert np.array_equal(pd["position"][:, :2], snap["pos"].values[k]), f"positions at t = {t}"
        assert np.array_equal(pd["velocity"][:, :2], snap["vel"].values[k])
        assert np.array_equal(pd["radius"], radius)


def test_export_of_a_file_without_snapshots_is_refused(tmp_path, capsys):
    import h5py

    p = tmp_path / "empty.h5"
    with h5py.File(p, "w") as f:
        f.attrs["format"] = "tisim-results-1"
        f.attrs["status"] = "finished"
    assert main(["export", str(p), "--out", str(tmp_path / "x")]) == 2
    assert "no flume or stone snapshots to export" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "missing.h5")]) == 2
    assert sorted(q.name for q in tmp_path.iterdir()) == ["empty.h5"], "a refused export writes nothing"


def test_export_never_writes_over_the_result_or_a_foreign_file(tmp_path, capsys):
    """--out pointing at the result itself, or at a file that is not an earlier export, is
    refused and the files are left as they were; an earlier export of the prefix is replaced."""
    Simulation(Scene.from_case(STONES).build(), tmp_path / "s", log=lambda m: None).run()
    result = tmp_path / "s" / "result.h5"
    before = result.read_bytes()
    assert main(["export", str(result), "--out", str(tmp_path / "s" / "result")]) == 2
    assert "is the result being exported" in capsys.readouterr().err
    assert result.read_bytes() == before, "the result is untouched"
    mine = tmp_path / "mine.h5"
    mine.write_bytes(b"not an export")
    assert main(["export", str(result), "--out", str(tmp_path / "mine")]) == 2
    assert "is not an earlier tisim export" in capsys.readouterr().err
    assert mine.read_bytes() == b"not an export"
    assert main(["export", str(result), "--out", str(tmp_path / "pv")]) == 0
    assert main(["export", str(result), "--out", str(tmp_path / "pv")]) == 0, "an earlier export is replaced"
