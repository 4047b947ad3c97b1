"""Every demo runs headless in its short mode and does what it says."""
import importlib.util
from pathlib import Path


DEMOS = Path(__file__).resolve().parent.parent / "demos"


def load(name):
    spec = importlib.util.spec_from_file_location(name, DEMOS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_demo_is_tested():
    assert {p.stem for p in DEMOS.glob("*.py")} <= set(DEMO_NAMES), "a demo without a test"


DEMO_NAMES = ["pile_settling", "column_collapse", "revetment_packing", "revetment_coupled", "revetment_concurrent"]


def test_pile_settling_demo(tmp_path):
    d = load("pile_settling").main(short=True, out=tmp_path)
    assert d["contacts"] > 0 and list(tmp_path.glob("pile_*.png"))


def test_column_collapse_demo(tmp_path):
    r = load("column_collapse").main(short=True, out=tmp_path)
    assert r["summary"].status == "finished" and r["runout"] > 0.0
    assert (tmp_path / "animation.gif").exists()


def test_revetment_packing_demo(tmp_path):
    r = load("revetment_packing").main(short=True, out=tmp_path)
    assert r["n"] > 200 and r["max_displacement_D"] < 0.1
    assert (tmp_path / "section.png").exists()


def test_revetment_coupled_demo(tmp_path):
    """The coupler stepped call by call (prepare, flow_period, dem_wave, update_section), a frame after each."""
    r = load("revetment_coupled").main(short=True, out=tmp_path)
    assert [h["wave"] for h in r["history"]] == [1], "one stage of one DEM wave in short mode"
    assert len(r["frames"]) == 3 and all(p.stat().st_size > 5000 for p in r["frames"])
    assert (tmp_path / "result.h5").exists() and (tmp_path / "profiles.png").exists()


def test_revetment_concurrent_demo(tmp_path):
    """The concurrent coupler advanced call by call (by time and by flume steps), a frame after each."""
    r = load("revetment_concurrent").main(short=True, out=tmp_path)
    t = r["times"]
    T = 7.0
    assert abs(t[1] - t[0] - T / 4) < 1e-9, f"advance(duration=T/4) must move the flume by T/4: {t[1] - t[0]} s"
    assert t[2] > t[1], "advance(steps=20) must move the flume on"
    assert len(r["frames"]) == 5 and all(p.stat().st_size > 5000 for p in r["frames"])
    assert [h["wave"] for h in r["history"]] == [1] and (tmp_path / "profiles.png").exists()
