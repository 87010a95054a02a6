"""The services a scene's passes offer each other, gathered from the pass specs.

Before any pass is built the host asks every present pass's spec what it offers - the ground
it is (``PassSpec.ground``: the landscape's height field), the solids it places
(``PassSpec.solids``), the point lights it emits (``PassSpec.point_lights``) - and hands the
result to every pass in ``BuildContext.services``. So the particles keep out of the occluders'
solids without naming the occluders, a fire unit stands on the terrain without naming the
landscape, and a scene without an emitter compiles no light code. The ground comes first:
solids with ``on_ground`` are placed on it here (:func:`~noisefx.passes.solids.grounded`:
each with its plinth where the ground falls away under it), the same way the occluders place
them.
"""

from __future__ import annotations

from noisefx.passes import solids
from noisefx.passes.api import Services
from noisefx.passes.lights import point_light_count
from noisefx.passes.spec import pass_seed
from noisefx.scene.config import SceneConfig
from noisefx.schema.kinds import SceneError


def scene_services(config: SceneConfig) -> Services:
    """The :class:`~noisefx.passes.api.Services` of ``config``'s present passes."""
    specs = [(config.spec(name), settings) for name, settings in config.passes.items()]
    grounds = [g for spec, s in specs
               if (g := spec.ground_of(s, pass_seed(config.render.seed, spec.name))) is not None]
    ground = grounds[0] if grounds else None
    try:
        found = solids.gather([solids.grounded(spec.solids_of(s), ground) for spec, s in specs])
    except ValueError as exc:
        raise SceneError(str(config.source), "", None, str(exc)) from None
    lights = point_light_count(sum(spec.lights_of(s) for spec, s in specs))
    return Services(solids=found, point_lights=lights, ground=ground)
