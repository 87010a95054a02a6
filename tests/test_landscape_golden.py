"""Golden image of the grazing landscape scene (the flight's golden is rendered for every
built-in pass by tests/test_host.py), its wireframe overlay, and the flight over the
derivative-damped fBm (landscape.noise.function = "fbm2_damped")."""

from __future__ import annotations

import pytest

from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.testing import Golden
from tests.frames import hosted
from tests.scenes import GOLDEN_SIZE


def _render(ctx, sets: tuple[str, ...] = ()):
    cfg = apply_sets(load_scene("landscape_grazing"),
                     [f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]", *sets])
    with hosted(ctx, cfg) as host:
        host.frame(0)
        return host.read_rgb()


@pytest.mark.parametrize("name, sets", [
    ("landscape_grazing", ()),
    ("landscape_grazing_wireframe", ("landscape.wireframe=true",)),
    # the normal split off: the image from before the split (its golden is that one's file)
    ("landscape_grazing_split_off", ('landscape.normal_split="off"',)),
])
@pytest.mark.gl41
def test_grazing_golden(ctx, golden: Golden, name, sets) -> None:
    golden(name, _render(ctx, sets))


@pytest.mark.gl41
def test_damped_fbm_golden(ctx, golden: Golden) -> None:
    """The flight (frame 45) over the derivative-damped fBm, 500 m of height per unit: sharp
    ridges over smooth slopes and valleys (the plain fBm's flight is tests/test_host.py's)."""
    cfg = apply_sets(load_scene("landscape"),
                     [f"render.size=[{GOLDEN_SIZE[0]}, {GOLDEN_SIZE[1]}]",
                      "landscape.noise.function=fbm2_damped", "landscape.height_scale=500.0"])
    with hosted(ctx, cfg) as host:
        host.frame(45)
        golden("landscape_damped", host.read_rgb())


@pytest.mark.parametrize("wireframe", [False, True])
def test_only_the_chosen_variant_is_compiled(ctx, wireframe: bool) -> None:
    """The wireframe geometry shader is part of the program only when the key asks for it."""
    cfg = apply_sets(load_scene("landscape_grazing"),
                     ["render.size=[64, 36]", f"landscape.wireframe={str(wireframe).lower()}"])
    with hosted(ctx, cfg) as host:
        programs = [b.name for b in host.built() if b.kind == "program"]
    landscape = [name for name in programs if "landscape/landscape.tese" in name]
    assert len(landscape) == 1
    assert ("landscape/wire.geom" in landscape[0]) is wireframe
