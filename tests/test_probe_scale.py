"""The studies' read-backs follow the render size: below ``render.scale`` 1 the HDR target and
the depth are the scaled size, not the output's (``noisefx.study.probe``)."""

from __future__ import annotations

import numpy as np

from noisefx.scene.loader import load_scene
from noisefx.scene.overrides import apply_sets
from noisefx.study.probe import image_rays, pixel_rays, read_hdr
from tests.frames import hosted


def test_read_hdr_and_the_rays_are_at_the_render_size(ctx) -> None:
    """At scale 0.5 of 64x36: the HDR read, the depth and the rays are 32x18 and agree; the
    output stays 64x36. (Before, read_hdr reshaped the half-size target to the output size
    and raised.)"""
    cfg = apply_sets(load_scene("sky"), ["render.size=[64, 36]", "render.scale=0.5"])
    with hosted(ctx, cfg) as host:
        host.frame(0)
        assert host.read_rgb().shape == (36, 64, 3)
        hdr = read_hdr(host, top_first=True)
        depth = host.targets.read_depth()
        assert hdr.shape == (18, 32, 3) and depth.shape[:2] == (18, 32)
        camera = host.camera_at(0.0)
        rays, _ = pixel_rays(host, camera)
        assert rays.shape == (18 * 32, 3)
        top, _ = image_rays(host, camera)
        assert top.shape == (18, 32, 3)
        assert np.allclose(np.linalg.norm(top, axis=2), 1.0)
        assert top[0, 0, 1] > top[-1, 0, 1]          # row 0 = the top row: looks higher


def test_a_render_size_mask_maps_to_the_output_by_nearest_pixel_centre() -> None:
    """The fire sweep's flicker rows compare output images over the fire's pixels, found in
    the render-size HDR: the mask is mapped by nearest pixel centre (at scale 0.5 each
    render pixel covers 2x2 output pixels; at 1 it is unchanged)."""
    from noisefx.effects.fire.studies.sweep import _at_size

    mask = np.array([[True, False, False], [False, False, True]])
    up = _at_size(mask, (4, 6))
    assert up.shape == (4, 6)
    assert (up == np.kron(mask, np.ones((2, 2), bool))).all()
    assert _at_size(mask, (2, 3)) is mask
    odd = _at_size(mask, (3, 4))                      # scale 0.75-like: still a cover
    assert odd.shape == (3, 4) and odd[0, 0] and odd[-1, -1] and not odd[0, -1]
