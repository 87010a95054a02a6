"""The documentation stays true: generated parts current, links resolving, the README short,
the two commands first, a page per effect, and the benchmarks generator working."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

from tools import update_docs
from tools.update_docs import ROOT, slug

README = ROOT / "README.md"
PAGES = sorted([README, *(ROOT / "docs").rglob("*.md")])
FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.S | re.M)
LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HEADING = re.compile(r"^#{1,6}[ \t]+(.+?)[ \t#]*$", re.M)


def prose(text: str) -> str:
    """``text`` without fenced code blocks and inline code (links there are not links)."""
    return re.sub(r"`[^`\n]*`", "", FENCE.sub("", text))


def links(text: str) -> Iterator[str]:
    """The targets of the Markdown links and images in ``text``."""
    for match in LINK.finditer(prose(text)):
        yield match.group(1)


def anchors(text: str) -> set[str]:
    """GitHub's heading anchors of a Markdown text (repeated headings get -1, -2, ...)."""
    seen: dict[str, int] = {}
    found = set()
    for match in HEADING.finditer(FENCE.sub("", text)):
        base = slug(match.group(1))
        count = seen.get(base, 0)
        seen[base] = count + 1
        found.add(base if count == 0 else f"{base}-{count}")
    return found


def broken_links(page: Path) -> list[str]:
    """The relative links of ``page`` that name no file, or no heading of a Markdown file."""
    bad = []
    for target in links(page.read_text()):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):   # http:, https:, mailto:
            continue
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.exists():
            bad.append(f"{target} (no such file)")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file.read_text()):
            bad.append(f"{target} (no heading #{anchor})")
    return bad


# --- (a) generated pages and blocks are current -----------------------------------------------

GENERATED = sorted([*update_docs.pages(), *update_docs.blocks()])


@pytest.mark.parametrize("path", GENERATED, ids=lambda p: str(p.relative_to(ROOT)))
def test_generated_docs_are_current(path: Path) -> None:
    wanted = update_docs.expected([path])[path]
    assert path.is_file() and path.read_text() == wanted, "run tools/update_docs.py"


@pytest.mark.parametrize("path", sorted(update_docs.pages()), ids=lambda p: p.name)
def test_generated_pages_say_so_on_their_first_line(path: Path) -> None:
    first = path.read_text().split("\n", 1)[0]
    assert first.startswith("<!-- Generated ") and "tools/update_docs.py" in first


def test_a_stale_block_is_seen_and_replaced() -> None:
    start, end = update_docs.markers("demo")
    text = f"before\n{start}\nold table\n{end}\nafter\n"
    new = update_docs.replace_blocks(text, {"demo": lambda: "| new |"})
    assert new == f"before\n{start}\n| new |\n{end}\nafter\n"
    assert update_docs.block_text(new, "demo") == "| new |"
    with pytest.raises(ValueError, match="no <!-- generated other"):
        update_docs.replace_blocks(text, {"other": lambda: "x"})


def test_check_mode_lists_stale_files(tmp_path: Path) -> None:
    ok, old = tmp_path / "ok.md", tmp_path / "old.md"
    ok.write_text("same\n")
    old.write_text("before\n")
    assert update_docs.stale({ok: "same\n", old: "after\n", tmp_path / "gone.md": "x"}) == [
        old, tmp_path / "gone.md"]


# --- (b) links resolve ------------------------------------------------------------------------

@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_and_images_resolve(page: Path) -> None:
    assert broken_links(page) == []


def test_the_link_check_finds_broken_links_and_anchors(tmp_path: Path) -> None:
    (tmp_path / "other.md").write_text("# Other page\n\n## The `[render]` section\n")
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n[ok](other.md#the-render-section) [self](#title) "
                    "![img](missing.png) [bad](other.md#nowhere) [web](https://example.com)\n"
                    "`[code](not-a-link.md)`\n\n```\n[fenced](also-not.md)\n```\n")
    assert broken_links(page) == ["missing.png (no such file)", "other.md#nowhere (no heading "
                                  "#nowhere)"]


def test_slugs_follow_github() -> None:
    assert slug("`[[camera.path]]`") == "camerapath"
    assert slug("`noise` sub-table of a pass") == "noise-sub-table-of-a-pass"
    assert slug("noisefx bench noise") == "noisefx-bench-noise"
    assert slug("Error against run time") == "error-against-run-time"
    assert anchors("# A\n## A\n") == {"a", "a-1"}


# --- (c), (d) the README ----------------------------------------------------------------------

def test_readme_is_a_short_front_door() -> None:
    lines = README.read_text().splitlines()
    assert len(lines) <= 200, f"README.md has {len(lines)} lines (at most 200: move detail out)"


def test_two_commands_come_first() -> None:
    text = README.read_text()
    assert "```sh" in text
    first_block = text.split("```sh", 1)[1].split("```", 1)[0]
    assert "tools/run" in first_block and "tools/test" in first_block
    assert "```" not in text.split("```sh", 1)[0], "another code block comes before the commands"


# --- (e) a page per effect --------------------------------------------------------------------

def effect_names() -> list[str]:
    from noisefx.scene.registry import BUILTIN

    return [spec.name for spec in BUILTIN]


@pytest.mark.parametrize("name", effect_names())
def test_every_effect_has_a_docs_page_the_readme_links(name: str) -> None:
    assert (ROOT / "docs" / "effects" / f"{name}.md").is_file(), f"docs/effects/{name}.md"
    assert f"docs/effects/{name}.md" in set(links(README.read_text())), name


# --- (f) docs/benchmarks.md from saved results ------------------------------------------------

def fake_bench(folder: Path, name: str, **changes: object) -> Path:
    data = {"bench": "scenes", "command": "noisefx bench scenes fire_campfire --frames 10 --json",
            "date": "2026-12-16T10:30:00", "renderer": "llvmpipe (LLVM 15.0.6, 256 bits)",
            "backend": "egl", "gl_version": "4.5", "cpu_count": 2,
            "table": "| scene | frame ms |\n|---|---|\n| fire_campfire | 12.5 |",
            "rows": [{"scene": "fire_campfire", "frame_ms": 12.5}]}
    data.update(changes)
    path = folder / name
    path.write_text(json.dumps(data))
    return path


def test_benchmarks_page_shows_each_saved_result(tmp_path: Path) -> None:
    fake_bench(tmp_path, "b_scenes.json")
    fake_bench(tmp_path, "a_noise.json", bench="noise", command="noisefx bench noise --json",
               table="| function | M/s |\n|---|---|\n| simplex3 | 99.0 |")
    page = update_docs.benchmarks_markdown(tmp_path)
    assert page.startswith("<!-- Generated ")
    assert page.index("## noise: `a_noise.json`") < page.index("## scenes: `b_scenes.json`")
    assert "```sh\nnoisefx bench scenes fire_campfire --frames 10 --json\n```" in page
    assert "| fire_campfire | 12.5 |" in page and "| simplex3 | 99.0 |" in page
    assert "llvmpipe (LLVM 15.0.6, 256 bits)" in page and "2 CPUs" in page
    assert "2026-12-16T10:30:00" in page


def test_benchmarks_page_without_results_says_so(tmp_path: Path) -> None:
    assert "No benchmark results are saved yet" in update_docs.benchmarks_markdown(tmp_path)
    assert "No benchmark results" in update_docs.benchmarks_markdown(tmp_path / "absent")
    fake_bench(tmp_path, "one.json")
    assert "No benchmark results" not in update_docs.benchmarks_markdown(tmp_path)


def test_a_saved_result_without_the_schema_keys_is_refused(tmp_path: Path) -> None:
    path = fake_bench(tmp_path, "old.json")
    data = json.loads(path.read_text())
    del data["renderer"], data["table"]
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"old\.json: missing keys renderer, table"):
        update_docs.benchmarks_markdown(tmp_path)
    path.write_text("[1, 2]")
    with pytest.raises(ValueError, match="expected one JSON object"):
        update_docs.benchmarks_markdown(tmp_path)
