"""The cache of packed sections (tisim/dem/section_cache.py): a second packing with the same
options loads the first one's state and continues bit for bit as the packing run does; other
options, a damaged entry or TISIM_CACHE=off pack again."""
import numpy as np

from tisim.case import load_case
from tisim.dem.model import StoneModel
from tisim.dem.section_cache import cache_folder, section_key

PILE = '''
[run]
end_time = 0.1
seed = 5
[stones]
domain = { x = [-0.5, 4.5], z = [-0.5, 6.0] }
fill = { region = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]], lattice = "hex", spacing = 1.1, jitter = 0.05 }
walls = [ { points = [[0.0, 6.0], [0.0, 0.0], [4.0, 0.0], [4.0, 6.0]] } ]
[stones.settle]
max_speed = 0.05
max_time = 1.5
'''


def packed(text=PILE, log=None):
    case = load_case(text)
    m = StoneModel(case.options.stones, seed=case.options.run.seed)
    m.build()
    m.prepare(log=log)
    return m


def test_a_second_packing_comes_from_the_cache_and_continues_identically(tmp_path, monkeypatch):
    monkeypatch.setenv("TISIM_CACHE_DIR", str(tmp_path))
    lines = []
    a = packed(log=lines.append)
    assert a.preparation["cache"] == "stored" and len(list(tmp_path.glob("*.h5"))) == 1, a.preparation
    b = packed(log=lines.append)
    assert b.preparation["cache"] == "hit", b.preparation
    assert any("packed section from the cache" in ln for ln in lines), lines
    sa, sb = a.state_dict(), b.state_dict()
    for k, v in sa["arrays"].items():
        assert np.array_equal(v, sb["arrays"][k]), f"cached section differs in {k}"
    assert sa["scalars"] == sb["scalars"] and b.time == 0.0 and b.step_count == 0
    a.advance(500)
    b.advance(500)
    assert np.array_equal(a.state()["pos"], b.state()["pos"]), "the cached section continues bit for bit"
    a.release()
    b.release()


def test_other_options_or_a_damaged_entry_pack_again(tmp_path, monkeypatch):
    monkeypatch.setenv("TISIM_CACHE_DIR", str(tmp_path))
    a = packed()
    key_a = section_key(a)
    b = packed(PILE.replace("seed = 5", "seed = 6"))
    assert section_key(b) != key_a and b.preparation["cache"] == "stored", "another seed is another section"
    c = packed(PILE.replace("jitter = 0.05", "jitter = 0.06"))
    assert c.preparation["cache"] == "stored", "another fill is another section"
    import h5py

    entry = tmp_path / f"{key_a}.h5"
    with h5py.File(entry, "a") as f:  # one position moved by 1 mm: the checksum no longer matches
        st = f["models/stones/arrays/st"]
        v = st[...]
        v.flat[0] += 1e-3
        st[...] = v
    lines = []
    d = packed(log=lines.append)
    assert d.preparation["cache"] == "stored" and any("unusable" in ln for ln in lines), (d.preparation, lines)
    assert np.array_equal(d.state()["pos"], a.state()["pos"]), "packed again, the same section"
    for m in (a, b, c, d):
        m.release()


def test_the_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("TISIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("TISIM_CACHE", "off")
    assert cache_folder() is None
    m = packed()
    assert m.preparation["cache"] == "off" and not list(tmp_path.glob("*.h5"))
    m.release()
