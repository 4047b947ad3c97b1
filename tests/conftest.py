import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    """One Taichi start for the whole session: CPU, float64 (the package default)."""
    import tisim

    return tisim.init(arch="cpu", precision="64")
