"""The command line: --help everywhere, info, capture, and one-line exit-2 errors."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import moderngl
import numpy as np
import pytest

from noisefx.analysis.studies import benches
from noisefx.cli.main import main
from noisefx.schema.override import Override
from noisefx.study.options import add_arguments, options_from
from tests.scenes import main_exit, read_png, run_cli, write_scene

COMMANDS = [["info"], ["capture"], ["demo"], ["noise"], ["bench"], ["bench", "noise"],
            ["bench", "precision"]]


@pytest.mark.parametrize("command", [[], *COMMANDS])
def test_help(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main([*command, "--help"])
    assert done.value.code == 0
    assert "usage: noisefx" in capsys.readouterr().out


@pytest.mark.parametrize("backend", ["egl", "osmesa"])
def test_info_json_reports_gl4(backend: str) -> None:
    result = run_cli("info", "--json", "--backend", backend)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["backend"] == backend
    assert report["version_code"] >= 400
    limits = report["limits"]
    assert limits["GL_MAX_TESS_GEN_LEVEL"] >= 64  # GL 4.0 minimum
    assert limits["GL_MAX_PATCH_VERTICES"] >= 32
    assert limits["GL_MAX_TRANSFORM_FEEDBACK_BUFFERS"] >= 4
    assert len(limits["GL_MAX_COMPUTE_WORK_GROUP_COUNT"]) == 3


def test_capture_three_frames_and_repeatable(tmp_path: Path) -> None:
    first = run_cli("capture", "sky", "--frames", "3", "--size", "256x144",
                    "--out", str(tmp_path / "a"))
    assert first.returncode == 0, first.stderr
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    assert "3/3" in first.stderr and "wrote 3 frame(s) 256x144" in first.stderr
    again = run_cli("capture", "sky", "--frame", "1", "--size", "256x144",
                    "--out", str(tmp_path / "b"))
    assert again.returncode == 0, again.stderr
    a, b = read_png(tmp_path / "a/frame_00001.png"), read_png(tmp_path / "b/frame_00001.png")
    assert a.shape == (144, 256, 3)
    assert np.array_equal(a, b)


def test_capture_scene_path_from_another_directory(tmp_path: Path) -> None:
    scene = write_scene(tmp_path, "[render]\nsize = [32, 16]\n[sky]\n")
    result = run_cli("capture", str(scene), "--out", "frames", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert read_png(tmp_path / "frames/frame_00000.png").shape == (16, 32, 3)


BAD_SCENES = {
    "unknown key": ("[sky]\nsun_sise = 2.0\n", "sky.sun_sise", "sun_size"),
    "nan": ("[camera]\nfov = nan\n", "camera.fov", None),
    "missing asset": ("[sky]\ngradient = \"nope.png\"\n", "sky.gradient", None),
    "escaping path": ("[sky]\ngradient = \"../outside.png\"\n", "sky.gradient", None),
    "wrong type": ("[render]\nfps = \"fast\"\n", "render.fps", None),
    "out of range": ("[sky]\nsun_size = 90\n", "sky.sun_size", None),
}


@pytest.mark.gl41
@pytest.mark.parametrize("case", sorted(BAD_SCENES))
def test_bad_scene_exits_2_with_one_line_and_writes_nothing(
        case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text, key, hint = BAD_SCENES[case]
    folder = tmp_path / "scenes"
    folder.mkdir()
    (tmp_path / "outside.png").write_bytes(b"")  # exists, but outside the scene's folder
    scene = write_scene(folder, text)
    out = tmp_path / "out"
    code = main(["capture", str(scene), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1, err
    assert key in err
    if hint:
        assert hint in err
    assert not out.exists()


@pytest.mark.parametrize("args, needle", [
    (["capture", "no_such_scene"], "no_such_scene"),
    (["capture", "sky", "--size", "12by7"], "WIDTHxHEIGHT"),
    (["capture", "sky", "--size", "0x0"], "render.size"),
    (["capture", "sky", "--frames", "0"], "--frames"),
    (["capture", "sky", "--frame", "-1"], "--frame"),
    (["capture", "sky", "--frame", "1", "--frames", "2"], "not allowed"),
    (["capture", "sky", "--backend", "vulkan"], "--backend"),
    (["demo", "sky", "--screenshot", "x.png"], "--quit-after"),
    (["bogus"], "invalid choice"),
])
@pytest.mark.gl41
def test_bad_arguments_exit_2_one_line(args: list[str], needle: str, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code, err = main_exit([*args, "--out", str(out)] if args[0] == "capture" else args, capsys)
    assert code == 2
    assert err.count("\n") == 1, err
    assert needle in err
    assert not out.exists()


@pytest.mark.gl41
def test_out_must_be_a_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "file.txt"
    target.write_text("keep me")
    assert main(["capture", "sky", "--out", str(target)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert target.read_text() == "keep me"


@pytest.mark.gl41
def test_bad_backend_environment(monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("NOISEFX_BACKEND", "directx")
    assert main(["info"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "NOISEFX_BACKEND" in err


@pytest.mark.gl41
def test_no_display_for_the_window(monkeypatch: pytest.MonkeyPatch,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["demo"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no display: use `noisefx capture`" in err


@pytest.mark.gl41
def test_missing_egl_library(monkeypatch: pytest.MonkeyPatch,
                             capsys: pytest.CaptureFixture[str]) -> None:
    def no_egl(*args: object, **kwargs: object) -> None:
        raise Exception("libEGL.so.1: cannot open shared object file")

    monkeypatch.setattr(moderngl, "create_context", no_egl)
    assert main(["info", "--backend", "egl"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "egl unavailable" in err and "libegl" in err


@pytest.mark.gl41
def test_old_gl_is_refused(monkeypatch: pytest.MonkeyPatch,
                           capsys: pytest.CaptureFixture[str]) -> None:
    def gl33(*args: object, **kwargs: object) -> None:
        raise ValueError("Requested OpenGL version 400, got version 330")

    monkeypatch.setattr(moderngl, "create_context", gl33)
    assert main(["info", "--backend", "egl"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "OpenGL 4.0" in err


def test_bench_options_are_typed_dataclasses_the_cli_fills() -> None:
    """Every benchmark declares its options as a frozen dataclass (noisefx.study.options); the
    parser built from it gives back an instance with the defaults and the converted values."""
    table = benches()
    assert {"noise", "precision", "scenes", "particles"} <= set(table)
    for item in table.values():
        assert dataclasses.is_dataclass(item.options), item.name
    parser = argparse.ArgumentParser()
    add_arguments(parser, table["particles"].options)
    opts = options_from(table["particles"].options, vars(parser.parse_args(
        ["--count", "1000", "--no-fluid", "--set", "particles.seed_rate=2"])))
    assert (opts.count, opts.fluid, opts.scaling) == (1000, False, False)
    assert opts.sets == (Override(("particles", "seed_rate"), 2),)
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.count = 5
