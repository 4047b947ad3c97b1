"""Small builders shared by the tests."""
import copy

from tisim.dem.model import StoneModel
from tisim.dem.options import StoneOptions
from tisim.options import parse

BOX = {"domain": {"x": [-10.0, 10.0], "z": [-10.0, 10.0]},
       "fill": {"region": [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]}}


def merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out


def stone_options(**over) -> StoneOptions:
    return parse(StoneOptions, merge(BOX, over))


def stones(pos, radius=0.1875, fixed=None, vel=None, omega=None, seed=1, **over) -> StoneModel:
    """A StoneModel with the given stones (options from keyword overrides of BOX)."""
    m = StoneModel(stone_options(**over), seed=seed)
    m.set_stones(pos, radius, fixed=fixed, vel=vel, omega=omega)
    return m
