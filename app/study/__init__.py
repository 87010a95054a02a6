"""The study harness: how an effect measures itself, kept apart from what renders.

A layer of its own between the pass API and the effects (import-linter): an effect's
``studies/`` and the analysis layer import it, nothing that renders does.

* :mod:`.harness` - sweeps (:class:`~noisefx.study.harness.Sweep`, ``Case``, ``Row``),
  benchmarks (``Bench``, ``BenchResult``), the :class:`~noisefx.study.harness.Session` a
  study runs in and the ``Scenes`` protocol the scene layer implements for it;
* :mod:`.options` - a benchmark's typed options, which the command line maps to argparse;
* :mod:`.extreme` - stiff and extreme cases; :mod:`.tuning` - the tuner's knobs;
* :mod:`.metrics`, :mod:`.probe`, :mod:`.depthview` - what studies measure with (image
  metrics, the HDR target and per-pixel rays, the depth buffer as geometry).
"""
