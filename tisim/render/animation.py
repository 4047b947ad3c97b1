"""Animations from PNG frames through imageio: GIF (pillow) or MP4 (imageio-ffmpeg's ffmpeg)."""
from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np


def write_animation(frames, path, fps: float = 10.0) -> Path | None:
    """Stack PNG files (or RGB(A) arrays) into ``path`` (.gif or .mp4); None if no frames."""
    frames = list(frames)
    if not frames:
        return None
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [imageio.imread(f) if not isinstance(f, np.ndarray) else f for f in frames]
    h = max(im.shape[0] for im in images)
    w = max(im.shape[1] for im in images)
    if path.suffix.lower() == ".mp4":
        h2, w2 = h + (-h) % 16, w + (-w) % 16  # codec blocks: pad, do not rescale
        with imageio.get_writer(path, fps=fps, codec="libx264", quality=7, macro_block_size=1,
                                pixelformat="yuv420p") as wr:
            for im in images:
                wr.append_data(_pad(im[..., :3], h2, w2))
    else:
        with imageio.get_writer(path, mode="I", duration=1.0 / fps, loop=0) as wr:
            for im in images:
                wr.append_data(_pad(im[..., :3], h, w))
    return path


def _pad(im, h, w):
    if im.shape[0] == h and im.shape[1] == w:
        return im
    out = np.full((h, w, 3), 255, dtype=np.uint8)
    out[: im.shape[0], : im.shape[1]] = im[..., :3]
    return out
