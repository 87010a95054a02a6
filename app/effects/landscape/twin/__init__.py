"""The landscape's float64 twins, one module per GPU stage it mirrors: :mod:`.common`, the LOD
rules of ``glsl/landscape/common.glsl`` (edge levels, octave counts, height bounds), and
:mod:`.tese`, the evaluation stage ``glsl/landscape/landscape.tese`` (the displaced height
with the octaves the LOD keeps, and the mesh the tessellator makes of it). Plain numpy: no GL
(tests/test_effect_template.py). The height field with every octave is the ground service's
(:mod:`noisefx.effects.landscape.ground`)."""
