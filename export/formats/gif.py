"""GIF encoder: RGBA frames -> animated GIF bytes, looping, at a fixed frame rate.

Pillow (a dependency of matplotlib, not an extra one) encodes them the way
matplotlib's ``PillowWriter`` does, so the bytes are those it wrote before.
"""
from __future__ import annotations

from io import BytesIO
from pathlib import Path

import numpy as np
from PIL import Image


def gif_bytes(frames, fps: int) -> bytes:
    """Animated GIF of ``frames`` ((H, W, 4) uint8 arrays, all one size), ``fps`` per second."""
    images = []
    for f in frames:
        f = np.ascontiguousarray(f, dtype=np.uint8)
        im = Image.frombuffer("RGBA", (f.shape[1], f.shape[0]), f.tobytes(), "raw", "RGBA", 0, 1)
        # an opaque frame goes through RGB, which Pillow maps to the GIF palette better
        # (the alpha channel's minimum, read from the frame the image was made of)
        images.append(im if int(f[..., 3].min()) < 255 else im.convert("RGB"))
    if not images:
        raise ValueError("a GIF needs at least one frame")
    buf = BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=int(1000 / fps), loop=0)
    return buf.getvalue()


def write_gif(path, frames, fps: int) -> int:
    """Write ``frames`` as a GIF at ``path``; return the number of frames."""
    frames = list(frames)
    Path(path).write_bytes(gif_bytes(frames, fps))
    return len(frames)
