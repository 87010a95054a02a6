"""Render the gallery (README, docs/noise.md): one labelled tile per registered noise function.

Usage: .venv/bin/python tools/gallery.py [OUT.png]   (default assets/gallery/noise.png)
Each tile is 160x160 pixels over 6 lattice units (hash back-end 1, seed 0, z = 0.5, t = 0.25);
fractal sums use the default five weights; curl and gradients are shown as RGB.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from noisefx.gl.context import create_headless  # noqa: E402
from noisefx.noise.grid import GridSampler  # noqa: E402
from noisefx.noise.image import ImageRequest, encode, render_noise  # noqa: E402
from noisefx.noise.registry import REGISTRY  # noqa: E402
from noisefx.noise.sampler import NoiseSampler  # noqa: E402

TILE, LABEL, COLUMNS = 160, 16, 4


def main(out: Path) -> None:
    gl = create_headless("auto")
    sampler = NoiseSampler(gl.ctx)
    grids = GridSampler(sampler)
    names = sorted(REGISTRY)
    rows = -(-len(names) // COLUMNS)
    sheet = Image.new("RGB", (COLUMNS * TILE, rows * (TILE + LABEL)), (24, 24, 24))
    draw = ImageDraw.Draw(sheet)
    for k, name in enumerate(names):
        tile = name in ("perlin2_periodic", "perlin3_periodic")
        request = ImageRequest(name, (TILE, TILE), scale=6.0, z=0.5, w=0.25, tile=tile,
                               params={"hash": 1, "seed": 0})
        pixels = encode(render_noise(grids, request), 8)
        image = Image.fromarray(pixels).convert("RGB")
        x, y = (k % COLUMNS) * TILE, (k // COLUMNS) * (TILE + LABEL)
        sheet.paste(image, (x, y + LABEL))
        draw.text((x + 4, y + 2), name, fill=(230, 230, 230))
    grids.release()
    sampler.release()
    renderer = gl.renderer
    gl.release()
    out.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(out, optimize=True)
    print(f"{out}: {len(names)} functions, {renderer}; mean {np.asarray(sheet).mean():.1f}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "assets/gallery/noise.png")
