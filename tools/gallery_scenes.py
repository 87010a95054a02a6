"""Render the README's scene gallery at 640x360: the showcase at dusk and by day,
showcase_far, and the landscape's flight over the derivative-damped fBm, each at the frame named
below with the keys set there (WebP, quality 90; the particles replay from frame 0).

Usage: .venv/bin/python tools/gallery_scenes.py [OUT_DIR]   (default assets/gallery)
The regression goldens (tests/golden/*.png, 256x144) are the small images of the same scenes.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import noisefx  # noqa: E402

SIZE = (640, 360)
DAMPED = {"landscape.noise.function": "fbm2_damped", "landscape.height_scale": 500.0}
SHOTS = (("showcase", 150, {}, "showcase"), ("showcase_day", 150, {}, "showcase_day"),
         ("showcase_far", 235, {}, "showcase_far"), ("landscape", 45, DAMPED, "landscape_damped"))


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for scene, frame, sets, name in SHOTS:
        start = time.perf_counter()
        pixels = noisefx.render(scene, frame, size=SIZE, sets=sets)
        path = out / f"{name}.webp"
        Image.fromarray(pixels).save(path, quality=90, method=6)
        print(f"{path}: frame {frame}, {SIZE[0]}x{SIZE[1]}, mean {np.asarray(pixels).mean():.1f}, "
              f"{time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "assets/gallery")
