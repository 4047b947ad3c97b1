"""Logging (issue 16, part 5): a run's lines go to the ``tisim`` logger (``--log-level``), through
tqdm while a progress bar is on the terminal, and every line is also kept in the result's
``/log`` record, the run's last line included."""
import logging

import h5py

from tisim import simulation
from tisim.cli import main
from tisim.scene import Scene
from tisim.simulation import LogHandler, Simulation

from test_results_xarray import STONES


def log_lines(path):
    with h5py.File(path, "r") as f:
        return [m.decode() if isinstance(m, bytes) else m for m in f["log/message"][...]], f["log/time"][...]


def test_every_line_of_a_run_is_kept_in_the_result(tmp_path):
    said = []
    sim = Simulation(Scene.from_case(STONES).build(), tmp_path / "r", log=said.append)
    sim.run()
    got, times = log_lines(tmp_path / "r" / "result.h5")
    assert got == said and len(got) >= 2, f"the result's log is what the run said: {got} against {said}"
    assert got[-1].startswith("finished at t = "), "the line after the file was closed is in it too"
    assert times[0] == 0.0 and times[-1] > 0.0 and all(b >= a for a, b in zip(times, times[1:]))


def test_log_level_hides_lines_on_stderr_but_the_result_keeps_them(tmp_path, capsys):
    case = tmp_path / "small.toml"
    case.write_text(STONES)
    try:
        assert main(["--log-level", "WARNING", "run", str(case), "--out", str(tmp_path / "w")]) == 0
        assert "[tisim]" not in capsys.readouterr().err, "INFO lines are not shown at WARNING"
        got, _ = log_lines(tmp_path / "w" / "result.h5")
        assert any(m.startswith("case ") for m in got) and got[-1].startswith("finished at t = ")
        assert main(["run", str(case), "--out", str(tmp_path / "i")]) == 0
        err = capsys.readouterr().err
        assert "[tisim] case " in err and "[tisim] finished at t = " in err, err
    finally:
        simulation.configure_logging("INFO")


def test_lines_go_through_tqdm_while_a_bar_is_shown(monkeypatch):
    import tqdm

    written = []
    monkeypatch.setattr(tqdm.tqdm, "write", staticmethod(lambda s, file=None, **k: written.append(s)))
    h = LogHandler()
    rec = logging.LogRecord("tisim", logging.INFO, __file__, 1, "a line", None, None)
    monkeypatch.setitem(simulation._BAR, "active", 1)
    h.emit(rec)
    assert written == ["[tisim] a line"], "with a bar on the terminal the line goes through tqdm.write"
    monkeypatch.setitem(simulation._BAR, "active", 0)
    h.emit(rec)
    assert written == ["[tisim] a line"], "without a bar it goes to stderr directly"
