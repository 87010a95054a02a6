"""Showing a changed scene: :func:`apply_change`, the one place a panel edit reaches GL.

For now every change is applied the simplest correct way: a new :class:`SceneHost` for the
new validated config on the same context and size, the old one released. Its simulations
start from step 0 and replay to the frame shown on the next ``host.frame(i)``, so the window
shows exactly what ``capture --frame i`` writes with that value. A later version can make
some key classes cheaper here (a value that is only a uniform needs no new programs) without
the panel or the viewer changing.
"""

from __future__ import annotations

from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost


def apply_change(host: SceneHost, config: SceneConfig) -> SceneHost:
    """The host that shows ``config`` in place of ``host`` (released once the new one is
    built; if building fails, the exception propagates and ``host`` is untouched)."""
    new = SceneHost(host.ctx, config, size=host.size)
    new.collect_stats = host.collect_stats
    host.release()
    return new
