"""Golden files: an image compared with ``<name>.png``, the renderer that made it beside it.

A golden is a PNG and a one-line ``<stem>.renderer.txt`` holding the ``GL_RENDERER`` string it
was made with. :func:`assert_matches_golden` writes both on update; otherwise it compares with
:data:`~noisefx.testing.rules.DEFAULT` when this run's renderer is the golden's and with
:data:`~noisefx.testing.rules.CROSS_DRIVER` (and says so) when it is another or unknown, and
on failure leaves the actual, expected and magnified diff images in a results folder.
:class:`Golden` is what the pytest plugin's ``golden`` fixture hands a test.

This run's renderer, unless given, is that of :func:`noisefx.gl.shared.shared_context`, asked
only when it is needed (an update, or a golden with a renderer file), so comparing with a
golden made elsewhere needs no GL context.
"""

from __future__ import annotations

import dataclasses
import os
import re
from pathlib import Path

import numpy as np
from PIL import Image

from noisefx.atomic import write_atomic, write_bytes_atomic
from noisefx.testing.constants import DIFF_GAIN, UPDATE_COMMAND
from noisefx.testing.rules import CROSS_DRIVER, DEFAULT, Comparison, Tolerance, check_image
from noisefx.testing.rules import compare as compare_images

__all__ = ["Golden", "assert_matches_golden", "renderer_file"]

_NAME = re.compile(r"[A-Za-z0-9_.\-]+(/[A-Za-z0-9_.\-]+)*")
_SUFFIXES = (".actual.png", ".expected.png", ".diff.png")


def renderer_file(path: str | os.PathLike[str]) -> Path:
    """The file beside golden ``path`` naming the renderer that made it: ``<stem>.renderer.txt``."""
    path = Path(path)
    return path.with_name(f"{path.stem}.renderer.txt")


def assert_matches_golden(image: np.ndarray, path: str | os.PathLike[str], *,
                          tolerance: Tolerance | None = None, update: bool = False,
                          renderer: str | None = None,
                          results_dir: str | os.PathLike[str] | None = None,
                          name: str | None = None) -> Comparison | None:
    """Assert ``image`` ((H, W) or (H, W, C) uint8) matches the golden PNG at ``path``.

    ``update``: write (or rewrite) ``path`` and its :func:`renderer_file` instead, and return
    None. Otherwise a missing golden raises ``AssertionError`` naming :data:`UPDATE_COMMAND`;
    the comparison uses ``tolerance`` when given, else :data:`DEFAULT` when the golden's
    renderer file names this run's renderer and :data:`CROSS_DRIVER` (said in the note and the
    message) when it names another or is missing. ``renderer`` is this run's ``GL_RENDERER``
    (None: the shared headless context's, made only when needed). On failure (or a size or
    channel count that differs) the actual, expected and diff (x :data:`DIFF_GAIN`) images go
    to ``results_dir`` as ``<name>.actual.png``, ``.expected.png``, ``.diff.png`` (none when
    ``results_dir`` is None) and ``AssertionError`` carries the figures, the failed rules and
    both renderers; on a pass, stale failure images of ``name`` there are removed and the
    :class:`Comparison` returned. ``name`` defaults to the golden's stem. Bad input raises
    ``ValueError`` (one line).
    """
    __tracebackhide__ = True      # pytest shows the caller's line, not this function's
    image = _plain(check_image(image, "image"))
    path = Path(path)
    name = path.stem if name is None else _check_name(name)
    results = None if results_dir is None else Path(results_dir)
    made_by = renderer_file(path)
    if update:
        this = _this_renderer(renderer)
        path.parent.mkdir(parents=True, exist_ok=True)
        _write_png(path, image)
        _write_text(made_by, this + "\n")
        _clear_failure(results, name)
        return None
    if not path.is_file():
        raise AssertionError(f"golden {name}: {path} missing: make it with `{UPDATE_COMMAND}`, "
                             "look at it, commit it")
    expected = _read_png(path)
    stored = made_by.read_text().strip() if made_by.is_file() else None
    this = renderer if renderer is not None or stored is None else _this_renderer(None)
    origin = (f"golden from {stored or f'an unknown renderer (no {made_by.name})'}, "
              f"this run {this or 'not asked'}")
    if expected.shape != image.shape:
        where = _write_failure(results, name, image, expected)
        raise AssertionError(f"golden {name}: the image is {_describe(image)}, the golden "
                             f"{_describe(expected)}; {origin}{where}")
    same = stored is not None and stored == this
    note = "" if same else f"{origin}: compared with the cross-driver margins"
    if tolerance is None:
        tolerance = DEFAULT if same else CROSS_DRIVER
    elif not same:
        note = f"{origin}: compared with the tolerance given, not the cross-driver margins"
    result = dataclasses.replace(compare_images(image, expected, tolerance), note=note)
    if not result.ok:
        where = _write_failure(results, name, image, expected)
        raise AssertionError(f"golden {name}: " + "; ".join(result.failures())
                             + f"; {result.summary()}" + ("" if note else f"; {origin}")
                             + where)
    _clear_failure(results, name)
    return result


@dataclasses.dataclass(frozen=True)
class Golden:
    """The ``golden`` fixture: ``golden(name, image, tolerance=None, *, renderer=None,
    update=None)`` compares ``image`` with ``<goldens_dir>/<name>.png``
    (:func:`assert_matches_golden`; with ``update`` it writes the golden instead), leaves
    failure images in ``results_dir`` and prints the figures (``golden NAME: RMS ...``) on a
    pass."""

    goldens_dir: Path
    results_dir: Path
    update: bool = False          # --update-goldens: write goldens instead of comparing
    renderer: str | None = None   # this run's renderer; None: the shared context's, lazily

    def path(self, name: str) -> Path:
        """The golden PNG of ``name`` (``/`` in ``name`` makes subfolders)."""
        return self.goldens_dir / f"{_check_name(name)}.png"

    def __call__(self, name: str, image: np.ndarray, tolerance: Tolerance | None = None, *,
                 renderer: str | None = None, update: bool | None = None) -> Comparison | None:
        """Compare ``image`` with golden ``name`` or, with ``--update-goldens``, write it.

        ``renderer`` overrides the fixture's for this image (one rendered elsewhere, e.g. in a
        subprocess); ``update=False`` never writes (a second check of a golden another test
        writes). Returns the :class:`Comparison` on a pass, None after a write."""
        __tracebackhide__ = True
        path = self.path(name)
        update = self.update if update is None else update
        result = assert_matches_golden(image, path, tolerance=tolerance, update=update,
                                       renderer=self.renderer if renderer is None else renderer,
                                       results_dir=self.results_dir, name=name)
        if result is None:
            made_by = renderer_file(path).read_text().strip()
            print(f"golden {name}: written from {made_by} - look at {path} before committing")
        else:
            print(f"golden {name}: {result.summary()}")
        return result


def _this_renderer(renderer: str | None) -> str:
    if renderer is not None:
        return renderer
    from noisefx.gl.shared import shared_context  # lazy: GL (moderngl) only when asked

    return shared_context().renderer


def _check_name(name: str) -> str:
    if not isinstance(name, str) or not _NAME.fullmatch(name) or any(
            part in (".", "..") for part in name.split("/")):
        raise ValueError(f"golden name {name!r}: use letters, digits, '_', '-', '.' "
                         "(and '/' between folders)")
    return name


def _plain(image: np.ndarray) -> np.ndarray:
    """A PNG holds (H, W) for one channel: (H, W, 1) is stored and compared as (H, W)."""
    if image.ndim == 3 and image.shape[2] == 1:
        return image[..., 0]
    if image.ndim == 3 and image.shape[2] > 4:
        raise ValueError(f"image: a PNG holds 1 to 4 channels, got {image.shape}")
    return image


def _describe(image: np.ndarray) -> str:
    channels = 1 if image.ndim == 2 else image.shape[2]
    return f"{image.shape[1]}x{image.shape[0]} with {channels} channel(s)"


def _read_png(path: Path) -> np.ndarray:
    with Image.open(path) as img:
        if img.mode not in ("L", "LA", "RGB", "RGBA"):
            img = img.convert("RGBA" if "A" in img.getbands() or "transparency" in img.info
                              else "RGB")
        return np.asarray(img)


def _write_png(path: Path, image: np.ndarray) -> None:
    write_atomic(path, lambda tmp: Image.fromarray(image).save(tmp, format="PNG"))


def _write_text(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())


def _write_failure(results: Path | None, name: str, actual: np.ndarray,
                   expected: np.ndarray) -> str:
    """Actual, expected and (same shape) the magnified diff into ``results``; the message's
    ending that says where they are."""
    if results is None:
        return ""
    _clear_failure(results, name)
    stem = results / name
    stem.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(actual).save(f"{stem}.actual.png")
    Image.fromarray(expected).save(f"{stem}.expected.png")
    if actual.shape == expected.shape:
        Image.fromarray(_diff_image(actual, expected)).save(f"{stem}.diff.png")
    return f"; images in {stem.parent}"


def _diff_image(actual: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """|actual - expected| x DIFF_GAIN, clipped, opaque: with an alpha channel (LA, RGBA) its
    difference shows in every colour channel instead (a diff image's own alpha would hide it)."""
    diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16)) * DIFF_GAIN
    if diff.ndim == 3 and diff.shape[2] in (2, 4):
        diff = np.maximum(diff[..., :-1], diff[..., -1:])
        if diff.shape[2] == 1:
            diff = diff[..., 0]
    return np.clip(diff, 0, 255).astype(np.uint8)


def _clear_failure(results: Path | None, name: str) -> None:
    if results is None:
        return
    for suffix in _SUFFIXES:
        Path(f"{results / name}{suffix}").unlink(missing_ok=True)
