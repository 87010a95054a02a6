"""What every command shares: the usage error (one line, exit 2)."""

from __future__ import annotations


class UsageError(Exception):
    """Bad command-line input; reported as one line, exit 2."""
