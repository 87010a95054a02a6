"""tools/demo_fps.py [SCENE ...] [--timed N] [--size WxH] [--demo-arg A ...]: the interactive
window's frame rate (``--demo-arg=--budget-ms --demo-arg=100``: each A goes to the demo).

Each scene is opened twice with ``noisefx demo SCENE --no-panel --no-reload --quit-after F``
(under ``xvfb-run -a`` when there is no display), once with ``--warm`` frames and once with
``--warm + N``; the demo prints its frame count and wall time on exit, so the steady rate is
N / (the second's time - the first's) - start-up (context, compiles, the first replay) cancels out.
The window runs on the wall clock (at most ``--max-steps``, 2, simulation steps per shown
frame), as a user sees it. Prints a JSON object in the saved-benchmark format
(``docs/bench/demo.json``: ``--json > docs/bench/demo.json``) or the table.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

DEFAULT_SCENES = ("particles", "showcase")
DRAWN = re.compile(r"demo: (\d+) frame\(s\) drawn in ([0-9.]+) s")


def run_demo(scene: str, frames: int, size: str, extra: list[str] | None = None
             ) -> tuple[int, float, str]:
    """Frames drawn, wall seconds (as the demo printed them) and the renderer line."""
    cmd = [sys.executable, "-m", "noisefx", "demo", scene, "--no-panel", "--no-reload",
           "--quit-after", str(frames), "--size", size, *(extra or [])]
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        xvfb = shutil.which("xvfb-run")
        if xvfb is None:
            raise SystemExit("demo_fps: no display and no xvfb-run")
        cmd = [xvfb, "-a", "-s", "-screen 0 1280x1024x24", *cmd]
    got = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
    found = DRAWN.search(got.stderr)
    if got.returncode != 0 or found is None:
        raise SystemExit(f"demo_fps: {scene}: exit {got.returncode}: "
                         f"{got.stderr.strip().splitlines()[-1:]}")
    return int(found.group(1)), float(found.group(2)), got.stderr


def renderer() -> dict[str, object]:
    """The headless renderer's name and GL version (``noisefx info``: the window's own context
    is the same Mesa driver under Xvfb)."""
    got = subprocess.run([sys.executable, "-m", "noisefx", "info"], capture_output=True,
                         text=True, timeout=120)
    fields = dict(re.split(r"\s{2,}", line.strip(), maxsplit=1)
                  for line in got.stdout.splitlines() if re.search(r"\S\s{2,}\S", line))
    return {"renderer": fields.get("renderer", "?"), "gl_version": fields.get("GL version", "?")}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenes", nargs="*", default=list(DEFAULT_SCENES), metavar="SCENE")
    p.add_argument("--timed", type=int, default=100, metavar="N",
                   help="frames timed (default 100)")
    p.add_argument("--warm", type=int, default=20, metavar="N",
                   help="frames of the short run (default 20)")
    p.add_argument("--size", default="640x360", metavar="WxH", help="window size (default 640x360)")
    p.add_argument("--demo-arg", action="append", default=[], metavar="A",
                   help="an argument for the demo (repeat; e.g. --demo-arg=--budget-ms "
                   "--demo-arg=100)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    rows = []
    for scene in args.scenes:
        n0, t0, _ = run_demo(scene, args.warm, args.size, args.demo_arg)
        n1, t1, _ = run_demo(scene, args.warm + args.timed, args.size, args.demo_arg)
        fps = (n1 - n0) / (t1 - t0) if t1 > t0 else float("nan")
        rows.append({"scene": scene, "size": args.size, "frames": n1 - n0,
                     "seconds": round(t1 - t0, 3), "fps": fps,
                     "ms_per_frame": 1000.0 / fps if fps > 0 else None})
        print(f"demo_fps: {scene}: {fps:.1f} fps", file=sys.stderr)
    lines = ["| scene | size | frames timed | seconds | fps | ms per shown frame |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['size']} | {r['frames']} | {r['seconds']:.1f} | "
              f"{r['fps']:.1f} | {r['ms_per_frame']:.0f} |" for r in rows]
    table = "\n".join(lines)
    if not args.json:
        print(table)
        return 0
    argv = ["tools/demo_fps.py", *sys.argv[1:]]
    print(json.dumps({"bench": "demo", "command": shlex.join(argv),
                      "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "backend": "glfw (Xvfb)",
                      **renderer(), "cpu_count": os.cpu_count(), "scenes": rows,
                      "table": table}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
