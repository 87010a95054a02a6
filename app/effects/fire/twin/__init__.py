"""The fire's float64 twins, one module per GPU stage it mirrors: :mod:`.march`, the ray
march of ``glsl/fire/march.glsl`` (the discrete emission-absorption integral, the jitter).
Plain numpy: no GL (tests/test_effect_template.py). The turbulence's twin is the noise
registry's, evaluated by :meth:`noisefx.effects.fire.fire.FirePass.turbulence_at`."""
