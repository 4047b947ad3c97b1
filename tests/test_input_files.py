"""Files given by the user: a case file, a checkpoint, a results file that is missing, of the wrong
kind, truncated or damaged is refused with one line naming the file and saying what it is
(InputFileError), never a traceback from h5py or a UnicodeDecodeError; a checkpoint is verified
against its checksum before anything in it is used (issue 12, items 3, 6, 7)."""
import os
import shutil

import h5py
import numpy as np
import pytest

from tisim import options as options_module
from tisim.case import CaseOptions, load_case, packaged_scenes
from tisim.errors import InputError, InputFileError
from tisim.io.checkpoint import load_checkpoint, save_checkpoint, verify_checkpoint
from tisim.io.results import ResultsWriter, open_results
from tisim.options import CaseError, describe, read_toml
from tisim.render.replay import render_results
from tisim.scene import Scene
from tisim.simulation import Simulation

from test_simulation import SMALL

DAMAGED_TEXT = ("its contents do not match the checksum written with it: the file was changed or damaged after "
                "it was written; use another checkpoint (checkpoint_stage<k>.h5) or rerun")


def one_line(err) -> str:
    msg = str(err.value)
    assert "\n" not in msg, f"one line: {msg!r}"
    return msg


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A tiny stone run: its result.h5 (2 snapshots) and checkpoint.h5."""
    out = tmp_path_factory.mktemp("run") / "out"
    text = SMALL.replace("end_time = 0.2", "end_time = 0.02").replace("frames_every = 0.1", "frames_every = 0.0")
    summary = Simulation(Scene.from_case(text).build(), out, log=lambda m: None).run()
    assert summary.status == "finished"
    assert (out / "checkpoint.h5").exists() and (out / "result.h5").exists()
    return out


@pytest.fixture
def toml_file(tmp_path):
    p = tmp_path / "case.toml"
    p.write_text(SMALL)
    return p


def copy_with(src, dst, *, truncate=None, noise_at=None, noise=50_000):
    shutil.copyfile(src, dst)
    if truncate is not None:
        os.truncate(dst, truncate)
    if noise_at is not None:
        with open(dst, "r+b") as fh:
            fh.seek(noise_at)
            fh.write(np.random.default_rng(12).bytes(noise))
    return dst


# --------------------------------------------------------------------------- case files
CASE_FILES = {
    "image.png": (b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4, "is a PNG image, not a TOML case file"),
    "data.bin": (b"[run]\x00\x01\x02" * 100, "is a binary file, not a TOML case file"),
    "result.h5": (b"\x89HDF\r\n\x1a\n" + b"\x00" * 100,
                  "is an HDF5 file (a tisim result or checkpoint?), not a TOML case file"),
    "empty.h5": (b"", "is an HDF5 file (a tisim result or checkpoint?), not a TOML case file"),
    "latin1.toml": ('[run]\nname = "Gr\u00e9ve"\nend_time = 1.0\n'.encode("latin-1"),
                    "is not UTF-8 text (byte 0xe9 at offset 16); a case file is TOML in UTF-8"),
    "utf16.toml": ("[run]\nend_time = 1.0\n".encode("utf-16"), "is UTF-16 text"),
}


@pytest.mark.parametrize("name", sorted(CASE_FILES))
def test_a_case_file_that_is_no_toml_text_is_refused_in_one_line(tmp_path, name):
    data, says = CASE_FILES[name]
    p = tmp_path / name
    p.write_bytes(data)
    for reader in (load_case, read_toml):
        with pytest.raises(InputFileError) as err:
            reader(str(p))
        assert one_line(err).startswith(f"{p}: ") and says in str(err.value)
        assert not isinstance(err.value.__cause__, UnicodeDecodeError)


def test_a_folder_or_an_unreadable_file_is_no_case_file(tmp_path, monkeypatch):
    with pytest.raises(InputFileError) as err:
        load_case(str(tmp_path))
    assert one_line(err) == f"{tmp_path}: is a folder, not a case file"
    p = tmp_path / "locked.toml"
    p.write_text(SMALL)

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(options_module, "open", refuse, raising=False)  # root reads a chmod 000 file
    with pytest.raises(InputFileError) as err:
        load_case(p)
    assert one_line(err) == f"{p}: cannot be read (Permission denied)"


def test_invalid_toml_in_a_file_is_still_a_case_error(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[run\nend_time = 1\n")
    with pytest.raises(CaseError) as err:
        load_case(p)
    assert err.value.problems[0].startswith("not valid TOML:") and str(p) in str(err.value)


def test_an_unknown_case_name_lists_the_packaged_cases_and_suggests_one(tmp_path):
    for source in ("revetmnt", "revetmnt.toml", tmp_path / "revetmnt.toml"):
        with pytest.raises(InputFileError) as err:
            load_case(source)
        msg = one_line(err)
        assert not isinstance(err.value, FileNotFoundError)
        assert msg.startswith(f"{source}: no such case file or packaged case (packaged: ")
        assert all(name in msg for name in packaged_scenes())
        assert msg.endswith("; did you mean 'revetment'?")
    with pytest.raises(InputFileError) as err:
        load_case("zzzzqqq")
    assert "did you mean" not in one_line(err)


def test_case_files_scene_names_and_text_still_load(tmp_path, toml_file, monkeypatch):
    assert load_case(str(toml_file)).options.run.name == "small"
    assert load_case(toml_file).text == SMALL
    assert load_case(SMALL).name == "case text"
    crlf = tmp_path / "crlf.toml"
    crlf.write_bytes(b"\xef\xbb\xbf" + SMALL.replace("\n", "\r\n").encode())
    assert load_case(crlf).text == SMALL, "a BOM and CRLF line ends read as before"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "revetment").mkdir()  # e.g. tisim run revetment --out revetment, then again
    assert load_case("revetment").name.endswith("scenes/revetment.toml"), "a packaged name wins over a folder"


# --------------------------------------------------------------------------- checkpoints
def small_models():
    return {"stones": dict(arrays={"st": np.arange(60.0).reshape(3, 4, 5), "ids": np.arange(7, dtype=np.int32),
                                   "flag": np.array([True, False]), "zero_d": np.float64(2.5)},
                           scalars={"time": 0.125, "step_count": 12}, rng={"state": [1, 2, 3]}),
            "flume": dict(arrays={"F": np.linspace(0.0, 1.0, 300_000)}, scalars={"time": 1.0}, rng=None)}


def test_checkpoint_round_trip_with_attributes(tmp_path):
    models = small_models()
    p = save_checkpoint(tmp_path / "ck" / "checkpoint.h5", models, {"frame_index": 3}, "[run]\nend_time = 1.0\n",
                        fingerprint="abc", n_stones=9, precise=True, history=[1, 2])
    assert not p.with_name(p.name + ".tmp").exists(), "written to a temporary file, then renamed"
    ck = load_checkpoint(p)
    assert ck["attrs"] == {"fingerprint": "abc", "n_stones": 9, "precise": True, "history": [1, 2]}
    assert ck["simulation"] == {"frame_index": 3} and ck["case_text"] == "[run]\nend_time = 1.0\n"
    assert set(ck["models"]) == {"stones", "flume"}
    for name, sd in models.items():
        got = ck["models"][name]
        assert got["scalars"] == sd["scalars"] and got["rng"] == sd["rng"]
        assert set(got["arrays"]) == set(sd["arrays"])
        for k, v in sd["arrays"].items():
            assert np.array_equal(got["arrays"][k], v) and got["arrays"][k].dtype == np.asarray(v).dtype
    head = verify_checkpoint(p)
    assert "models" not in head and head["attrs"]["fingerprint"] == "abc" and len(head["checksum"]) == 64
    with h5py.File(p, "r") as f:
        assert f.attrs["fingerprint"] == "abc", "extra attributes are root attributes"
    with pytest.raises(TypeError):
        save_checkpoint(tmp_path / "x.h5", models, {}, checksum="forged")


def test_a_real_checkpoint_verifies_and_saves_again_identically(run_dir, tmp_path):
    ck = load_checkpoint(run_dir / "checkpoint.h5")
    assert ck["models"]["stones"]["arrays"], "the stone state is there"
    again = save_checkpoint(tmp_path / "again.h5", ck["models"], ck["simulation"], ck["case_text"])
    assert verify_checkpoint(again)["checksum"] == ck["checksum"], "the checksum depends on the contents only"


def _damaged(run_dir, tmp_path):
    real = run_dir / "checkpoint.h5"
    size = real.stat().st_size
    big = save_checkpoint(tmp_path / "big.h5", small_models(), {"frame_index": 0}, "[run]\n")
    edited = copy_with(real, tmp_path / "edited.h5")
    with h5py.File(edited, "r+") as f:
        d = f["models/stones/arrays/st"]
        v = d[...]
        v.flat[3] += 1e-9
        d[...] = v
    unsigned = copy_with(real, tmp_path / "unsigned.h5")
    with h5py.File(unsigned, "r+") as f:
        del f.attrs["checksum"]
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.zeros(3)
    png = tmp_path / "frame.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 64)
    return {
        "truncated to half": (copy_with(real, tmp_path / "half.h5", truncate=size // 2),
                              f"is truncated: {size // 2} of its {size} bytes are there"),
        "50 kB of noise in the middle": (copy_with(real, tmp_path / "noise.h5", noise_at=size // 2), "damaged"),
        "50 kB of noise in a large checkpoint's data": (
            copy_with(big, tmp_path / "noise_big.h5", noise_at=big.stat().st_size // 2), DAMAGED_TEXT),
        "one value changed through h5py": (edited, DAMAGED_TEXT),
        "no checksum": (unsigned, "has no checksum"),
        "a result": (run_dir / "result.h5", "is a tisim result (result.h5), not a checkpoint; continue a run "
                                            "with the checkpoint.h5 beside it"),
        "a case file": (tmp_path / "case.toml", "is a TOML case file, not a checkpoint"),
        "missing": (tmp_path / "nothing.h5", "no such checkpoint file"),
        "a folder": (run_dir, "is a folder, not a checkpoint file; the run's checkpoint is "
                              f"{run_dir / 'checkpoint.h5'}"),
        "another HDF5 file": (foreign, "is an HDF5 file but not a tisim checkpoint"),
        "an image": (png, "is not an HDF5 file, so not a tisim checkpoint"),
    }


def test_damaged_or_wrong_checkpoints_are_refused_naming_the_file(run_dir, tmp_path, toml_file):
    cases = _damaged(run_dir, tmp_path)
    for what, (path, says) in cases.items():
        for reader in (load_checkpoint, verify_checkpoint):
            with pytest.raises(InputFileError) as err:
                reader(path)
            msg = one_line(err)
            assert msg.startswith(f"{path}: ") and says in msg, f"{what}: {msg}"
    # the run loop refuses it before building anything
    with pytest.raises(InputFileError, match="checksum"):
        Simulation.restart(cases["one value changed through h5py"][0], tmp_path / "restart", log=lambda m: None)
    assert not (tmp_path / "restart").exists()


# --------------------------------------------------------------------------- results
def test_open_results_refuses_what_is_not_a_tisim_result(run_dir, tmp_path, toml_file):
    res = run_dir / "result.h5"
    size = res.stat().st_size
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f.attrs["format"] = "netcdf-ish"
    cases = {
        tmp_path / "none.h5": "no such result file",
        run_dir: f"is a folder, not a result file; the run's result is {res}",
        copy_with(res, tmp_path / "half.h5", truncate=size // 2): f"is truncated: {size // 2} of its {size} bytes",
        toml_file: "is a TOML case file, not a result",
        run_dir / "checkpoint.h5": "is a tisim checkpoint, not a result; the run's result is the result.h5 beside it",
        foreign: "is an HDF5 file but not a tisim result (format 'netcdf-ish', expected 'tisim-results-1')",
    }
    for path, says in cases.items():
        with pytest.raises(InputFileError) as err:
            open_results(path)
        msg = one_line(err)
        assert msg.startswith(f"{path}: ") and says in msg, msg


@pytest.mark.parametrize("status", ["running", "finished", "failed", "interrupted", "stopped"])
def test_a_result_opens_whatever_its_status(tmp_path, status):
    w = ResultsWriter(tmp_path / "result.h5")
    w.append("stones/snapshots", 0.0, pos=np.zeros((2, 2)))
    w.close(status if status != "running" else None, "why")
    with open_results(tmp_path / "result.h5") as res:
        assert res.status == status and len(res.times("stones/snapshots")) == 1


# --------------------------------------------------------------------------- render
def test_render_refuses_bad_arguments_and_files_before_writing_anything(run_dir, tmp_path, toml_file):
    res = run_dir / "result.h5"
    out = tmp_path / "replay"
    allowed = "'speed', 'radius', 'displacement', 'omega', 'fixed', 'none'"
    for quantity, hint in (("colour", ""), ("sped", "; did you mean 'speed'?")):
        with pytest.raises(InputError) as err:
            render_results(res, out, quantity=quantity)
        assert not isinstance(err.value, InputFileError)
        assert one_line(err) == (f"--color: got {quantity!r}; a stones result's frames are coloured by one of "
                                 f"{allowed}{hint}")
    for every in (0, -1):
        with pytest.raises(InputError, match=rf"^--every: got {every}; expected an integer >= 1"):
            render_results(res, out, every=every)
    flume_like = tmp_path / "flume.h5"
    w = ResultsWriter(flume_like)
    w.append("flume/snapshots", 0.0, F=np.zeros((2, 2), np.float32))
    w.close("finished")
    with pytest.raises(InputError) as err:
        render_results(flume_like, out, quantity="radius")
    assert one_line(err) == ("--color: got 'radius'; a flume result's frames are coloured by one of "
                             "'F', 'p', 'speed', 'porosity'")
    empty = tmp_path / "empty.h5"
    ResultsWriter(empty).close("failed", "stopped at once")
    no_rows = tmp_path / "no_rows.h5"
    w = ResultsWriter(no_rows)
    w.append_many("stones/snapshots", np.zeros(0), pos=np.zeros((0, 2, 2)))
    w.f.require_group("stones/snapshots").create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8")
    w.close("failed")
    size = res.stat().st_size
    files = {
        tmp_path / "missing.h5": "no such result file",
        copy_with(res, tmp_path / "half.h5", truncate=size // 2): "is truncated",
        toml_file: "is a TOML case file, not a result",
        run_dir / "checkpoint.h5": "is a tisim checkpoint, not a result",
        empty: "holds no stone or flume snapshots to render",
        no_rows: "holds no snapshots to render",
    }
    for path, says in files.items():
        with pytest.raises(InputFileError) as err:
            render_results(path, out)
        msg = one_line(err)
        assert msg.startswith(f"{path}: ") and says in msg, msg
    assert not out.exists(), "nothing is written before the checks pass"


def test_render_of_a_good_result_still_writes_frames(run_dir, tmp_path):
    out = render_results(run_dir / "result.h5", tmp_path / "replay", every=2, quantity="radius")
    assert sorted(p.name for p in out.iterdir()) == ["frame_00000.png"]


# --------------------------------------------------------------------------- reference
def test_the_case_reference_shows_units_bounds_choices_lengths_and_defaults():
    lines = describe(CaseOptions)
    for want in ("  run.end_time = required [s] (>= 0)  simulated time to stop at",
                 "  output.animation = 'gif' (one of 'gif', 'mp4', 'none')  animation made from the frames at the end",
                 "  guards.max_overlap = 0.1 (> 0 and < 1)  largest allowed overlap",
                 "  output.frame_width_px = 960 (>= 64 and <= 8192)  frame width in pixels",
                 "  stones.fill.region = required [m] (at least 3 points [x, z])  polygon",
                 "  stones.domain.x = required [m] (2 numbers)  x_min, x_max",
                 "  run.name = 'case'  case name used in output names"):
        assert any(line.startswith(want) for line in lines), want
