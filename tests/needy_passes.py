"""Test passes no context can build: the box and the quad of :mod:`tests.fixture_passes`
renamed, one needing an OpenGL version from the future, one an extension nobody offers, one a
limit no driver reaches. Used in-process (``SPECS``) and by CLI subprocesses through
``NOISEFX_PASS_MODULES=tests.needy_passes`` (with ``tests.fixture_passes`` for a buildable
pass beside them)."""

from __future__ import annotations

import dataclasses

from noisefx.gl.caps import GLNeed
from tests import fixture_passes

BOX, QUAD = fixture_passes.SPECS[0], fixture_passes.SPECS[1]
SPECS = (
    dataclasses.replace(BOX, name="needs_gl99", scene="",
                        requires=(GLNeed("the far future", 990),)),
    dataclasses.replace(QUAD, name="needs_extension", scene="",
                        requires=(GLNeed("imaginary sprites",
                                         extensions=("GL_NOISEFX_imaginary",)),)),
    dataclasses.replace(BOX, name="needs_limit", scene="",
                        requires=(GLNeed("a million storage blocks",
                                         limits=(("GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS",
                                                  10 ** 6),)),)),
)
SCENE = """
[render]
size = [64, 36]
[camera]
position = [0.0, 1.5, 5.0]
target = [0.0, 1.0, 0.0]
[sky]
[test_box]
[needs_gl99]
[needs_extension]
[needs_limit]
"""
REFUSED = {
    "needs_gl99": "OpenGL 9.9 (the far future); this context has {version}",
    "needs_extension": "GL_NOISEFX_imaginary (imaginary sprites); this context does not offer it",
    "needs_limit": "GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS >= 1000000 (a million storage blocks); "
                   "this context has {storage}",
}
