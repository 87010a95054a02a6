"""The pytest plugin (``noisefx.testing.plugin``) in a throwaway project that is not noisefx:
``--update-goldens`` writes the golden and its renderer file, a plain run passes, a 4x4 change
fails with the figures and leaves the diff in the results folder, a missing golden names the
command that makes it, ``--goldens-dir`` and the ini keys move the folders, a golden from
another renderer is compared with the cross-driver margins and says so, and pytest-xdist
workers get the option. Synthetic images and a made-up renderer (the project's conftest
overrides ``golden_renderer``; asking the shared GL context fails the run), so no GL here but
in the last test, which runs the example a user would write, ``examples/test_my_scene.py``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from noisefx.testing import CROSS_DRIVER, DIFF_GAIN
from noisefx.testing.plugin import results_dir

EXAMPLE = Path(__file__).parents[1] / "examples" / "test_my_scene.py"

CONFTEST = '''
import os

import pytest


@pytest.fixture
def golden_renderer():
    return os.environ.get("FAKE_RENDERER", "renderer A")


@pytest.fixture(autouse=True)
def _no_gl(monkeypatch):
    import noisefx.gl.shared

    def refuse(*args):
        raise AssertionError("the shared GL context was asked for")

    monkeypatch.setattr(noisefx.gl.shared, "shared_context", refuse)
'''

TESTS = '''
import os

import numpy as np


def image():
    y, x = np.mgrid[0:36, 0:64]
    img = np.stack([x * 3 + 20, y * 5 + 20, (x + y) * 2 + 20], axis=-1)
    img = img + int(os.environ.get("SHIFT", "0"))
    if os.environ.get("BLOB"):
        img[10:14, 20:24] = 255 - img[10:14, 20:24]        # a 4x4 change
    return img.astype(np.uint8)


def test_blob(golden):
    golden("blob", image())


def test_missing(golden):
    golden("nothing_here", image())


def test_flag(update_goldens):
    assert update_goldens == bool(os.environ.get("EXPECT_UPDATE"))
'''


def image(blob: bool = False) -> np.ndarray:
    """The inner tests' image, made here the same way."""
    y, x = np.mgrid[0:36, 0:64]
    img = np.stack([x * 3 + 20, y * 5 + 20, (x + y) * 2 + 20], axis=-1)
    if blob:
        img[10:14, 20:24] = 255 - img[10:14, 20:24]
    return img.astype(np.uint8)


def read(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path))


def test_the_plugin_in_a_project_that_is_not_noisefx(pytester: pytest.Pytester,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    pytester.makeini("[pytest]\n")
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(test_scene=TESTS)
    golden, results = pytester.path / "tests" / "golden", pytester.path / ".noisefx-results"
    for var in ("SHIFT", "BLOB", "EXPECT_UPDATE", "FAKE_RENDERER"):
        monkeypatch.delenv(var, raising=False)

    # --update-goldens writes the golden and its renderer file
    monkeypatch.setenv("EXPECT_UPDATE", "1")
    run = pytester.runpytest_inprocess("--update-goldens", "-k", "blob or flag", "-rP")
    run.assert_outcomes(passed=2)
    assert np.array_equal(read(golden / "blob.png"), image())
    assert (golden / "blob.renderer.txt").read_text() == "renderer A\n"
    run.stdout.fnmatch_lines(["noisefx: --update-goldens: rewriting the goldens in *golden",
                              "golden blob: written from renderer A - look at *blob.png*"])
    monkeypatch.delenv("EXPECT_UPDATE")

    # a plain run compares and passes, the figures printed
    run = pytester.runpytest_inprocess("-k", "blob or flag", "-rP")
    run.assert_outcomes(passed=2)
    run.stdout.fnmatch_lines(["golden blob: RMS 0.000, 0 px off by > 2, largest cluster 0 px*"])
    assert "rewriting" not in run.stdout.str() and not results.exists()

    # a 4x4 change fails: the figures in the message, the images in the test's results folder
    monkeypatch.setenv("BLOB", "1")
    run = pytester.runpytest_inprocess("-k", "blob")
    run.assert_outcomes(failed=1)
    run.stdout.fnmatch_lines([
        "E * golden blob: 16 pixels off by > 2 (allowed 8); a cluster of 16 off pixels at x, y "
        "(20, 10, 23, 13) (allowed 4); a difference of * levels at x, y *; RMS *; "
        "golden from renderer A, this run renderer A; images in *test_blob"])
    folder = results / "test_blob"
    assert np.array_equal(read(folder / "blob.actual.png"), image(blob=True))
    assert np.array_equal(read(folder / "blob.expected.png"), image())
    diff = read(folder / "blob.diff.png").astype(int)
    changed = np.abs(image(blob=True).astype(int) - image()) * DIFF_GAIN
    assert np.array_equal(diff, np.minimum(changed, 255))
    assert diff[10:14, 20:24].min() > 0 and diff.sum() == diff[10:14, 20:24].sum()

    # a golden from another renderer: the cross-driver margins, said on a pass and a failure
    (golden / "blob.renderer.txt").write_text("renderer B\n")
    run = pytester.runpytest_inprocess("-k", "blob")
    run.assert_outcomes(failed=1)
    run.stdout.fnmatch_lines(["E * a cluster of 16 off pixels * (allowed "
                              f"{CROSS_DRIVER.max_cluster})*golden from renderer B, this run "
                              "renderer A: compared with the cross-driver margins*"])
    monkeypatch.delenv("BLOB")
    monkeypatch.setenv("SHIFT", "1")                 # fails the same-renderer bias rule
    run = pytester.runpytest_inprocess("-k", "blob", "-rP")
    run.assert_outcomes(passed=1)
    run.stdout.fnmatch_lines(["golden blob: RMS 1.000, 0 px off by > 4, *, bias ?+1.000, "
                              "+1.000, +1.000?; golden from renderer B, this run renderer A: "
                              "compared with the cross-driver margins"])
    assert not (folder / "blob.diff.png").exists()   # a pass clears the stale images
    monkeypatch.setenv("FAKE_RENDERER", "renderer B")
    run = pytester.runpytest_inprocess("-k", "blob")
    run.assert_outcomes(failed=1)
    run.stdout.fnmatch_lines(["E * mean shift 1.000 levels in a channel (allowed 0.75); RMS *"])
    monkeypatch.delenv("SHIFT")
    monkeypatch.delenv("FAKE_RENDERER")

    # a missing golden fails with the command that makes it
    run = pytester.runpytest_inprocess("-k", "missing")
    run.assert_outcomes(failed=1)
    run.stdout.fnmatch_lines(["E * golden nothing_here: *nothing_here.png missing: make it "
                              "with `pytest --update-goldens`, look at it, commit it"])

    # --goldens-dir (relative to the invocation folder) and the ini keys (to the rootdir)
    run = pytester.runpytest_inprocess("-k", "blob", "--goldens-dir", "shots")
    run.stdout.fnmatch_lines([f"E * {pytester.path / 'shots' / 'blob.png'} missing*"])
    pytester.runpytest_inprocess("-k", "blob", "--goldens-dir", "shots", "--update-goldens")
    assert (pytester.path / "shots" / "blob.renderer.txt").read_text() == "renderer A\n"
    pytester.makeini("[pytest]\nnoisefx_goldens_dir = images/golden\n"
                     "noisefx_results_dir = out/results\n")
    pytester.runpytest_inprocess("-k", "blob", "--update-goldens").assert_outcomes(passed=1)
    assert np.array_equal(read(pytester.path / "images" / "golden" / "blob.png"), image())
    monkeypatch.setenv("BLOB", "1")
    sub = pytester.mkdir("sub")                      # the ini paths do not follow the cwd
    monkeypatch.chdir(sub)
    pytester.runpytest_inprocess("-k", "blob", str(pytester.path)).assert_outcomes(failed=1)
    assert (pytester.path / "out" / "results" / "test_blob" / "blob.diff.png").is_file()


def test_xdist_workers_get_the_option_and_the_folders(pytester: pytest.Pytester,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    pytester.makeini("[pytest]\nnoisefx_goldens_dir = g\n")
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(test_scene=TESTS)
    for var in ("SHIFT", "BLOB", "FAKE_RENDERER"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("EXPECT_UPDATE", "1")
    run = pytester.runpytest_inprocess("-n", "2", "--update-goldens", "-k", "blob or flag")
    run.assert_outcomes(passed=2)
    run.stdout.fnmatch_lines(["created: 2/2 workers"])
    assert np.array_equal(read(pytester.path / "g" / "blob.png"), image())


def test_a_results_folder_is_named_after_the_test(pytestconfig: pytest.Config) -> None:
    base = pytestconfig.rootpath / ".noisefx-results"
    assert results_dir(pytestconfig, "test_x[a/b c]") == base / "test_x_a_b_c"
    long = results_dir(pytestconfig, "test_" + "y" * 200)
    assert long.parent == base and len(long.name) == 99 and long.name.startswith("test_yyy")


def test_the_example_renders_a_bundled_scene_and_passes(pytester: pytest.Pytester) -> None:
    """examples/test_my_scene.py as a user runs it, with the real renderer (the shared
    headless context): written with --update-goldens, then compared."""
    pytester.makeini("[pytest]\n")
    shutil.copy(EXAMPLE, pytester.path / EXAMPLE.name)
    pytester.runpytest_inprocess("--update-goldens").assert_outcomes(passed=1)
    golden = pytester.path / "tests" / "golden"
    assert read(golden / "sky_64x36.png").shape == (36, 64, 3)
    from noisefx.gl.shared import shared_context

    assert (golden / "sky_64x36.renderer.txt").read_text() == shared_context().renderer + "\n"
    pytester.runpytest_inprocess("-rP").assert_outcomes(passed=1)
