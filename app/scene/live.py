"""Changes applied to a running scene at the least cost: the demo's panel, its scripts and hot
reload go through :func:`apply_config`.

Every key has a live class (``setting(..., live=...)``, :data:`noisefx.schema.fields.LIVE`):

* ``uniform`` - the pass reads it while drawing: its ``update(settings)`` takes the new section
  and the next frame shows it;
* ``rebuild`` (the default) - the pass is built again (defines, buffers, textures); its cached
  programs and the shared noise tables stay;
* ``resimulate`` (the default of a pass with a simulation) - built again, and the simulations
  reset, so the next frame replays them to the frame shown.

The fixed sections: the camera, the light and the output keys are read every frame; a new
``render.fps`` or ``render.seed``, a pass added or removed, or a change to what the passes offer
each other (the solids, the point lights) needs a new host. In every case the frame after the
change equals a fresh capture of the new scene (tests/test_live.py).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import moderngl

from noisefx.passes.spec import PassSpec
from noisefx.scene.config import SceneConfig
from noisefx.scene.host import SceneHost
from noisefx.scene.services import scene_services
from noisefx.schema.fields import spec_fields


@dataclass
class Applied:
    """What :func:`apply_config` did, for the panel and the tests."""

    uniform: list[str] = field(default_factory=list)      # passes updated in place
    rebuilt: list[str] = field(default_factory=list)      # passes built again
    resimulated: bool = False                              # simulations reset (replay)
    new_host: bool = False                                 # the whole scene built again

    def summary(self) -> str:
        if self.new_host:
            return "scene rebuilt"
        parts = [f"{n} updated" for n in self.uniform] + [f"{n} rebuilt" for n in self.rebuilt]
        if self.resimulated:
            parts.append("simulations replayed")
        return ", ".join(parts) or "no change"


def live_class(spec: PassSpec, key: str, simulates: bool) -> str:
    """The live class of ``spec``'s top-level key (its own, or the section's default)."""
    for f in spec_fields(spec.settings):
        if f.name == key:
            live = f.metadata["spec"].live
            if live is not None:
                return live
            break
    return "resimulate" if simulates else "rebuild"


def changed_keys(old: Any, new: Any) -> list[str]:
    """The top-level fields of two sections that differ."""
    return [f.name for f in dataclasses.fields(old) if getattr(old, f.name) != getattr(new, f.name)]


def _needs_new_host(host: SceneHost, config: SceneConfig) -> bool:
    old = host.config
    if list(old.passes) != list(config.passes) or old.specs != config.specs:
        return True
    if (old.render.fps, old.render.seed) != (config.render.fps, config.render.seed):
        return True
    return scene_services(config) != host.services


def apply_config(host: SceneHost, config: SceneConfig,
                 make_host: Callable[[moderngl.Context, SceneConfig], SceneHost] | None = None
                 ) -> tuple[SceneHost, Applied]:
    """Bring the running ``host`` to ``config``: the same host updated in place, or a new one
    (the old one released) when the change needs it. ``config`` is validated already."""
    applied = Applied()
    if _needs_new_host(host, config):
        size = host.size
        made = (make_host or (lambda c, cfg: SceneHost(c, cfg, size=size)))(host.ctx, config)
        made.collect_stats = host.collect_stats
        host.release()                 # only once the new one is built: a failure keeps it
        applied.new_host = True
        return made, applied
    for name, settings in config.passes.items():
        old = host.config.passes[name]
        keys = changed_keys(old, settings)
        if not keys:
            continue
        spec = config.spec(name)
        simulates = host.has_simulation(name)
        classes = {live_class(spec, k, simulates) for k in keys}
        if classes == {"uniform"} and host.update_pass(name, settings):
            applied.uniform.append(name)
        else:
            applied.resimulated |= host.rebuild_pass(name, settings)
            applied.rebuilt.append(name)
    host.set_fixed(config)
    host.config = config
    return host, applied
