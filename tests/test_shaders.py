"""The GLSL loader: includes, include-once, cycles, defines, conditionals around includes, line
continuation, #line mapping, driver errors."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from noisefx.gl.shaders import ShaderCache, ShaderError, map_driver_log, preprocess, recording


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


# -- conditionals around includes (plain strings) -------------------------------------------

LIBS = {f"lib/{k}.glsl": f"{k.upper()}_MARK;\n" for k in "abcd"}


def expand(entry: str, defines: dict | None = None, files: dict | None = None):
    """Preprocess ``entry`` (the text after ``#version``, as m.frag) with LIBS and ``files``."""
    tree = {**LIBS, "m.frag": "#version 410 core\n" + entry, **(files or {})}
    return preprocess("m.frag", defines, read=reader(tree))


def marks(source: str) -> list[str]:
    return re.findall(r"\b([A-Z]+)_MARK\b", source)


@pytest.mark.parametrize("defines, expected", [({"A": 1}, ["A"]), ({}, ["B"]),
                                               ({"A": 0}, ["A"])])
def test_ifdef_includes_only_the_taken_branch(defines, expected) -> None:
    pre = expand('#ifdef A\n#include "lib/a.glsl"\n#else\n#include "lib/b.glsl"\n#endif\n',
                 defines)
    assert marks(pre.source) == expected
    assert pre.files == ("m.frag", f"lib/{expected[0].lower()}.glsl")
    untaken = "b" if expected == ["A"] else "a"
    assert f"// not included (untaken branch): lib/{untaken}.glsl" in pre.source
    assert "#include" not in pre.source         # moderngl would resolve it, even in a comment


@pytest.mark.parametrize("n, expected", [(1, "A"), (2, "B"), (3, "C"), (4, "D")])
def test_elif_chain_takes_exactly_one_branch(n, expected) -> None:
    """Only includes are decided by the loader: the lines of every branch stay in the source
    for the driver, whose preprocessor takes the same branch."""
    pre = expand('#if N == 1\n#include "lib/a.glsl"\n#elif N == 2\n#include "lib/b.glsl"\n'
                 '#elif N == 3\n#include "lib/c.glsl"\n#else\n#include "lib/d.glsl"\n#endif\n'
                 "TEXT_MARK;\n", {"N": n})
    assert marks(pre.source) == [expected, "TEXT"]


def test_nested_conditionals() -> None:
    text = ('#if X > 1\n#ifndef Y\n#include "lib/a.glsl"\n#else\n#include "lib/b.glsl"\n'
            '#endif\n#else\n#if 1\n#include "lib/c.glsl"\n#endif\n#endif\n')
    assert marks(expand(text, {"X": 2}).source) == ["A"]
    assert marks(expand(text, {"X": 2, "Y": 1}).source) == ["B"]
    assert marks(expand(text, {"X": 1, "Y": 1}).source) == ["C"]


def test_a_dead_branch_is_not_evaluated() -> None:
    """As in C: inside an untaken group nested #if / #elif expressions are not evaluated (a
    malformed one is no error there), but their structure still counts."""
    text = ('#if 0\n#if 1 +\n#include "lib/a.glsl"\n#elif )\n#endif\n#elif UNDEFINED_HERE\n'
            '#else\n#include "lib/b.glsl"\n#endif\n')
    with pytest.raises(ShaderError, match="cannot evaluate"):
        expand(text)                    # the #elif after #if 0 is evaluated: unknown name
    text = text.replace("#elif UNDEFINED_HERE\n", "")
    assert marks(expand(text).source) == ["B"]


def test_defines_seen_so_far_decide_including_those_of_included_files() -> None:
    text = ('#include "lib/config.glsl"\n#if MODE == 2 && defined(EXTRA)\n#include "lib/a.glsl"\n'
            '#endif\n#undef EXTRA\n#ifdef EXTRA\n#include "lib/b.glsl"\n#endif\n'
            '#if 0\n#define LATE 1\n#endif\n#ifdef LATE\n#include "lib/c.glsl"\n#endif\n')
    config = "#ifndef MODE\n#define MODE TWO\n#endif\n#define TWO 2\n#define EXTRA\n"
    files = {"lib/config.glsl": config}
    assert marks(expand(text, files=files).source) == ["A"]
    assert marks(expand(text, {"MODE": 3}, files=files).source) == []


def test_include_once_across_branches() -> None:
    """An include in an untaken branch does not count: the file is pasted where a taken branch
    includes it, once, however many taken branches include it again."""
    text = ('#ifdef NOPE\n#include "lib/a.glsl"\n#endif\n#ifndef NOPE\n#include "lib/a.glsl"\n'
            '#endif\n#if 1\n#include "lib/a.glsl"\n#else\n#include "lib/a.glsl"\n#endif\n'
            '#include "lib/a.glsl"\n')
    pre = expand(text)
    assert marks(pre.source) == ["A"] and pre.files == ("m.frag", "lib/a.glsl")
    lines = pre.source.split("\n")
    assert lines.index("A_MARK;") > lines.index("#ifndef NOPE")


def test_untaken_includes_keep_the_line_numbers() -> None:
    pre = expand('#ifdef NOPE\n#include "lib/a.glsl"\n#endif\nAFTER_MARK;\n'
                 '#ifndef NOPE\n#include "lib/b.glsl"\n#endif\nLAST_MARK;\n')
    seen = interpret_lines(pre.source, pre.files)
    for mark, line in (("AFTER_MARK", 5), ("LAST_MARK", 9)):
        file, encoded = seen[mark]
        assert pre.origin(pre.files.index(file), encoded) == ("m.frag", line)


@pytest.mark.parametrize("expr, value", [
    ("1 + 2 * 3 == 7", 1), ("(1 + 2) * 3 == 9", 1), ("0x10 == 16 && 010 == 8", 1),
    ("-7 / 2 == -3 && -7 % 2 == -1", 1), ("1 << 4 == 16 && 256 >> 4 == 16", 1),
    ("!0 && ~0 == -1", 1), ("2 > 1 ? 5 : 6", 1), ("1 ? 0 : 1", 0), ("3 & 5 == 1", 0),
    ("(3 & 5) == 1 && (3 | 4) == 7 && (3 ^ 1) == 2", 1), ("16u == 16", 1),
    ("defined A && !defined(B)", 1), ("defined(B) && B > 0", 0), ("defined(B) || A", 1),
    ("K >= 16 && K <= 16", 1), ("KK == 16", 1),
])
def test_if_expressions_evaluate_as_in_c(expr, value) -> None:
    """C's integer preprocessor arithmetic (division toward zero, && and || short-circuit,
    so ``defined(B) && B > 0`` needs no B); object-like macros expand recursively."""
    pre = expand(f'#define KK K\n#if {expr}\n#include "lib/a.glsl"\n#endif\n', {"A": 1, "K": 16})
    assert marks(pre.source) == (["A"] if value else [])


@pytest.mark.parametrize("text, line, message", [
    ("#endif\n", 2, "#endif without #if"),
    ("#else\n", 2, "#else without #if"),
    ("#elif 1\n", 2, "#elif without #if"),
    ("\n#if 1\n#include \"lib/a.glsl\"\n", 3, "without #endif"),
    ("#if 1\n#else\n#else\n#endif\n", 4, "#else after #else"),
    ("#if 0\n#else\n#elif 1\n#endif\n", 4, "#elif after #else"),
    ("#ifdef\n#endif\n", 2, "needs one name"),
    ("#ifdef A B\n#endif\n", 2, "needs one name"),
    ("#if\n#endif\n", 2, "without an expression"),
    ("#if 1\n#endif 1\n", 3, "takes no expression"),
    ("#define\n", 2, "malformed #define"),
])
def test_malformed_conditionals_name_file_and_line(text, line, message) -> None:
    with pytest.raises(ShaderError) as err:
        expand(text)
    assert (err.value.file, err.value.line) == ("m.frag", line)
    assert message in str(err.value)


def test_a_group_must_close_in_the_file_that_opens_it() -> None:
    with pytest.raises(ShaderError) as err:
        expand('#include "lib/open.glsl"\n#endif\n', files={"lib/open.glsl": "\n#ifdef X\n"})
    assert (err.value.file, err.value.line) == ("lib/open.glsl", 2)
    assert "without #endif" in str(err.value)


@pytest.mark.parametrize("expr, message", [
    ("1 +", "ends early"), ("(2", "( without )"), ("1 / 0", "division by zero"),
    ("1.5 > 1", "unexpected"), ("2 ? 1", "? without :"), ("08", "octal"),
    ("1 2", "unexpected 2"), ("defined(A", "needs its )"), ("EMPTY", "nothing to evaluate"),
])
def test_malformed_expressions_name_file_and_line(expr, message) -> None:
    """A malformed #if / #elif is an error where it is evaluated, include or not."""
    for text in (f"\n#if {expr}\n#endif\n", f"\n#if 0\n#elif {expr}\n#endif\n"):
        with pytest.raises(ShaderError) as err:
            expand(text, {"EMPTY": ""})
        line = text.split("\n").index(text.split("\n")[-3]) + 2
        assert (err.value.file, err.value.line) == ("m.frag", line), text
        assert "cannot evaluate" in str(err.value) and message in str(err.value), str(err.value)


@pytest.mark.parametrize("condition, reason", [
    ("#if UNDEFINED_NAME", "UNDEFINED_NAME is not defined"),
    ("#if UNDEFINED_NAME == 0", "UNDEFINED_NAME is not defined"),
    ("#ifdef GL_ARB_gpu_shader5", "driver may define"),
    ("#if __LINE__ > 1", "driver may define"),
    ("#if F(1)", "function-like macro"),
    ("#if SELF", "refers to itself"),
])
def test_an_include_under_a_condition_the_loader_cannot_evaluate_is_an_error(
        condition, reason) -> None:
    """The include's file:line in the error, and the condition's with the reason."""
    text = f'#define F(x) x\n#define SELF SELF\n\n{condition}\n#include "lib/a.glsl"\n#endif\n'
    with pytest.raises(ShaderError) as err:
        expand(text)
    assert (err.value.file, err.value.line) == ("m.frag", 6)
    assert "cannot evaluate" in str(err.value) and "m.frag:5" in str(err.value)
    assert reason in str(err.value), str(err.value)


def test_unknown_conditions_without_includes_pass_through_to_the_driver() -> None:
    """A condition no include depends on may use names only the driver knows; a #define under
    it makes that name unknown too (an include depending on it is then an error)."""
    text = ("#ifdef GL_ARB_gpu_shader5\n#define FAST 1\n#endif\n#if UNDEFINED_NAME\nX_MARK;\n"
            "#endif\n")
    pre = expand(text)
    assert pre.source.split("\n")[2:8] == text.split("\n")[:6]
    assert marks(pre.source) == ["X"]
    with pytest.raises(ShaderError, match="FAST is"):
        expand(text + '#ifdef FAST\n#include "lib/a.glsl"\n#endif\n')
    # ... unless a known branch decides it anyway
    assert marks(expand(text + '#if 0 && FAST\n#include "lib/a.glsl"\n#endif\n').source) == ["X"]


def test_version_is_known() -> None:
    pre = expand('#if __VERSION__ >= 410\n#include "lib/a.glsl"\n#endif\n')
    assert marks(pre.source) == ["A"]


def test_error_directive_in_a_taken_branch_names_file_and_line() -> None:
    text = '\n#ifndef NEEDED\n#error "NEEDED comes from Python"\n#endif\n'
    with pytest.raises(ShaderError) as err:
        expand(text)
    assert (err.value.file, err.value.line) == ("m.frag", 4)
    assert "NEEDED comes from Python" in str(err.value)
    assert "#error" in expand(text, {"NEEDED": 1}).source       # untaken: left to the driver


def test_directives_inside_block_comments_are_text() -> None:
    pre = expand('/* an example:\n#include "lib/a.glsl"\n#endif */\n#include "lib/b.glsl"\n')
    assert marks(pre.source) == ["B"]


def test_line_continuations_are_joined_and_keep_line_numbers() -> None:
    """GLSL 4.10 has no line continuation: the loader joins ``\\`` lines into one and pads
    blank lines, so the lines after keep their numbers."""
    pre = expand("#define SUM(a, b) \\\n    ((a) + \\\n     (b))\nAFTER_MARK;\n"
                 '#if SUM(1, 2) == 3\n#endif\n')
    lines = pre.source.split("\n")
    assert "#define SUM(a, b)     ((a) +      (b))" in lines
    seen = interpret_lines(pre.source, pre.files)
    file, encoded = seen["AFTER_MARK"]
    assert pre.origin(pre.files.index(file), encoded) == ("m.frag", 5)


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


def test_recording_gets_every_program_as_its_stages_before_the_driver(ctx,
                                                                     tmp_path: Path) -> None:
    """Each program once per compile (a cached one is not compiled again), its stages in
    pipeline order with the entry file and the preprocessed source; one the driver rejects
    is noted too; nested recordings each see all; none open, nothing is kept."""
    write_tree(tmp_path, {"v.vert": VERT,
                          "f.frag": "#version 410 core\nout vec4 c;\n"
                                    "void main() { c = vec4(float(K)); }\n",
                          "bad.frag": "#version 410 core\nout vec4 c;\n"
                                      "void main() { c = nope; }\n"})
    cache = ShaderCache(ctx, tmp_path)
    with recording() as outer:
        a = cache.program(vertex="v.vert", fragment="f.frag", defines={"K": 1})
        with recording() as inner:
            assert cache.program(vertex="v.vert", fragment="f.frag", defines={"K": 1}) is a
            with pytest.raises(ShaderError):
                cache.program(vertex="v.vert", fragment="bad.frag")
    b = cache.program(vertex="v.vert", fragment="f.frag", defines={"K": 2})
    assert [[(s.kind, s.entry) for s in prog] for prog in outer] == [
        [("vertex_shader", "v.vert"), ("fragment_shader", "f.frag")],
        [("vertex_shader", "v.vert"), ("fragment_shader", "bad.frag")]]
    assert inner == outer[1:]
    assert "#define K 1" in outer[0][1].source and "#line" in outer[0][1].source
    assert outer[0][1].source == preprocess("f.frag", {"K": 1}, root=tmp_path).source
    for prog in (a, b):
        prog.release()
