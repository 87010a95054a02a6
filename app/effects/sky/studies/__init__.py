"""The sky's studies: only its extreme case (:mod:`.extremes`, a camera 9.9e6 m out). It has
no sweep, benchmark or tuning knob, so its spec names no ``studies=`` module; nothing that
renders imports this package (tests/test_effect_template.py)."""
