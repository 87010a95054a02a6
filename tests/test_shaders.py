"""The GLSL loader: includes, include-once, cycles, defines, #line mapping, driver errors."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from noisefx.gl.shaders import ShaderCache, ShaderError, map_driver_log, preprocess


def reader(files: dict[str, str]):
    return lambda name: files[name]


FILES = {
    "main.frag": "#version 410 core\n// top\n#include \"lib/a.glsl\"\n#include \"lib/b.glsl\"\n"
                 "void main() { MAIN_MARK; }\n",
    "lib/a.glsl": "// a\n#include \"lib/common.glsl\"\nA_MARK;\n",
    "lib/b.glsl": "#include \"lib/common.glsl\"\nB_MARK_1;\nB_MARK_2;\n",
    "lib/common.glsl": "COMMON_MARK;\n",
}


def interpret_lines(source: str, files: tuple[str, ...]) -> dict[str, tuple[str, int]]:
    """Independent model of GLSL >= 3.30 ``#line L N``: the next line is line L of string N.

    Returns, for each marker token, the (file, line) a driver would report for it.
    """
    where: dict[str, tuple[str, int]] = {}
    string, line = 0, 1
    for text in source.split("\n"):
        directive = re.match(r"#line (\d+) (\d+)$", text)
        if directive:
            line, string = int(directive.group(1)), int(directive.group(2))
            continue
        for mark in re.findall(r"[A-Z_0-9]*MARK[A-Z_0-9]*", text):
            # decode the loader's line encoding through its own public mapping
            where[mark] = (files[string], line)
        line += 1
    return where


def test_includes_defines_and_include_once() -> None:
    pre = preprocess("main.frag", {"FOO": 3, "BAR": True}, read=reader(FILES))
    lines = pre.source.split("\n")
    assert lines[0] == "#version 410 core"
    assert lines[1:3] == ["#define BAR 1", "#define FOO 3"]  # right after #version, sorted
    assert pre.source.count("COMMON_MARK") == 1  # diamond include pasted once
    assert pre.files == ("main.frag", "lib/a.glsl", "lib/common.glsl", "lib/b.glsl")
    order = [m for m in re.findall(r"\w+_MARK\w*", pre.source)]
    assert order == ["COMMON_MARK", "A_MARK", "B_MARK_1", "B_MARK_2", "MAIN_MARK"]


def test_line_directives_map_back_to_original_lines() -> None:
    pre = preprocess("main.frag", {"X": 1}, read=reader(FILES))
    seen = interpret_lines(pre.source, pre.files)
    expected = {"COMMON_MARK": ("lib/common.glsl", 1), "A_MARK": ("lib/a.glsl", 3),
                "B_MARK_1": ("lib/b.glsl", 2), "B_MARK_2": ("lib/b.glsl", 3),
                "MAIN_MARK": ("main.frag", 5)}
    for mark, (file, line) in expected.items():
        reported_file, reported_line = seen[mark]
        # the reported line is encoded; origin() must decode it to the original position
        assert pre.origin(pre.files.index(reported_file), reported_line) == (file, line), mark


def test_driver_log_formats_are_mapped() -> None:
    pre = preprocess("main.frag", read=reader(FILES))
    seen = interpret_lines(pre.source, pre.files)
    _, encoded = seen["B_MARK_2"]
    mesa = f"0:{encoded}(7): error: `B_MARK_2' undeclared"
    nvidia = f"0({encoded}) : error C1008: undefined variable \"B_MARK_2\""
    for log in (mesa, nvidia):
        (file, line, message), = map_driver_log(log, pre)
        assert (file, line) == ("lib/b.glsl", 3)
        assert "B_MARK_2" in message


def test_nested_cycle_is_reported_with_chain() -> None:
    files = {"m.frag": "#version 410 core\n#include \"lib/x.glsl\"\n",
             "lib/x.glsl": "#include \"lib/y.glsl\"\n",
             "lib/y.glsl": "\n#include \"lib/x.glsl\"\n"}
    with pytest.raises(ShaderError) as err:
        preprocess("m.frag", read=reader(files))
    assert "include cycle: m.frag -> lib/x.glsl -> lib/y.glsl -> lib/x.glsl" in str(err.value)
    assert err.value.file == "lib/y.glsl" and err.value.line == 2


def test_self_include_is_a_cycle() -> None:
    files = {"m.frag": "#version 410 core\n#include \"lib/x.glsl\"\n",
             "lib/x.glsl": "#include \"lib/x.glsl\"\n"}
    with pytest.raises(ShaderError, match="include cycle"):
        preprocess("m.frag", read=reader(files))


@pytest.mark.parametrize("target", ["../secret.glsl", "/etc/passwd", "lib/../../x.glsl", ""])
def test_include_outside_root_rejected(target: str) -> None:
    files = {"m.frag": f"#version 410 core\n#include \"{target}\"\n"}
    with pytest.raises(ShaderError) as err:
        preprocess("m.frag", read=reader(files))
    assert err.value.file == "m.frag" and err.value.line == 2


def test_missing_include_names_the_includer() -> None:
    files = {"m.frag": "#version 410 core\n\n#include \"lib/nope.glsl\"\n"}
    with pytest.raises(ShaderError) as err:
        preprocess("m.frag", read=reader(files))
    assert "lib/nope.glsl" in str(err.value) and err.value.file == "m.frag"


def test_version_rules() -> None:
    with pytest.raises(ShaderError, match="no #version"):
        preprocess("m.frag", read=reader({"m.frag": "void main() {}\n"}))
    files = {"m.frag": "#version 410 core\n#include \"lib/v.glsl\"\n",
             "lib/v.glsl": "#version 330\n"}
    with pytest.raises(ShaderError, match="#version in an included file"):
        preprocess("m.frag", read=reader(files))
    # comments before #version are fine
    ok = preprocess("m.frag", {"Q": 1}, read=reader({"m.frag": "// c\n/* b\n */\n#version 410\n"}))
    assert ok.source.split("\n")[3:5] == ["#version 410", "#define Q 1"]


def test_bad_define_name() -> None:
    with pytest.raises(ShaderError, match="invalid define"):
        preprocess("m.frag", {"1X": 1}, read=reader({"m.frag": "#version 410\n"}))


# -- with the GPU --------------------------------------------------------------------------

VERT = "#version 410 core\nvoid main() { gl_Position = vec4(0.0); }\n"


def write_tree(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)


def test_driver_error_in_include_maps_to_file_and_line(ctx, tmp_path: Path) -> None:
    write_tree(tmp_path, {
        "v.vert": VERT,
        "f.frag": "#version 410 core\n#include \"lib/ok.glsl\"\n#include \"lib/bad.glsl\"\n"
                  "out vec4 c;\nvoid main() { c = vec4(ok() + bad()); }\n",
        "lib/ok.glsl": "float ok() {\n    return 1.0;\n}\n",
        "lib/bad.glsl": "// line 1\nfloat bad() {\n    return 2.0 * not_declared_here;\n}\n",
    })
    with pytest.raises(ShaderError) as err:
        ShaderCache(ctx, tmp_path).program(vertex="v.vert", fragment="f.frag")
    assert (err.value.file, err.value.line) == ("lib/bad.glsl", 3)
    assert "not_declared_here" in str(err.value)
    assert "return 2.0 * not_declared_here;" in str(err.value)  # the offending source line


def test_driver_error_in_top_file_after_defines(ctx, tmp_path: Path) -> None:
    write_tree(tmp_path, {
        "v.vert": VERT,
        "f.frag": "#version 410 core\nout vec4 c;\n\nvoid main() {\n    c = vec4(oops);\n}\n",
    })
    with pytest.raises(ShaderError) as err:
        ShaderCache(ctx, tmp_path).program(vertex="v.vert", fragment="f.frag",
                                           defines={"A": 1, "B": 2})
    assert (err.value.file, err.value.line) == ("f.frag", 5)


def test_programs_are_cached_by_files_and_defines(ctx, tmp_path: Path) -> None:
    write_tree(tmp_path, {"v.vert": VERT,
                          "f.frag": "#version 410 core\nout vec4 c;\n"
                                    "void main() { c = vec4(float(K)); }\n"})
    built = []
    cache = ShaderCache(ctx, tmp_path, on_build=lambda *a: built.append(a))
    a = cache.program(vertex="v.vert", fragment="f.frag", defines={"K": 1})
    b = cache.program(vertex="v.vert", fragment="f.frag", defines={"K": 1})
    c = cache.program(vertex="v.vert", fragment="f.frag", defines={"K": 2})
    assert a is b and a is not c
    assert len(built) == 2
    for prog in (a, c):
        prog.release()
