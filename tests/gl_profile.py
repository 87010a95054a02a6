"""The GL 4.1 profile: Mesa told to be the driver macOS offers (OpenGL 4.1 core, GLSL 4.10, no
compute shaders, storage buffers, image load/store or clip control), so the passes that can
run there are shown to render their goldens and the others to be refused in one line.

``tools/test --gl41`` (CI: ``.ci/run``) sets :data:`ENV` in every test process before its GL
context exists (``tests/conftest.py``) and runs only the tests marked ``gl41``: the goldens and
the bad-input tests. Subprocesses inherit it. :func:`active` says whether this run is one.
"""

from __future__ import annotations

import os

# what a macOS GL 4.1 core context lacks of llvmpipe's 4.5: GL_ARB_clip_control too, so the
# standard-depth path (no reversed-Z) runs there as it would on a Mac
EXTENSIONS_OFF = ("GL_ARB_compute_shader", "GL_ARB_shader_storage_buffer_object",
                  "GL_ARB_shader_image_load_store", "GL_ARB_clip_control")
ENV = {
    "MESA_GL_VERSION_OVERRIDE": "4.1",
    "MESA_GLSL_VERSION_OVERRIDE": "410",
    "MESA_EXTENSION_OVERRIDE": " ".join(f"-{name}" for name in EXTENSIONS_OFF),
}
MARKER = "NOISEFX_TEST_PROFILE"          # set to "gl41" in the processes of a profile run
# what the profile may refuse, and the line it refuses it with
REFUSED = {"particles": "OpenGL 4.3 (storage buffers in the step); this context has 4.1"}


def active() -> bool:
    """Whether this test process runs under the GL 4.1 profile."""
    return os.environ.get(MARKER) == "gl41"


def enter() -> None:
    """Set the profile's environment in this process (before any GL context is made)."""
    os.environ.update(ENV)
    os.environ[MARKER] = "gl41"
