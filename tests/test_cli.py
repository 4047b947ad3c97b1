"""The command line: info, cases, and a quick run end to end in a fresh process."""
import re
import subprocess
import sys

import h5py
import pytest


def tisim(*args, cwd=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "tisim.cli", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def test_info_names_versions_arch_precision_device():
    r = tisim("info")
    assert r.returncode == 0, r.stderr
    for word in ("tisim", "taichi", "numpy", "h5py", "arch", "precision", "device"):
        assert word in r.stdout, f"tisim info lacks {word}"
    assert "float64" in r.stdout


def test_gpu_request_falls_back_to_cpu_with_a_warning():
    """--arch gpu on a machine with no GPU (a software Vulkan rasteriser such as llvmpipe does not
    count) runs on the CPU with one warning naming what was found; `tisim info` says why."""
    from tisim.devices import cuda_devices, vulkan_devices

    r = tisim("--arch", "gpu", "info")
    assert r.returncode == 0, r.stderr
    if cuda_devices() or any(d.is_gpu for d in vulkan_devices()):
        pytest.skip("this machine has a GPU")
    assert "arch: x64 (asked for gpu)" in r.stdout or "arch: arm64 (asked for gpu)" in r.stdout, r.stdout
    assert (r.stderr.count("tisim: warning: ") == 1 and "no GPU found" in r.stderr and "running on the CPU" in r.stderr
            and "warnings.warn" not in r.stderr), f"one warning line, without its source line: {r.stderr}"
    assert "why: no GPU found (CUDA: none; Vulkan: " in r.stdout, r.stdout


def test_bad_case_file_exits_2_with_the_problems(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[run]\nend_time = -1\n[stones]\ndiameter = 0.3\n")
    r = tisim("run", str(bad), "--out", str(tmp_path / "o"))
    assert r.returncode == 2
    assert "run.end_time: got -1.0; must be >= 0 (unit: s)" in r.stderr
    assert not (tmp_path / "o").exists(), "nothing is written for a case that does not validate"


def test_quick_run_writes_results_frames_and_animation(tmp_path):
    r = tisim("run", "column_collapse", "--quick", "--out", str(tmp_path / "cc"))
    assert r.returncode == 0, r.stderr[-2000:]
    with h5py.File(tmp_path / "cc" / "result.h5") as f:
        assert f.attrs["status"] == "finished"
        assert f["stones/snapshots/pos"].shape[0] >= 3
    assert list((tmp_path / "cc" / "frames").glob("*.png"))
    assert (tmp_path / "cc" / "animation.gif").exists()
    r = tisim("render", str(tmp_path / "cc" / "result.h5"))
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "cc" / "replay" / "animation.gif").exists()


def test_flume_scene_quick_run(tmp_path):
    r = tisim("run", "dam_break", "--quick", "--out", str(tmp_path / "db"))
    assert r.returncode == 0, r.stderr[-2000:]
    with h5py.File(tmp_path / "db" / "result.h5") as f:
        assert f.attrs["status"] == "finished"
        assert f["flume/snapshots/F"].shape[0] >= 3
    assert (tmp_path / "db" / "animation.gif").exists()
    assert (tmp_path / "db" / "porosity.png").exists()
    r = tisim("render", str(tmp_path / "db" / "result.h5"))
    assert r.returncode == 0, r.stderr[-2000:]
    assert len(list((tmp_path / "db" / "replay").glob("frame_*.png"))) >= 3


def test_models_import_no_rendering_and_no_cli():
    """A model never imports rendering or the command line (the run loop's writers draw)."""
    code = ("import sys, tisim.flume.model, tisim.dem.model, tisim.dem.packing, tisim.coupling.coupler, "
            "tisim.simulation; "
            "bad = [m for m in sys.modules if m.startswith(('tisim.render', 'tisim.cli', 'matplotlib'))]; "
            "print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, f"imported by the models and the loop: {r.stdout} {r.stderr}"


def test_an_internal_error_keeps_its_traceback_and_asks_for_a_report(monkeypatch, capsys):
    import tisim.cli as cli

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(cli, "cmd_cases", broken)
    assert cli.main(["cases"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and "ZeroDivisionError: a bug" in err and "this is a bug in tisim" in err, err


@pytest.mark.parametrize("argv, message", [
    (["wave_calibration"], "flume.waves.theory is 'stokes5' in wave_calibration; a drive calibration is for irregular seas"),
    (["revetment_stepwise"], "revetment_stepwise is not a flume-only case"),
    (["irregular_calibration", "--gauges", "1Lp,nowhere"], "--gauges nowhere: not among the case's probes (1Lp, 2Lp, 3Lp"),
    (["irregular_calibration", "--quick", "--start", "200"], "the window 200-400 s does not fit in run.end_time = 280 s"),
    (["irregular_calibration", "--heights", "3,1.5"], "--heights 3,1.5: give two or more positive, increasing heights"),
    (["irregular_calibration", "--quick", "--heights", "0.5,3"], "flume.waves.height"),
    (["irregular_calibration", "--quick", "--heights", "1.0000001,1.0000002"], "two heights name the same folder"),
    (["/dev/null/none.toml"], "none.toml"),
])
def test_calibrate_refuses_what_it_cannot_calibrate_before_running(argv, message, tmp_path, capsys):
    """`tisim calibrate` (the drive calibrated in the empty flume) refuses a regular wave, a case
    with stones, an unknown gauge and a window the run does not hold: exit 2, one line naming
    the key, and no output folder made."""
    from tisim.cli import main

    out = tmp_path / "out"
    assert main(["calibrate", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not out.exists(), "a refused calibration must not make its output folder"


@pytest.mark.slow
def test_calibrate_prints_the_drive_the_empty_flume_calls_for(tmp_path):
    """`tisim calibrate irregular_calibration --quick`: the quick flume's Hm0 at the three gauges
    against the target sea over the calibration's window (73-273 s), within 0.2 points of what
    it gave on 2026-12-22 (-2.7 / -1.7 / -1.4 %; the benchmark's window 80-280 s: -2.7 / -1.6 /
    -1.4 %), a small correction (the second-order maker and the case's schemes keep the sea:
    gains 0.92-1.07) largest at the band's top, and two lines that a case accepts as printed."""
    import json

    from tisim.case import load_case

    r = tisim("calibrate", "irregular_calibration", "--quick", "--out", str(tmp_path / "cal"), timeout=600)
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    for g, want in (("1Lp", -0.027), ("2Lp", -0.017), ("3Lp", -0.014)):
        got = d["gauges"][g]["Hm0"] / d["gauges"][g]["Hm0_target"] - 1
        assert abs(got - want) < 0.002, f"Hm0 at {g}: {got:+.2%} against {want:+.1%} measured"
    gain = d["drive_gain"]
    assert all(0.85 < v < 1.15 for v in gain) and gain[-1] == max(gain) > 1.03, \
        f"gain {gain}: a small correction, largest where the flume loses most (the band's top)"
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith(("drive_f = ", "drive_gain = "))]
    assert len(lines) == 2, r.stdout
    import tomllib

    waves = tomllib.loads("\n".join(lines))
    case = load_case("irregular_calibration", quick=True, overrides={"flume": {"waves": waves}})
    assert case.options.flume.waves.drive_gain == pytest.approx(tuple(gain), abs=5e-4)


@pytest.mark.slow
def test_calibrate_at_several_heights_prints_a_table_a_stepped_case_takes(tmp_path):
    """`tisim calibrate irregular_calibration --quick --heights 1.5,3`: one run per height; the
    loss grows with the height (the quick flume's 3 Lp: +0.6 % at Hs 1.5 m, -1.4 % at 3 m,
    measured 2026-12-22; -4.4 % and -9.3 % with the linear maker and the default schemes), so
    the 3 m row's gain at the band's top exceeds the 1.5 m row's (1.066 against 0.996); the
    printed drive_f, drive_heights and drive_gains load into the stepped case as they are."""
    import json
    import tomllib

    from tisim.case import load_case

    r = tisim("calibrate", "irregular_calibration", "--quick", "--heights", "1.5,3", "--out", str(tmp_path / "cal"),
              timeout=900)
    assert r.returncode == 0, r.stderr
    d = {h: json.loads((tmp_path / "cal" / f"hs_{h}" / "calibration.json").read_text()) for h in ("1.5", "3")}
    loss = {h: d[h]["gauges"]["3Lp"]["Hm0"] / d[h]["gauges"]["3Lp"]["Hm0_target"] - 1 for h in d}
    assert loss["3"] < loss["1.5"] - 0.01, f"the loss at 3Lp must grow with the height: {loss}"
    assert d["3"]["drive_gain"][-1] > d["1.5"]["drive_gain"][-1] + 0.04, (d["1.5"]["drive_gain"], d["3"]["drive_gain"])
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith(("drive_f = ", "drive_heights = ", "drive_gains = "))]
    assert len(lines) == 3, r.stdout
    waves = tomllib.loads("\n".join(lines))
    w = load_case("revetment_stepwise", quick=True, overrides={"flume": {"waves": waves}}).options.flume.waves
    assert w.drive_heights == (1.5, 3.0)
    assert w.drive_gains[1] == pytest.approx(tuple(d["3"]["drive_gain"]), abs=5e-4)


@pytest.mark.parametrize("flume, message", [
    ({"probe_every": 0.0}, "flume.probe_every = 0 in irregular_calibration (a sample every step)"),
    ({"probe_every": 0.07}, "flume.probe_every = 0.07 s does not divide flume.waves.repeat = 200 s"),
])
def test_calibrate_needs_uniform_records_of_whole_repeat_periods(flume, message):
    """The spectra need uniform gauge records, and a periodic sea's window one repeat period of
    whole samples: tisim.flume.calibration.plan refuses the rest, naming flume.probe_every."""
    from tisim.case import load_case
    from tisim.errors import InputError
    from tisim.flume import calibration

    case = load_case("irregular_calibration", quick=True, overrides={"flume": flume})
    with pytest.raises(InputError, match=re.escape(message)):
        calibration.plan(case)
