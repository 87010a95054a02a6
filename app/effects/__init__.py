"""The effects, one package each (one room per effect): its settings, pass, float64 twin,
studies (sweeps and benchmarks) and spec. Effects import only the pass API and the layers
below it, never each other; what one offers another is a service the host hands out
(:mod:`noisefx.passes.api`). The list of built-in effects is :mod:`noisefx.scene.registry`."""
