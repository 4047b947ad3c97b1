"""Offscreen rendering: a known scene gives known pixels; animations are readable."""
import imageio.v2 as imageio

from tisim.render.animation import write_animation
from tisim.render.frames import Frame


def known_scene():
    fr = Frame((0.0, 10.0, 0.0, 5.0), width_px=600, colorbar=False)
    fr.stones([[5.0, 2.5]], [1.0], facecolor="red", edgecolor="red")
    fr.walls([[1.0, 1.0, 9.0, 1.0]], color="blue", width=3.0)
    fr.vectors([2.0], [4.0], [1.0], [0.0], scale=1.0, color="green")
    fr.label("t = 1.0 s")
    return fr


def test_known_scene_pixels():
    fr = known_scene()
    img = fr.to_array()
    r, c = fr.pixel(5.0, 2.5)
    assert tuple(img[r, c, :3]) == (255, 0, 0), "the disc centre is red"
    r, c = fr.pixel(5.0, 3.3)
    assert tuple(img[r, c, :3]) == (255, 0, 0), "a point 0.8 m above the centre is inside the 1 m disc"
    r, c = fr.pixel(5.0, 3.7)
    assert tuple(img[r, c, :3]) == (255, 255, 255), "a point 1.2 m above the centre is outside"
    r, c = fr.pixel(3.0, 1.0)
    assert tuple(img[r, c, :3]) == (0, 0, 255), "the wall is drawn where it is"
    r, c = fr.pixel(2.5, 4.0)
    assert img[r, c, 1] > 100 and img[r, c, 0] < 100, "the vector is drawn from (2, 4) along +x"


def test_axes_in_metres_and_png(tmp_path):
    fr = known_scene()
    p = fr.save(tmp_path / "f.png")
    im = imageio.imread(p)
    assert im.shape[1] == 600
    assert fr.ax.get_xlabel() == "x (m)" and fr.ax.get_ylabel() == "z (m)"


def test_gif_and_mp4(tmp_path):
    frames = []
    for k in range(3):
        fr = Frame((0.0, 10.0, 0.0, 5.0), width_px=320, colorbar=False)
        fr.stones([[2.0 + 3 * k, 2.5]], [1.0])
        frames.append(fr.save(tmp_path / f"f{k}.png"))
    gif = write_animation(frames, tmp_path / "a.gif")
    assert len(imageio.mimread(gif)) == 3
    mp4 = write_animation(frames, tmp_path / "a.mp4", fps=5)
    assert mp4.stat().st_size > 1000
    with imageio.get_reader(mp4) as rd:
        assert sum(1 for _ in rd) == 3
