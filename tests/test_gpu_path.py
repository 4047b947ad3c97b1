"""The GPU path: the quick cases on a non-CPU Taichi backend agree with the CPU in float32.

Runs where a Vulkan device (Mesa's software "llvmpipe" counts: it runs Taichi's Vulkan backend,
SPIR-V kernels, outermost-loop parallelism, no serialised loops, without a GPU) or CUDA is
present; skipped, with the reason, elsewhere.  `.ci/run` installs llvmpipe where apt-get is
available, so every submission checks this path.  Each case runs in its own process
(benchmarks/gpu_check.py --one CASE), once on the backend and once on the CPU, both float32; the
tolerances are benchmarks/gpu_check.py's TOLERANCE (a GPU sums in another order; the collapse
is chaotic).
"""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from tisim.devices import cuda_devices, vulkan_devices

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from gpu_check import TOLERANCE  # noqa: E402

ARCH = "cuda" if cuda_devices() else ("vulkan" if vulkan_devices() else None)
pytestmark = pytest.mark.skipif(ARCH is None, reason="no CUDA and no Vulkan device here (apt-get install "
                                                     "mesa-vulkan-drivers libvulkan1 gives a software one)")


def run_case(name, arch, timeout=600):
    cmd = [sys.executable, str(ROOT / "benchmarks" / "gpu_check.py"), "--one", name, "--arch", arch, "--precision", "32"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")]
    assert out.returncode == 0 and line, f"{name} on {arch} failed:\n{out.stderr[-3000:]}"
    return json.loads(line[0][7:])


def agree(name, got, ref, record_property):
    for key, (kind, tol) in TOLERANCE.items():
        case, field = key.split(".")
        if case != name:
            continue
        err = abs(got[field] - ref[field]) if kind == "abs" else abs(got[field] / ref[field] - 1)
        record_property(f"{field}: {ARCH} / cpu", f"{got[field]:.6g} / {ref[field]:.6g}")
        assert err <= tol, (f"{name}.{field}: {got[field]:.6g} on {ARCH} against {ref[field]:.6g} on the CPU "
                            f"({kind} difference {err:.3g}, allowed {tol:g})")


def test_backend_is_what_was_asked_for():
    """--arch vulkan runs on the Vulkan device (llvmpipe included), and says which."""
    info = run_case("info", ARCH)
    assert info["arch"] == ARCH, f"asked for {ARCH}, Taichi started on {info['arch']}"
    if ARCH == "vulkan":
        assert info["device"] in [d.name for d in vulkan_devices()], info


@pytest.mark.parametrize("name", ["still_tank", "dam_break", "porous_dam_break", "wave_maker", "wave_maker_ab2",
                                  "wave_maker_fromm",
                                  "column_collapse", "pile",
                                  "clump_pile", "stone_porosity", "moving_porosity", "concurrent_current", "clump_current",
                                  "drag_exchange"])
def test_quick_case_agrees_with_the_cpu(name, record_property):
    """The quick case on the backend against the CPU, both float32: still tank at rest, dam
    break front and wall height, Lin (1998) surface RMS at 0.35 and 0.75 s, the wave maker's
    height and period (forward Euler, Adams-Bashforth, the Fromm VOF flux), collapse runout, the settled pile, a settled pile of clumps, the stones' solid fractions on the flume
    grid, a porous block sinking into still water, a stone in the flume's current, one-way and with
    the one exchange term (about 5 min on llvmpipe in all)."""
    got, ref = run_case(name, ARCH), run_case(name, "cpu")
    agree(name, got, ref, record_property)


@pytest.mark.slow
def test_packed_section_stands_as_on_the_cpu(record_property):
    """The paper's upper rubble packed by gravity and standing 5 s: the face's SWL crossing within
    D of the CPU's and both standing (largest displacement under D/10; the trims remove a
    chaotic number of stones, so the counts differ).  About 5 min on llvmpipe."""
    got, ref = run_case("packing", ARCH, timeout=1200), run_case("packing", "cpu")
    agree("packing", got, ref, record_property)
