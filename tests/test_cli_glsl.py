"""``noisefx glsl``: the export on stdout or in a file, ``--list``, bad input (exit 2, one line,
nothing written). In-process (``main``); the GLSL itself is tested in test_noise_export."""

from __future__ import annotations

from pathlib import Path

import pytest

from noisefx.cli.main import main
from noisefx.noise import functions, glsl


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        code = main(args)
    except SystemExit as exc:            # argparse's own errors
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def test_help(capsys):
    code, out, _ = _run(["glsl", "--help"], capsys)
    assert code == 0 and "usage: noisefx glsl" in out and "--set PARAM=VALUE" in out


def test_stdout_is_the_export(capsys):
    code, out, err = _run(["glsl", "fbm3", "--hash", "2", "--seed", "7", "--set", "octaves=3.5",
                           "--set", "weights=1,0.5,0.25", "--set", "lacunarity=1.9"], capsys)
    assert code == 0, err
    assert out == glsl("fbm3", hash=2, seed=7, octaves=3.5, weights=[1.0, 0.5, 0.25],
                       lacunarity=1.9)


def test_time_and_period_values(capsys):
    code, out, _ = _run(["glsl", "flow3", "--set", "time=u_time"], capsys)
    assert code == 0 and "#define NOISE_TIME (u_time)" in out
    code, out, _ = _run(["glsl", "perlin3_periodic", "--set", "period=4,5,6"], capsys)
    assert code == 0 and "#define NOISE_PERIOD ivec3(4, 5, 6)" in out


def test_out_writes_the_file(tmp_path: Path, capsys):
    target = tmp_path / "sub" / "simplex3.glsl"
    code, out, err = _run(["glsl", "simplex3", "--out", str(target)], capsys)
    assert code == 0, err
    assert out == "" and f"wrote {target}" in err
    assert target.read_text() == glsl("simplex3")
    assert [p.name for p in target.parent.iterdir()] == ["simplex3.glsl"]   # no temporary left


def test_list_names_every_function(capsys):
    code, out, _ = _run(["glsl", "--list"], capsys)
    assert code == 0
    rows = out.splitlines()
    assert [r.split()[0] for r in rows] == [f.name for f in functions()]
    assert rows[0].split()[1:4] == ["vec3", "->", "vec3"]                    # curl3


@pytest.mark.parametrize("args, needle", [
    (["glsl", "simplex5"], "unknown noise function 'simplex5'; known: curl3"),
    (["glsl"], "give a function NAME"),
    (["glsl", "simplex3", "--hash", "4"], "use (1, 2, 3)"),
    (["glsl", "simplex3", "--set", "octaves=3"], "accepts hash, seed"),
    (["glsl", "fbm3", "--set", "octaves=many"], "expected a number"),
    (["glsl", "fbm3", "--set", "weights=1,x"], "comma-separated numbers"),
    (["glsl", "fbm3", "--set", "octaves"], "PARAM=VALUE"),
    (["glsl", "fbm3", "--set", "seed=3"], "use --seed"),
    (["glsl", "flow3", "--set", "time=u_t; discard"], "GLSL float expression"),
    (["glsl", "simplex3", "--origin", "1"], "unrecognized arguments"),
    (["glsl", "simplex3", "--list"], "--list takes no NAME"),
])
@pytest.mark.gl41
def test_bad_input_exits_2_with_one_line_and_writes_nothing(args, needle, tmp_path: Path,
                                                            capsys):
    target = tmp_path / "x.glsl"
    code, out, err = _run([*args, "--out", str(target)], capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and needle in err, err
    assert out == "" and not target.exists()


def test_out_may_not_be_a_folder(tmp_path: Path, capsys):
    code, _, err = _run(["glsl", "simplex3", "--out", str(tmp_path)], capsys)
    assert code == 2 and "is a folder" in err
