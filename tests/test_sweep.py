"""Sweeps on Dask (issue 16, part 3): `tisim sweep` runs every member (option values x seeds) as
a normal run in its own folder on a dask.distributed LocalCluster, reuses finished members,
records a failing member without stopping, and writes the summary tables."""
import csv
import json

import h5py
import pytest

pytest.importorskip("distributed")

from tisim.cli import main  # noqa: E402
from tisim.sweep import members, parse_set  # noqa: E402

from test_results_xarray import STONES  # noqa: E402


def test_members_are_every_combination_times_the_seeds():
    m = members({"stones.contact.friction": [0.3, 0.6], "stones.density": [2650.0]}, seeds=2)
    assert [x["name"] for x in m] == ["friction=0.3_density=2650.0_seed1", "friction=0.3_density=2650.0_seed2",
                                      "friction=0.6_density=2650.0_seed1", "friction=0.6_density=2650.0_seed2"]
    assert m[1]["overrides"] == {"run": {"seed": 2}, "stones": {"contact": {"friction": 0.3}, "density": 2650.0}}
    assert parse_set("a.b=1, 2.5,true") == ("a.b", [1, 2.5, True])
    assert parse_set('c.d=porous,"drag"') == ("c.d", ["porous", "drag"]), "a bare word is its string"
    from tisim.errors import InputError

    with pytest.raises(InputError, match="neither TOML"):
        parse_set("a.b=[1")


def test_a_sweep_of_four_tiny_members_on_a_local_cluster(tmp_path, capsys):
    """2 friction values x 2 seeds of a small stone case, 2 workers; then the same sweep again
    (every member reused, nothing rerun), then with a value the case refuses at run time."""
    case = tmp_path / "small.toml"
    case.write_text(STONES)
    out = tmp_path / "sw"
    argv = ["sweep", str(case), "--set", "stones.contact.friction=0.3,0.6", "--seeds", "2", "--out", str(out),
            "--workers", "2"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "4 members: 4 finished (0 reused)" in text, text
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [r["member"] for r in rows] == ["friction=0.3_seed1", "friction=0.3_seed2", "friction=0.6_seed1",
                                           "friction=0.6_seed2"]
    for r in rows:
        with h5py.File(out / r["member"] / "result.h5", "r") as f:
            assert f.attrs["status"] == "finished", "each member is a normal run in its own folder"
        assert float(r["stones_kinetic_energy"]) >= 0.0
    assert rows[0]["seed"] == "1" and rows[1]["seed"] == "2"
    with h5py.File(out / "summary.h5", "r") as f:
        assert set(f["by_value/stones.contact.friction"].keys()) == {"0.3", "0.6"}
        st = json.loads(f["by_value/stones.contact.friction/0.3"].attrs["stones_max_overlap"])
        assert st["n"] == 2
    assert (out / "sweep.png").exists()
    # again: every member found finished with the same options, none rerun
    assert main(argv) == 0
    assert "4 members: 4 finished (4 reused)" in capsys.readouterr().out
    # a member whose run is stopped by a guard is recorded as failed, the other still runs
    bad = ["sweep", str(case), "--set", "guards.max_speed=1e-6,100", "--out", str(tmp_path / "bad"), "--workers", "2"]
    assert main(bad) == 3, "not every member finished"
    text = capsys.readouterr().out
    rows = {r["member"]: r for r in csv.DictReader(open(tmp_path / "bad" / "summary.csv"))}
    assert rows["max_speed=1e-06_seed1"]["status"] == "failed" and "max_speed" in rows["max_speed=1e-06_seed1"]["message"]
    assert rows["max_speed=100_seed1"]["status"] == "finished", text


def test_a_member_whose_process_dies_is_recorded_as_failed(tmp_path, monkeypatch):
    """Each member runs in a child process; one that ends without writing its record (here the
    interpreter itself fails: /bin/false) is a failed row with the exit status, kept on disk."""
    import sys

    from tisim.sweep import run_member

    case = tmp_path / "small.toml"
    case.write_text(STONES)
    m = members({"stones.contact.friction": [0.3]}, seeds=1)[0]
    monkeypatch.setattr(sys, "executable", "/bin/false")
    row = run_member(str(case), m, str(tmp_path / "sw"))
    assert row["status"] == "failed" and "ended with status 1" in row["message"], row
    assert json.loads((tmp_path / "sw" / m["name"] / "member.json").read_text())["status"] == "failed"


def test_a_member_left_running_by_its_worker_stops_with_a_checkpoint(tmp_path):
    """A member's child process whose parent (the Dask worker) is gone is not left running: it
    takes SIGTERM, finishes the step, keeps its checkpoint and records itself as interrupted
    (here the parent is a shell that exits once the run has begun writing)."""
    import subprocess
    import sys
    import time

    case = tmp_path / "small.toml"
    case.write_text(STONES)
    m = members({"run.end_time": [1.0e4]}, seeds=1)[0]  # far longer than the test waits
    out = tmp_path / "sw"
    job = json.dumps(dict(case=str(case), member=m, out=str(out), quick=False, threads=1))
    folder = out / m["name"]
    script = (f'"{sys.executable}" -m tisim.sweep "$0" & while [ ! -f "{folder}/result.h5" ]; do sleep 0.2; done; '
              "sleep 1")
    t0 = time.perf_counter()
    subprocess.run(["sh", "-c", script, job], check=True, timeout=300)
    record = folder / "member.json"
    while not record.exists() and time.perf_counter() - t0 < 300:
        time.sleep(0.5)
    row = json.loads(record.read_text())
    assert row["status"] == "interrupted" and "SIGTERM" in row["message"], row
    assert (folder / "checkpoint.h5").exists(), "the interrupted member keeps its checkpoint"
    assert row["time"] < 1.0e4


def test_a_sweep_with_an_unknown_key_is_refused_before_anything_runs(tmp_path, capsys):
    case = tmp_path / "small.toml"
    case.write_text(STONES)
    out = tmp_path / "never"
    assert main(["sweep", str(case), "--set", "stones.contact.frictoin=0.3,0.6", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "frictoin" in err, err
    assert not out.exists(), "nothing is written for a refused sweep"
