import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session", autouse=True)
def section_cache(tmp_path_factory):
    """Packed sections cached for this session only (child processes inherit it): a test never
    reads a section packed by another session or by the user's runs.  Under pytest-xdist the
    workers share one folder (the session's), so a section two test files need is packed once
    (the cache's lock makes the second wait for the first)."""
    base = tmp_path_factory.getbasetemp()
    folder = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "section_cache"
    folder.mkdir(parents=True, exist_ok=True)
    os.environ["TISIM_CACHE_DIR"] = str(folder)
    return os.environ["TISIM_CACHE_DIR"]


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    """One Taichi start for the whole session: CPU, float64 (the package default)."""
    import tisim

    return tisim.init(arch="cpu", precision="64")


@pytest.fixture
def record_property(record_property):
    """pytest's record_property with numpy scalars made Python numbers: under pytest-xdist the
    properties travel to the controller through execnet, which cannot serialise numpy.float64
    (a test recording round(np.float64) crashed the whole session, 2026-12-15)."""
    def record(name, value):
        record_property(name, value.item() if hasattr(value, "item") else value)

    return record
