"""The effects, one package each (one room per effect), all built from one template: its spec
(``__init__``), settings (``settings.py``), the pass (``<name>.py``) with its GPU helpers
beside it, its float64 twins (``twin/``, one module per GPU stage) and its studies
(``studies/``: sweeps, benchmarks, tuning knobs, extreme cases), which nothing that renders
imports (docs/adding-an-effect.md, tests/test_effect_template.py). Effects import only the pass
API and the layers below it, never each other; what one offers another is a service the host
hands out (:mod:`noisefx.passes.api`). The list of built-in effects is
:mod:`noisefx.scene.registry`."""
