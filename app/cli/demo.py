"""``noisefx demo [SCENE]``: the interactive window."""

from __future__ import annotations

import argparse
import sys
from functools import partial
from pathlib import Path
from typing import Any

from noisefx.analysis.studies import tunings
from noisefx.analysis.tune.governor import Governor
from noisefx.analysis.tune.tables import cache_key, cached_tables, measure_tables
from noisefx.cli.common import (
    UsageError,
    add_scene_options,
    check_output_file,
    check_output_folder,
    frame_index,
    load,
    non_negative,
    number,
    positive,
)
from noisefx.cli.tune import DEFAULT_FRAME, DEFAULT_REPEATS, default_cache
from noisefx.demo import DemoOptions, run_demo
from noisefx.demo.script import Event, load_script
from noisefx.demo.timeline import MAX_STEPS
from noisefx.scene.config import SceneConfig
from noisefx.scene.loader import DEFAULT_SCENE
from noisefx.scene.overrides import with_overrides
from noisefx.study.options import OldSpelling


def add_parser(sub: argparse._SubParsersAction) -> None:
    demo = sub.add_parser("demo", help="interactive window",
                          description="Open SCENE in a window: drag to orbit, scroll to zoom, "
                          "WASD (QE up/down) to fly, Space play/pause, Left/Right step, F12 "
                          "screenshot, Ctrl+S save the scene, Tab shows/hides the artist panel "
                          "(with the demo extra), Esc quits. The scene file, its shaders and "
                          "assets are reloaded when they change.")
    demo.add_argument("scene", metavar="SCENE", nargs="?", default=DEFAULT_SCENE,
                      help=f"a scene .toml or a bundled name (default {DEFAULT_SCENE})")
    add_scene_options(demo, "window size")
    demo.add_argument("--frame", type=frame_index, metavar="I",
                      help="freeze scene time at frame I")
    demo.add_argument("--quit-after", type=positive, metavar="N",
                      help="quit after drawing N frames (scripted runs)")
    demo.add_argument("--frames", dest="quit_after", type=positive, action=OldSpelling,
                      new="--quit-after", default=argparse.SUPPRESS)
    demo.add_argument("--max-steps", type=non_negative, default=MAX_STEPS, metavar="N",
                      help=f"playing, move at most N frames (simulation steps) per drawn frame "
                      f"(default {MAX_STEPS}; 0: no cap): a scene slower than real time runs "
                      "slower (the panel says how much) instead of paying for more steps in "
                      "every frame")
    demo.add_argument("--screenshot", type=Path, metavar="PNG",
                      help="with --quit-after: write the window's last frame here (the scene, "
                      "without the panel)")
    demo.add_argument("--screenshot-dir", type=Path, default=Path("."), metavar="DIR",
                      help="where F12 writes screenshots of the scene (default: .)")
    demo.add_argument("--no-panel", action="store_true",
                      help="no artist panel (it needs the demo extra: pip install "
                      "'noisefx[demo]')")
    demo.add_argument("--script", type=Path, metavar="FILE.toml",
                      help="run timed events (set, keys, drags, seek, pause, screenshot, save, "
                      "quit; docs/demo.md#scripts); the clock then advances one frame per drawn "
                      "frame and the window closes after the last event")
    demo.add_argument("--save", type=Path, metavar="FILE.toml",
                      help="where Ctrl+S and 'save scene' write (default: the scene's own file, "
                      "or SCENE.toml here for a bundled scene)")
    demo.add_argument("--no-reload", action="store_true",
                      help="do not watch the scene file, its shaders and assets for changes")
    demo.add_argument("--budget-ms", type=number, metavar="B",
                      help="keep the frame time near B ms: the knobs `noisefx tune` chooses "
                      "(its cached tables, measured first if missing) are applied at start and "
                      "re-tuned when the frame time stays over B, or under 3/4 of it, for a "
                      "second (docs/tune.md); the panel gets a slider for B")


def run(args: argparse.Namespace) -> int:
    window, args.size = args.size, None      # --size is the window's, not the scene's
    config = load(args)
    if args.screenshot and not args.quit_after:
        raise UsageError("--screenshot needs --quit-after N (it writes the last frame)")
    check_outputs(args)
    script = load_script(args.script, config.render.fps) if args.script else None
    check_script_outputs(script or [])
    make_governor = None
    if args.budget_ms is not None:
        if not args.budget_ms > 0:
            raise UsageError(f"--budget-ms must be > 0, got {args.budget_ms:g}")
        measured = with_overrides(config, size=window)      # timed at the window's size
        make_governor = partial(budget_governor, args, measured)
    options = DemoOptions(quit_after=args.quit_after, fixed_frame=args.frame,
                          screenshot=args.screenshot, screenshot_dir=args.screenshot_dir,
                          panel=not args.no_panel, script=script, save_path=args.save,
                          reload=None if args.no_reload else (lambda: load(args)),
                          make_governor=make_governor, window_size=window,
                          max_steps=args.max_steps)
    run_demo(config, options, say=lambda text: print(text, file=sys.stderr))
    return 0


def check_outputs(args: argparse.Namespace) -> None:
    """Every file the window may write can be written (before it opens)."""
    if args.save is not None:
        check_output_file(args.save, "--save", ".toml")
    if args.screenshot is not None:
        check_output_file(args.screenshot, "--screenshot", ".png")
    check_output_folder(args.screenshot_dir, "--screenshot-dir")


def check_script_outputs(events: list[Event]) -> None:
    """Every screenshot and save of a script can be written (before the window opens)."""
    for event in events:
        if event.action in ("screenshot", "save"):
            suffix = ".png" if event.action == "screenshot" else ".toml"
            check_output_file(event.value, f"script event {event.index}: {event.action}",
                              suffix)


def budget_governor(args: argparse.Namespace, config: SceneConfig, ctx: Any,
                    renderer: str) -> Governor:
    """A governor for ``--budget-ms`` from the tables of ``config`` on ``ctx`` (the window's):
    cached, else measured now with progress (the same cache as ``noisefx tune``)."""
    known = tunings()
    key = cache_key(config, renderer, DEFAULT_FRAME, DEFAULT_REPEATS, known)
    tables, _ = cached_tables(default_cache(), key, lambda: measure_tables(
        ctx, renderer, Path(args.scene).stem, config, known, DEFAULT_FRAME, DEFAULT_REPEATS,
        lambda text: print(text, file=sys.stderr)))
    governor = Governor(tables, args.budget_ms)
    if governor.choice is None:
        print(f"noisefx demo: the budget {args.budget_ms:g} ms is below the cheapest choice "
              "on this renderer; starting from the cheapest", file=sys.stderr)
        governor.choice = governor.cheapest()
    return governor
