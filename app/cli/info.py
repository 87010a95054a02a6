"""``noisefx info``: the backend, renderer, GL version and the limits the passes depend on."""

from __future__ import annotations

import argparse
import json

from noisefx.cli.common import add_backend
from noisefx.gl.context import create_headless, gl_limits


def add_parser(sub: argparse._SubParsersAction) -> None:
    info = sub.add_parser("info", help="renderer, GL version and limits",
                          description="Print the backend, renderer, GL version and the limits "
                          "the passes depend on.")
    info.add_argument("--json", action="store_true", help="print JSON")
    add_backend(info)


def run(args: argparse.Namespace) -> int:
    gl = create_headless(args.backend)
    try:
        ctx = gl.ctx
        report = {
            "backend": gl.backend,
            "renderer": gl.renderer,
            "vendor": ctx.info["GL_VENDOR"],
            "gl_version": gl.version,
            "version_code": ctx.version_code,
            "limits": gl_limits(gl),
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
    return 0
