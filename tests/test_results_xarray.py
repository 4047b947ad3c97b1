"""Results as xarray sees them (issue 16, part 1): every group of a flume and of a stone result
opens as an ``xarray.Dataset`` with named dimensions, its coordinates and units; netCDF readers
(h5netcdf) see the same dimension names from the HDF5 dimension scales.  The coupled result's
groups are checked in test_coupler.py on its module run."""
import h5py
import numpy as np
import pytest

xr = pytest.importorskip("xarray")

from tisim.io.results import open_results  # noqa: E402
from tisim.scene import Scene  # noqa: E402
from tisim.simulation import Simulation  # noqa: E402

from bad_inputs import STONES  # noqa: E402  (a small stone case: discs falling in a box for 0.1 s)


def groups_with_data(path):
    """Every group of the file that holds a dataset (the provenance holds none)."""
    out = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Group) and any(isinstance(v, h5py.Dataset) for v in obj.values()):
                out.append(name)
        f.visititems(visit)
    return out


def check_every_group(path, want_groups):
    """Each group opens; every axis is named; a record's time is its coordinate and equals the
    stored one; every variable keeps its units; coordinates have their lengths."""
    groups = groups_with_data(path)
    assert set(want_groups) <= set(groups), f"expected groups {want_groups}, the file has {groups}"
    with open_results(path) as r:
        for g in groups:
            ds = r.to_xarray(g)
            for name, v in ds.data_vars.items():
                assert not any(d.endswith(("_dim0", "_dim1", "_dim2")) for d in v.dims), \
                    f"{g}/{name}: unnamed axes {v.dims}"
                assert "units" in v.attrs, f"{g}/{name} lost its units"
            if "time" in r.f[g] and r.f[g]["time"].maxshape[0] is None:
                assert "time" in ds.coords, f"{g}: the record's time is a coordinate"
                assert np.array_equal(ds["time"].values, r.f[g]["time"][...]), f"{g}: time as stored"
            for d, n in ds.sizes.items():
                if d in ds.coords:
                    assert ds.coords[d].size == n
    return groups


def test_a_flume_result_opens_in_xarray_group_by_group(tmp_path):
    from tisim.case import load_case

    Simulation(Scene(load_case("dam_break", quick=True)).build(), tmp_path / "f", log=lambda m: None).run()
    path = tmp_path / "f" / "result.h5"
    check_every_group(path, ["flume", "flume/snapshots", "flume/diagnostics"])
    with open_results(path) as r:
        snap = r.to_xarray("flume/snapshots")
        static = r.to_xarray("flume")
        nx, nz = r.attrs("flume")["nx"], r.attrs("flume")["nz"]
    assert snap["F"].dims == ("time", "xc", "zc") and snap["u"].dims == ("time", "xf", "zc")
    assert snap["w"].dims == ("time", "xc", "zf")
    assert snap.sizes["xc"] == nx and snap.sizes["xf"] == nx + 1 and snap.sizes["zf"] == nz + 1
    assert snap["u"].attrs["units"] == "m/s" and snap["F"].attrs["long_name"] == "VOF fraction of water"
    assert np.allclose(np.diff(snap["xc"].values), static.attrs["dx"]), "cell centres one dx apart"
    # the water volume from the xarray view is the stored diagnostics' (first snapshot: the initial one)
    vol = float((snap["F"].isel(time=0) * static["gamma_v"]).sum()) * static.attrs["dx"] * static.attrs["dz"]
    assert vol == pytest.approx(static.attrs["volume0"], rel=1e-6)
    # a netCDF reader sees the same dimension names (HDF5 dimension scales)
    pytest.importorskip("h5netcdf")
    nc = xr.open_dataset(path, group="flume/snapshots", engine="h5netcdf", phony_dims="sort")
    assert nc["F"].dims == ("time", "xc", "zc") and nc["u"].dims == ("time", "xf", "zc")
    assert np.array_equal(nc["time"].values, snap["time"].values)
    nc.close()


def test_a_stone_result_opens_in_xarray_group_by_group(tmp_path):
    Simulation(Scene.from_case(STONES).build(), tmp_path / "s", log=lambda m: None).run()
    path = tmp_path / "s" / "result.h5"
    check_every_group(path, ["stones", "stones/snapshots", "stones/diagnostics"])
    with open_results(path) as r:
        snap = r.to_xarray("stones/snapshots")
        static = r.to_xarray("stones")
    n = static.sizes["stone"]
    assert snap["pos"].dims == ("time", "stone", "xz") and snap.sizes["stone"] == n
    assert snap["omega"].dims == ("time", "stone") and snap["vel"].attrs["units"] == "m/s"
    assert static["radius"].dims == ("stone",) and static["radius"].attrs["units"] == "m"
    assert np.array_equal(snap["pos"].isel(time=0).values, static["initial_pos"].values), \
        "the first snapshot is the initial position"
