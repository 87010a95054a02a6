"""The ``noisefx`` command line: one module per command; the only place that prints for users
and sets exit codes."""

from noisefx.cli.main import UsageError, build_parser, main

__all__ = ["UsageError", "build_parser", "main"]
