"""Frames of a scene into numpy, then a contact sheet: 8 frames of the campfire in one PNG.

    python examples/contact_sheet.py [SCENE] [OUT.png]

``noisefx.Renderer`` keeps the scene's programs and simulations between frames; each frame is
a (height, width, 3) uint8 array, the same pixels ``noisefx capture SCENE --frame i`` writes.
"""

from __future__ import annotations

import sys

import numpy as np
from PIL import Image

import noisefx


def contact_sheet(scene: str, frames: range, size: tuple[int, int], columns: int) -> np.ndarray:
    """``frames`` of ``scene`` at ``size``, tiled ``columns`` wide with a 2 px gap."""
    with noisefx.Renderer(scene, size=size) as r:
        images = r.stack(frames)
        print(f"{scene}: {len(images)} frames {size[0]}x{size[1]} at {r.fps:g} fps "
              f"on {r.renderer}; mean level {images.mean():.1f}")
    rows = -(-len(images) // columns)
    w, h = size
    sheet = np.zeros((rows * (h + 2) - 2, columns * (w + 2) - 2, 3), dtype=np.uint8)
    for k, image in enumerate(images):
        y, x = divmod(k, columns)
        sheet[y * (h + 2): y * (h + 2) + h, x * (w + 2): x * (w + 2) + w] = image
    return sheet


if __name__ == "__main__":
    scene = sys.argv[1] if len(sys.argv) > 1 else "fire_campfire"
    out = sys.argv[2] if len(sys.argv) > 2 else "contact_sheet.png"
    sheet = contact_sheet(scene, range(0, 64, 8), size=(160, 90), columns=4)
    Image.fromarray(sheet).save(out)
    print(f"wrote {out} ({sheet.shape[1]}x{sheet.shape[0]})")
