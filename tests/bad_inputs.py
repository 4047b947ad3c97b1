"""The bad-input suite (issue 12): what a new user gets wrong, and what tisim answers.

Each case is a command line run against a prepared folder (two finished stone runs of different
cases, their checkpoints, damaged copies, case files with mistakes).  The runner calls the CLI
in-process (``tisim.cli.main``), so refused input costs no Taichi start; it records the exit
status, the stderr text and whether any file under the folder changed (SHA-256 of every file
before and after).  ``docs/bad_inputs.md`` is the table of the cases and their messages,
written by :func:`write_table` (``python tests/bad_inputs.py``) and kept current by
``tests/test_bad_inputs.py``.

A case: ``Case(id, what, argv, status, names)`` -- ``names``: strings the message must contain
(the key, the file or the option); ``{d}`` in argv and names stands for the prepared folder.
"""
from __future__ import annotations

import contextlib
import copy
import hashlib
import io
import os
import re
import shutil
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tomli_w

sys.path.insert(0, str(Path(__file__).resolve().parent))
from helpers import merge  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "bad_inputs.md"
SCENES = ROOT / "tisim" / "scenes"

STONES = '''
[run]
name = "small"
end_time = 0.1
seed = 3
progress = "none"
[output]
state_every = 0.05
diagnostics_every = 20
animation = "none"
[stones]
domain = { x = [-0.5, 4.5], z = [-0.5, 6.0] }
fill = { region = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], lattice = "square", spacing = 1.2, jitter = 0.1 }
walls = [ { points = [[0.0, 6.0], [0.0, 0.0], [4.0, 0.0], [4.0, 6.0]] } ]
grading = "uniform"
'''


@dataclass(frozen=True)
class Case:
    id: str
    what: str
    argv: tuple
    status: int
    names: tuple = ()


def variant(scene: str, over: dict) -> str:
    """A packaged case (or the small stone case) with ``over`` merged in, as TOML text."""
    data = tomllib.loads(STONES if scene == "stones" else (SCENES / f"{scene}.toml").read_text())
    return tomli_w.dumps(merge(data, over))


SQUARE = [[4.0, 0.0], [6.0, 0.0], [6.0, 2.6], [4.0, 2.6]]
BOWTIE = [[4.0, 0.0], [6.0, 2.6], [6.0, 0.0], [4.0, 2.6]]

# case files with one mistake each: name -> (scene, overrides)  (geometry and values)
CASE_FILES = {
    "unknown_key": ("stones", {"run": {"end_tme": 1.0}}),
    "unknown_nested_key": ("stones", {"stones": {"contact": {"frictoin": 0.5}}}),
    "unknown_section": ("stones", {"stone": {"diameter": 0.3}}),
    "wrong_type": ("stones", {"run": {"end_time": "ten"}}),
    "out_of_bounds": ("stones", {"stones": {"contact": {"restitution": 1.5}}}),
    "bad_choice": ("stones", {"output": {"frame_color": "rainbow"}}),
    "negative_time": ("stones", {"run": {"end_time": -1.0}}),
    "bad_frame_view": ("stones", {"output": {"frame_view": [4.0, 1.0, 0.0, 1.0]}}),
    "nan_value": ("stones", {"stones": {"diameter": float("nan")}}),
    "several_problems": ("stones", {"run": {"end_tme": 1.0, "seed": -2}, "output": {"animation": "avi"}}),
    "fill_outside_domain": ("stones", {"stones": {"fill": {"region": [[3.0, 0.0], [6.0, 0.0], [6.0, 2.0], [3.0, 2.0]]}}}),
    "fill_self_intersecting": ("stones", {"stones": {"fill": {"region": [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]}}}),
    "wall_outside_domain": ("stones", {"stones": {"walls": [{"points": [[0.0, 9.0], [0.0, 0.0], [4.0, 0.0]]}]}}),
    "probe_outside_flume": ("dam_break", {"flume": {"probes": [{"name": "wall", "x": 0.9, "z": 0.001}]}}),
    "probe_above_top": ("still_tank", {"flume": {"probes": [{"name": "high", "x": 2.0, "z": 3.5}]}}),
    "duplicate_probe_names": ("still_tank", {"flume": {"probes": [{"name": "a", "x": 1.0}, {"name": "a", "x": 2.0}]}}),
    "wave_depth_deeper_than_flume": ("wave_calibration", {"flume": {"waves": {"depth": 40.0}}}),
    "wave_depth_not_the_water": ("wave_calibration", {"flume": {"waves": {"depth": 20.0}}}),
    "damping_outside_flume": ("wave_calibration", {"flume": {"damping": {"x_start": 500.0}}}),
    "porous_zone_outside": ("still_tank", {"flume": {"porous": [{"name": "far", "polygon": [[14.0, 0.0], [16.0, 0.0], [16.0, 2.0]], "porosity": 0.4}]}}),
    "porous_self_intersecting": ("still_tank", {"flume": {"porous": [{"name": "bowtie", "polygon": BOWTIE, "porosity": 0.4}]}}),
    "duplicate_porous_names": ("still_tank", {"flume": {"porous": [{"name": "r", "polygon": SQUARE, "porosity": 0.4},
                                                                    {"name": "r", "polygon": SQUARE, "porosity": 0.4}]}}),
    "obstacle_removes_all_water": ("still_tank", {"flume": {"obstacles": [{"polygon": [[-1.0, -1.0], [20.0, -1.0], [20.0, 5.0], [-1.0, 5.0]]}]}}),
    "water_region_not_a_polygon": ("dam_break", {"flume": {"water": {"regions": [[[0.0, 0.0], [0.05, 0.1]]]}}}),
    "coupled_porous_zone_missing": ("revetment", {"coupling": {"porous_zone": "armour"}}),
    "sea_steps_outlast_the_run": ("revetment_stepwise", {"coupling": {"concurrent": {"periods": 50}}}),
    "irregular_sea_staggered": ("revetment_stepwise", {"coupling": {"mode": "staggered"}}),
    "sea_repeats_too_soon": ("irregular_calibration", {"flume": {"waves": {"repeat": 30.0}}}),
    "second_order_regular_wave": ("wave_calibration", {"flume": {"waves": {"order": 2}}}),
    "second_order_too_many_components": ("irregular_calibration", {"flume": {"waves": {"repeat": 9000.0}}}),
    "unknown_stone_shape": ("stones", {"stones": {"shape": {"kinds": ["block", "cube"]}}}),
    "clumps_too_elongated": ("stones", {"stones": {"shape": {"kinds": ["block"], "elongation": [1.2, 2.0]}}}),
    "no_quick_table": ("stones", {}),
}


def cases() -> list[Case]:
    """Every bad-input case (the table's rows, in order)."""
    c = [Case(f"value: {k.replace('_', ' ')}", f"a case file with {k.replace('_', ' ')}",
              ("run", f"{{d}}/cases/{k}.toml", "--out", "{d}/new"), 2, _names(k)) for k in CASE_FILES
         if k != "no_quick_table"]
    c += [
        Case("value: missing required key", "a stone case without run.end_time",
             ("run", "{d}/cases/missing_end_time.toml", "--out", "{d}/new"), 2, ("run.end_time", "missing required key")),
        Case("value: not TOML", "a case file with a syntax error",
             ("run", "{d}/cases/broken.toml", "--out", "{d}/new"), 2, ("broken.toml", "not valid TOML")),
        Case("value: no model", "a case file with a [run] section only",
             ("run", "{d}/cases/no_model.toml", "--out", "{d}/new"), 2, ("declares no model",)),
        Case("value: --quick without [quick]", "--quick on a case that has no [quick] table",
             ("run", "{d}/cases/no_quick_table.toml", "--quick", "--out", "{d}/new"), 2, ("--quick", "no [quick] table")),
        Case("file: binary case", "random bytes given as the case file",
             ("run", "{d}/files/noise.bin", "--out", "{d}/new"), 2, ("noise.bin", "binary")),
        Case("file: PNG case", "a PNG image given as the case file",
             ("run", "{d}/files/picture.png", "--out", "{d}/new"), 2, ("picture.png", "PNG")),
        Case("file: HDF5 case", "a result.h5 given as the case file",
             ("run", "{d}/runA/result.h5", "--out", "{d}/new"), 2, ("result.h5", "HDF5", "not a TOML case file")),
        Case("file: folder as case", "a folder given as the case file",
             ("run", "{d}/files", "--out", "{d}/new"), 2, ("files", "is a folder")),
        Case("file: not UTF-8", "a Latin-1 encoded case file",
             ("run", "{d}/files/latin1.toml", "--out", "{d}/new"), 2, ("latin1.toml", "UTF-8")),
        Case("file: unknown case name", "a misspelt packaged case",
             ("run", "revetmnt", "--out", "{d}/new"), 2, ("revetmnt", "did you mean 'revetment'")),
        Case("file: empty case file", "an empty file given as the case",
             ("run", "{d}/files/empty.toml", "--out", "{d}/new"), 2, ("empty.toml",)),
        Case("folder: --out is a file", "--out naming an existing file",
             ("run", "{d}/cases/good.toml", "--out", "{d}/files/picture.png"), 2, ("--out", "picture.png", "is a file")),
        Case("folder: --out under a file", "--out inside a path that is a file",
             ("run", "{d}/cases/good.toml", "--out", "{d}/files/picture.png/sub"), 2, ("--out", "picture.png, which is a file")),
        Case("folder: --out holds a result", "a new run into a folder that holds a finished result",
             ("run", "{d}/cases/good.toml", "--out", "{d}/runA"), 2, ("--out", "runA", "already holds a result", "--overwrite")),
        Case("folder: default --out holds a result", "a new run with --out omitted, runs/default holding a result",
             ("run", "{d}/cases/good.toml"), 2, ("runs/default", "already holds a result")),
        Case("restart: checkpoint into another case's result", "--restart of A's checkpoint --out B's folder",
             ("run", "--restart", "{d}/runA/checkpoint.h5", "--out", "{d}/runB"), 2,
             ("--out", "runB", "belongs to another case")),
        Case("restart: another run of the same case", "--restart of A's checkpoint --out C's folder (same case, another run)",
             ("run", "--restart", "{d}/runA/checkpoint.h5", "--out", "{d}/runC"), 2,
             ("--out", "runC", "another run of the same case")),
        Case("restart: older than its result", "--restart of a checkpoint its own result went past",
             ("run", "--restart", "{d}/runD/older.h5"), 2, ("older.h5", "went further", "--overwrite")),
        Case("restart: --quick without a case", "--quick with --restart and no case named",
             ("run", "--quick", "--restart", "{d}/runA/checkpoint.h5"), 2, ("--quick with --restart",)),
        Case("restart: other case named", "--restart of a stone-case checkpoint naming dam_break",
             ("run", "dam_break", "--restart", "{d}/runA/checkpoint.h5"), 2,
             ("--restart", "checkpoint.h5", "dam_break", "computes something else")),
        Case("restart: same case, other seed", "--restart naming the case with another seed",
             ("run", "{d}/cases/other_seed.toml", "--restart", "{d}/runA/checkpoint.h5"), 2,
             ("--restart", "other_seed.toml", "seed differ")),
        Case("restart: truncated checkpoint", "a checkpoint cut to half its size",
             ("run", "--restart", "{d}/damaged/truncated.h5", "--out", "{d}/new"), 2, ("truncated.h5", "truncated")),
        Case("restart: noise in a checkpoint", "random bytes over the middle half of a checkpoint",
             ("run", "--restart", "{d}/damaged/noise.h5", "--out", "{d}/new"), 2, ("noise.h5",)),
        Case("restart: checkpoint edited", "one value of a checkpoint changed with h5py",
             ("run", "--restart", "{d}/damaged/edited.h5", "--out", "{d}/new"), 2, ("edited.h5", "checksum")),
        Case("restart: checkpoint without checksum", "a checkpoint whose checksum attribute was removed",
             ("run", "--restart", "{d}/damaged/no_checksum.h5", "--out", "{d}/new"), 2, ("no_checksum.h5", "no checksum")),
        Case("restart: a result given", "--restart of a result.h5",
             ("run", "--restart", "{d}/runA/result.h5", "--out", "{d}/new"), 2, ("result.h5", "not a checkpoint")),
        Case("restart: a TOML given", "--restart of a case file",
             ("run", "--restart", "{d}/cases/good.toml", "--out", "{d}/new"), 2, ("good.toml", "not a checkpoint")),
        Case("restart: missing checkpoint", "--restart of a path that does not exist",
             ("run", "--restart", "{d}/runA/nothing.h5", "--out", "{d}/new"), 2, ("nothing.h5", "no such checkpoint")),
        Case("restart: a folder given", "--restart of a folder",
             ("run", "--restart", "{d}/runA", "--out", "{d}/new"), 2, ("runA", "folder")),
        Case("render: missing result", "render of a path that does not exist",
             ("render", "{d}/runA/nothing.h5"), 2, ("nothing.h5", "no such result")),
        Case("render: truncated result", "render of a result cut to half its size",
             ("render", "{d}/damaged/truncated_result.h5"), 2, ("truncated_result.h5", "truncated")),
        Case("render: noise in a result", "render of a result with random bytes at its start",
             ("render", "{d}/damaged/noise_result.h5"), 2, ("noise_result.h5",)),
        Case("render: a TOML given", "render of a case file",
             ("render", "{d}/cases/good.toml"), 2, ("good.toml", "not a")),
        Case("render: a checkpoint given", "render of a checkpoint",
             ("render", "{d}/runA/checkpoint.h5"), 2, ("checkpoint.h5", "checkpoint, not a result")),
        Case("render: a folder given", "render of a run folder",
             ("render", "{d}/runA"), 2, ("runA", "folder")),
        Case("render: bad colour", "render --color of a quantity that does not exist",
             ("render", "{d}/runA/result.h5", "--color", "bogus"), 2, ("--color", "bogus", "'speed'")),
        Case("render: --every 0", "render --every 0",
             ("render", "{d}/runA/result.h5", "--every", "0"), 2, ("--every", "got 0")),
        Case("render: --out is a file", "render into a path that is a file",
             ("render", "{d}/runA/result.h5", "--out", "{d}/files/picture.png"), 2, ("--out", "picture.png")),
        Case("option: --threads -3", "a negative thread count",
             ("--threads", "-3", "run", "{d}/cases/good.toml", "--out", "{d}/new"), 2, ("--threads", "got -3")),
        Case("option: --threads abc", "a thread count that is not a number",
             ("--threads", "abc", "run", "{d}/cases/good.toml", "--out", "{d}/new"), 2, ("--threads", "'abc'")),
        Case("option: --arch bogus", "an unknown backend",
             ("--arch", "bogus", "info"), 2, ("--arch", "bogus")),
        Case("option: --precision 16", "a precision Taichi's kernels do not offer here",
             ("--precision", "16", "info"), 2, ("--precision", "16")),
        Case("option: unknown command", "a command that does not exist",
             ("runn",), 2, ("runn",)),
        Case("sweep: --set bad value", "a swept value that is neither TOML nor a bare word",
             ("sweep", "{d}/cases/good.toml", "--set", "stones.density=[1", "--out", "{d}/sw"), 2,
             ("--set", "neither TOML")),
    ]
    return c


def _names(k: str) -> tuple:
    """What the message of CASE_FILES[k] must name."""
    keys = {"unknown_key": ("run.end_tme", "did you mean 'run.end_time'"),
            "unknown_nested_key": ("stones.contact.frictoin", "stones.contact.friction"),
            "unknown_section": ("stone", "unknown key"), "wrong_type": ("run.end_time", "'ten'"),
            "out_of_bounds": ("stones.contact.restitution", "1.5"), "bad_choice": ("output.frame_color", "'rainbow'"),
            "negative_time": ("run.end_time", "-1"), "bad_frame_view": ("frame_view", "x_min < x_max"),
            "nan_value": ("stones.diameter", "finite"),
            "several_problems": ("run.end_tme", "run.seed", "output.animation", "3 problems"),
            "fill_outside_domain": ("stones.fill.region", "outside the domain"),
            "fill_self_intersecting": ("stones.fill.region", "Self-intersection"),
            "wall_outside_domain": ("stones.walls[0].points", "outside the domain"),
            "probe_outside_flume": ("flume.probes[0].x", "got 0.9"), "probe_above_top": ("flume.probes[0].z", "got 3.5"),
            "duplicate_probe_names": ("flume.probes[1].name", "'a'"),
            "wave_depth_deeper_than_flume": ("flume.waves.depth", "got 40"),
            "wave_depth_not_the_water": ("flume.waves.depth", "got 20", "22.1"),
            "damping_outside_flume": ("flume.damping.x_start", "got 500"),
            "porous_zone_outside": ("flume.porous[0].polygon", "wholly outside the flume"),
            "porous_self_intersecting": ("flume.porous[0].polygon", "Self-intersection"),
            "duplicate_porous_names": ("flume.porous[1].name", "'r'"),
            "obstacle_removes_all_water": ("flume.obstacles", "all the initial water"),
            "water_region_not_a_polygon": ("flume.water.regions[0]", "at least 3 points"),
            "coupled_porous_zone_missing": ("coupling.porous_zone", "'armour'"),
            "sea_steps_outlast_the_run": ("coupling.concurrent.periods", "got 50", "give periods >= 100"),
            "irregular_sea_staggered": ("flume.waves.theory", "'irregular'", "coupling.mode = 'concurrent'"),
            "sea_repeats_too_soon": ("flume.waves", "repeat = 30 s", "6 harmonics", "at least 10"),
            "second_order_regular_wave": ("flume.waves.order", "got 2", "'stokes5'", "theory = \"irregular\""),
            "second_order_too_many_components": ("flume.waves.order", "1846 components", "at most 1500"),
            "unknown_stone_shape": ("stones.shape.kinds", "'cube'", "block"),
            "clumps_too_elongated": ("stones.shape.elongation", "[1.2, 2.0]", "1.6")}
    return keys[k]


# --------------------------------------------------------------------------- the prepared folder
def prepare(d: Path):
    """Two finished stone runs (runA: seed 3; runB: seed 4), case files, damaged copies."""
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    d = Path(d)
    for name, seed in (("runA", 3), ("runB", 4), ("runC", 3)):  # runC: another run of runA's case
        if not (d / name / "result.h5").exists():
            text = STONES.replace("seed = 3", f"seed = {seed}")
            Simulation(Scene.from_case(text).build(), d / name, log=lambda m: None).run()
    if not (d / "runD" / "older.h5").exists():  # runD went on past the checkpoint kept as older.h5
        half = STONES.replace("end_time = 0.1", "end_time = 0.05")
        Simulation(Scene.from_case(half).build(), d / "runD", log=lambda m: None).run()
        shutil.copyfile(d / "runD" / "checkpoint.h5", d / "runD" / "older.h5")
        Simulation.restart(d / "runD" / "checkpoint.h5", log=lambda m: None).run(end_time=0.1)
    cases_dir = d / "cases"
    cases_dir.mkdir(exist_ok=True)
    for k, (scene, over) in CASE_FILES.items():
        (cases_dir / f"{k}.toml").write_text(variant(scene, copy.deepcopy(over)))
    (cases_dir / "good.toml").write_text(STONES)
    (cases_dir / "other_seed.toml").write_text(STONES.replace("seed = 3", "seed = 5"))
    (cases_dir / "missing_end_time.toml").write_text(STONES.replace("end_time = 0.1\n", ""))
    (cases_dir / "broken.toml").write_text("[run\nend_time = 1\n")
    (cases_dir / "no_model.toml").write_text('[run]\nend_time = 1.0\n')
    files = d / "files"
    files.mkdir(exist_ok=True)
    rng = np.random.default_rng(12)
    (files / "noise.bin").write_bytes(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
    import imageio.v2 as imageio

    imageio.imwrite(files / "picture.png", np.zeros((8, 8, 3), dtype=np.uint8))
    (files / "latin1.toml").write_bytes('[run]\nname = "digue à talus"\nend_time = 1.0\n'.encode("latin-1"))
    (files / "empty.toml").write_text("")
    damaged = d / "damaged"
    damaged.mkdir(exist_ok=True)
    ck = (d / "runA" / "checkpoint.h5").read_bytes()
    res = (d / "runA" / "result.h5").read_bytes()
    (damaged / "truncated.h5").write_bytes(ck[: len(ck) // 2])
    (damaged / "truncated_result.h5").write_bytes(res[: len(res) // 2])
    noisy = bytearray(ck)  # the 50 kB into the middle of a larger file: here its middle half
    n = len(noisy) // 2
    noisy[n // 2: n // 2 + n] = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
    (damaged / "noise.h5").write_bytes(bytes(noisy))
    noisy = bytearray(res)
    noisy[:4096] = rng.integers(0, 256, 4096, dtype=np.uint8).tobytes()
    (damaged / "noise_result.h5").write_bytes(bytes(noisy))
    import h5py

    for name, edit in (("edited.h5", "value"), ("no_checksum.h5", "checksum")):
        shutil.copyfile(d / "runA" / "checkpoint.h5", damaged / name)
        with h5py.File(damaged / name, "a") as f:
            if edit == "value":
                ds = next(v for k, v in f["models/stones/arrays"].items() if v.size > 0 and v.dtype.kind == "f")
                a = ds[...]
                a.flat[0] += 1.0
                ds[...] = a
            else:
                del f.attrs["checksum"]
    (d / "runs" / "default").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(d / "runA" / "result.h5", d / "runs" / "default" / "result.h5")


def tree_hash(d: Path) -> dict:
    """SHA-256 of every file under ``d`` (relative path -> digest)."""
    out = {}
    for p in sorted(Path(d).rglob("*")):
        if p.is_file():
            out[str(p.relative_to(d))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@dataclass
class Outcome:
    case: Case
    status: int
    stderr: str
    changed: list

    def message(self, d: Path) -> str:
        """The stderr text with the folder's path replaced by ``<dir>`` and run-dependent
        numbers masked (for the table)."""
        text = self.stderr.replace(str(d), "<dir>").replace(str(ROOT), "<tisim>").strip()
        lines = [ln for ln in text.splitlines() if ln.strip()]
        if lines and lines[0].startswith("usage:"):
            lines = [ln for ln in lines if not ln.startswith(("usage:", "  ", "      "))]
        text = " ".join(ln.strip() for ln in lines)
        text = re.sub(r"\d+ of its \d+ bytes", "N of its M bytes", text)
        text = re.sub(r"fingerprint [0-9a-f]{16}", "fingerprint <hex>", text)
        text = re.sub(r"(run|is) [0-9a-f]{16}\b", r"\1 <id>", text)
        text = re.sub(r"\(format '[^']*', ", "(format '...', ", text)
        text = re.sub(r"HDF5 cannot open it \([^)]*\)", "HDF5 cannot open it (...)", text)
        return text


def run_case(case: Case, d: Path) -> Outcome:
    """Run one case in-process, in folder ``d`` (the working directory too)."""
    from tisim.cli import main

    argv = [a.replace("{d}", str(d)) for a in case.argv]
    before = tree_hash(d)
    err, out = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(d)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                status = main(argv)
            except SystemExit as exc:  # argparse refusing an option
                status = exc.code
    finally:
        os.chdir(cwd)
    after = tree_hash(d)
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    return Outcome(case, status, err.getvalue(), changed)


def table(outcomes: list[Outcome], d: Path) -> str:
    head = ("# Bad input: what tisim answers\n\n"
            "Generated by `tests/bad_inputs.py` (`python tests/bad_inputs.py`) from the cases the bad-input\n"
            "suite runs (`tests/test_bad_inputs.py`, which fails when this file is not current); do not edit by\n"
            "hand.  Every case is refused before anything is allocated, with exit status 2 and one message\n"
            "on stderr that names the key, file or option, and changes no file in the folder it was run in\n"
            "(SHA-256 of every file before and after).  `<dir>` is the prepared folder: finished stone runs\n"
            "(`runA`, `runB`: one case with seeds 3 and 4; `runC`: another run of runA's case; `runD`: a run\n"
            "continued past the checkpoint kept as `older.h5`), case files with one mistake each\n"
            "(`cases/`), damaged copies of runA's files (`damaged/`) and other files (`files/`).\n"
            "Signals (SIGINT, SIGTERM) and a run stopped by its wall-clock limit are tested in the same\n"
            "suite with a child process; their answers are listed below the table.\n\n"
            f"{len(outcomes)} cases.\n\n"
            "| case | what was given | exit | message |\n|---|---|---|---|\n")
    rows = []
    for o in outcomes:
        msg = o.message(d).replace("|", "\\|")
        rows.append(f"| {o.case.id} | {o.case.what} | {o.status} | {msg} |")
    return head + "\n".join(rows) + "\n" + SIGNALS_TEXT


SIGNALS_TEXT = """
## Signals and stops (child process; `tests/test_bad_inputs.py`)

| event | exit | result.h5 | what is left |
|---|---|---|---|
| SIGINT (Ctrl-C) during a stone run | 130 | `status = interrupted`, message "interrupted by SIGINT at t = ... s (step ...)", `continue_command` | a checkpoint at that step; `tisim run --restart <out>/checkpoint.h5` continues to the same state as an uninterrupted run (bitwise) |
| SIGTERM during a stone run | 143 | `status = interrupted` ("interrupted by SIGTERM ...") | a checkpoint at that step |
| SIGINT in the second stage of a coupled run | 130 | `status = interrupted` | the checkpoint of the last finished phase; `--restart` continues to the same final section (bitwise) |
| `run.wall_limit` reached | 0 | `status = stopped`, message "stopped at run.wall_limit = ... s of wall time ..." | a checkpoint; the command that continues it |
"""


def collect(d: Path) -> list[Outcome]:
    prepare(d)
    return [run_case(c, d) for c in cases()]


def write_table(d: Path | None = None) -> Path:
    import tempfile

    import tisim

    tisim.init()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(d or tmp)
        DOC.write_text(table(collect(d), d))
    return DOC


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    print(write_table())
