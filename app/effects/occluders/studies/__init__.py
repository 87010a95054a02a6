"""The occluders' studies: only their extreme case (:mod:`.extremes`, the scene 9.9e6 m out).
They have no sweep, benchmark or tuning knob, so their spec names no ``studies=`` module;
nothing that renders imports this package (tests/test_effect_template.py)."""
