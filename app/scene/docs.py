"""The scene-file reference (``docs/scene-reference.md``), generated from the same declarations
the validator checks: every fixed section and every key of the passes given."""

from __future__ import annotations

from collections.abc import Sequence

from noisefx.noise.settings import TABLE_TITLE, NoiseSettings
from noisefx.passes.spec import PassSpec
from noisefx.scene.config import scene_decls
from noisefx.scene.registry import BUILTIN
from noisefx.schema.reference import markdown_reference

_PREAMBLE = """
Scenes are TOML files; `noisefx` takes a path or the name of a bundled scene
(`assets/scenes/<name>.toml`). Every key is optional unless marked *required*.
Floats accept integers; integers accept neither floats nor booleans; NaN and ±inf are
rejected; arrays must have exactly the listed length; unknown keys and tables are errors.
Asset paths resolve relative to the scene file's folder, then the bundled assets folder,
and must stay inside one of them (no `../` or symlink escapes). Colours are sRGB (display)
values 0..1, as a colour picker shows them; passes decode them to linear light.
`noisefx capture|demo|report --set section.key=value` (repeatable) overrides any key with the
same checks and messages; the value is read as TOML (`2`, `true`, `[256, 144]`), else as a
string.
"""


def reference_markdown(specs: Sequence[PassSpec] = BUILTIN) -> str:
    """The scene-file reference: every section and key of ``specs`` (the built-in passes;
    a plugin's passes when given)."""
    return markdown_reference(scene_decls(specs), _PREAMBLE,
                              shared_tables=[(TABLE_TITLE, NoiseSettings)])
