"""The spatial hash's neighbour list equals a brute-force O(N^2) search."""
import numpy as np
import pytest

from helpers import stones


def brute_pairs(pos, radius, skin):
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    cut = radius[:, None] + radius[None, :] + skin
    i, j = np.nonzero(np.triu(d < cut, k=1))
    return np.stack([i, j], axis=1)


@pytest.mark.parametrize("grading, seed", [("none", 1), ("none", 2), ("uniform", 3), ("uniform", 4)])
def test_neighbour_pairs_equal_brute_force(grading, seed):
    rng = np.random.default_rng(seed)
    n = 600
    d = 0.375
    dmin, dmax = (0.8 * d, 1.2 * d) if grading == "uniform" else (d, d)
    pos = rng.uniform([-4.0, -3.0], [4.0, 3.0], size=(n, 2))
    radius = 0.5 * rng.uniform(dmin, dmax, size=n)
    over = {"grading": grading, "integration": {"max_neighbours": 40}}
    if grading == "uniform":
        over["grading_range"] = [0.8, 1.2]
    m = stones(pos, radius, **over)
    got = m.neighbour_pairs()
    want = brute_pairs(pos, radius, m.skin)
    assert len(want) > n, "the configuration must be dense enough to have many candidate pairs"
    assert np.array_equal(got, want), (f"hash pairs differ from brute force: {len(got)} vs {len(want)}; "
                                       f"missing {len(set(map(tuple, want)) - set(map(tuple, got)))}")
