"""The ``noisefx`` command line: one module per command (info, capture, demo, noise, bench,
report) assembled in :mod:`noisefx.cli.main`; the only place that prints for users and sets
exit codes. No module here names an effect: ``bench`` and ``report`` are built from the
registry."""
