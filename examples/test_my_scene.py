"""A golden-image test of a noisefx scene, as you would write it in your own project.

Copy it into your tests folder, make the golden once and look at it::

    pytest --update-goldens     # writes tests/golden/sky_64x36.png and sky_64x36.renderer.txt
    pytest                      # compares with it from now on

The ``golden`` fixture comes from noisefx's pytest plugin, loaded by pytest once noisefx is
installed (docs/testing-your-scenes.md).
"""

from __future__ import annotations

import noisefx
from noisefx.testing import Golden


def test_the_sky_at_frame_0(golden: Golden) -> None:
    image = noisefx.render("sky", 0, size=(64, 36))    # (36, 64, 3) uint8, the bundled sky
    golden("sky_64x36", image)
