"""Files written whole or not at all: a temporary file in the same folder, then a rename.

SIGINT and SIGTERM are held off for the few milliseconds of the write and rename (POSIX), so
an interrupted run (Ctrl-C, ``timeout``, a scheduler) leaves either the old file or the new one,
never a partial file or a temporary one. Used for frames, statistics and reports.
"""

from __future__ import annotations

import contextlib
import os
import signal
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
from PIL import Image

_HELD = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Delay SIGINT/SIGTERM until the block is done (POSIX; elsewhere a no-op); blocks nest."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """``write(tmp)`` then rename ``tmp`` to ``path``; interrupts wait until it is done, and a
    failure leaves neither a temporary file nor a partial ``path``."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with signals_held():
        try:
            write(tmp)
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """``data`` to ``path`` atomically (:func:`write_atomic`)."""
    write_atomic(path, lambda tmp: tmp.write_bytes(data))


def write_png_atomic(path: Path, rgb: np.ndarray) -> None:
    """Write ``rgb`` (H, W, 3|4 uint8) to ``path`` as PNG atomically (:func:`write_atomic`)."""
    write_atomic(path, lambda tmp: Image.fromarray(rgb).save(tmp, format="PNG"))


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write at leisure (a long encode): renamed to ``path``
    when the block ends normally, removed when it raises (Ctrl-C included). Unlike
    :func:`write_atomic` interrupts are held off only for the rename, so a long write can still
    be interrupted."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        with signals_held():
            os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
