"""Showing a changed scene: :func:`apply_change`, the one place a panel edit reaches GL.

It goes through :func:`noisefx.scene.live.apply_config`: a key that only feeds uniforms updates
the running pass, a key that changes defines, buffers or textures rebuilds only its pass, a key
a simulation depends on replays it to the frame shown, and a new fps, seed, pass list or service
builds a new host (the old one released only once the new one is built). The window then shows
exactly what ``capture --frame i`` writes with that value.
"""

from __future__ import annotations

from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.live import apply_config


def apply_change(host: SceneHost, config: SceneConfig) -> SceneHost:
    """The host that shows ``config`` in place of ``host`` (if building fails, the exception
    propagates and ``host`` still shows the last good scene)."""
    return apply_config(host, config)[0]
