"""The particles' float64 twins, one module per GPU stage it mirrors (``glsl/particles/``):
:mod:`.step` (``step.glsl``: one step of every particle, by transform feedback or compute),
:mod:`.field` (``field.glsl``: the velocity field a step samples, the vortex bake included),
:mod:`.vortex` (``vortex.glsl``: the curl-noise vortex, ramped near the solids), :mod:`.random`
(``random.glsl``: the PCG hash, bit-exact), :mod:`.fluid` (the grid fluid's kernels in
``fluid/``) and :mod:`.sprite` (``sprite.glsl``, ``sprite_splat.comp``: what the sprites add to
each pixel). Plain numpy: no GL (tests/test_effect_template.py); the pass uploads the fluid
twin's ground columns. Their parameters are the runtime's own (:mod:`..params`,
:mod:`..limits`, :mod:`..vortex`)."""
