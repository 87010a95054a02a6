"""``noisefx info``: the backend, renderer, GL version, the limits the passes depend on and
which passes this context can build (each one it cannot, with what it needs)."""

from __future__ import annotations

import argparse
import json

from noisefx.cli.common import add_backend
from noisefx.gl.caps import Capabilities
from noisefx.gl.context import create_headless, gl_limits
from noisefx.scene.registry import active_specs


def add_parser(sub: argparse._SubParsersAction) -> None:
    info = sub.add_parser("info", help="renderer, GL version, limits and the passes it can build",
                          description="Print the backend, renderer, GL version, the limits "
                          "the passes depend on and which passes this context can build (for "
                          "each one it cannot: the GL version, extension or limit it needs).")
    info.add_argument("--json", action="store_true", help="print JSON")
    add_backend(info)


def run(args: argparse.Namespace) -> int:
    gl = create_headless(args.backend)
    try:
        ctx = gl.ctx
        caps = Capabilities.of(ctx)
        passes = {spec.name: "; and ".join(spec.unmet(caps)) or "yes"
                  for spec in active_specs()}
        report = {
            "backend": gl.backend,
            "renderer": gl.renderer,
            "vendor": ctx.info["GL_VENDOR"],
            "gl_version": gl.version,
            "version_code": ctx.version_code,
            "limits": {**gl_limits(gl), **caps.limits},
            "passes": passes,
        }
    finally:
        gl.release()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"backend     {report['backend']}")
    print(f"renderer    {report['renderer']}")
    print(f"vendor      {report['vendor']}")
    print(f"GL version  {report['gl_version']}")
    for name, value in report["limits"].items():
        print(f"{name:<50} {value}")
    built = [name for name, can in passes.items() if can == "yes"]
    print(f"passes      {' '.join(built) or '-'}")
    for name, can in passes.items():
        if can != "yes":
            print(f"cannot      {name}: needs {can}")
    return 0
