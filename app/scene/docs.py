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
`noisefx capture|demo|report|bench --set section.key=value` (repeatable) overrides any key
with the same checks and messages; the value is read as TOML (`2`, `true`, `[256, 144]`), else
as a string. A key of one entry of an array of tables is addressed by the entry's index,
from 0 in file order: `--set particles.emitters[0].rate=3000`,
`--set fire.units[1].position=[1,0,2]`, `--set occluders[4].radius=0.2` (an index past the end
is an error naming the array's length; setting an entry's `shape` drops the keys the new shape
does not use). A demo script's `set`, the demo panel's edits and `noisefx tune`'s choices
speak the same keys.

A scene saved by the demo (or written by `noisefx tune --out`) is the original file edited in
place: every comment and blank line stays, only the changed keys' lines are rewritten (their
trailing comments kept, at the same column, even a comment the new value makes stale: the
words are the user's), a key is added only when its value is not the default, and an entry
added to or removed from an array of tables touches that entry's lines only.
"""


def reference_markdown(specs: Sequence[PassSpec] = BUILTIN) -> str:
    """The scene-file reference: every section and key of ``specs`` (the built-in passes;
    a plugin's passes when given)."""
    return markdown_reference(scene_decls(specs), _PREAMBLE,
                              shared_tables=[(TABLE_TITLE, NoiseSettings)])
