"""The landscape sweep's look rows: what the soft sun shadows (``[landscape.shadows]``) and the
aerial perspective (``[landscape.aerial]``) cost and change.

The view: the sweep's (the bundled ``landscape`` flight at its frame) with the showcase_day's
settings for them (shadows soft, 12 steps over 5 octaves; aerial 0.5). Three variants - both
off (the previous default), shadows on, shadows and aerial on - are built side by side and
rendered in turn, round after round (each round starting one variant later), so the
machine's load falls on each alike; each row's
time is the landscape pass's median ms (wall clock around ``ctx.finish()``), its error the
image's RMS difference to the variant with both off (8-bit levels, ``rmse``), beside the
largest (``max_levels``) and the time against off (``time_ratio``).
"""

from __future__ import annotations

import contextlib
import math
import statistics
from typing import Any

import numpy as np

from noisefx.schema.override import Override
from noisefx.study.harness import Case, Row, Session

VARIANTS = (
    ("look: shadows and aerial off", (("landscape.shadows.mode", "off"),
                                      ("landscape.aerial.strength", 0.0))),
    ("look: shadows soft", (("landscape.shadows.mode", "soft"),
                            ("landscape.aerial.strength", 0.0))),
    ("look: shadows soft + aerial 0.5", (("landscape.shadows.mode", "soft"),
                                         ("landscape.aerial.strength", 0.5))),
)
SHADOW_KEYS = (("landscape.shadows.steps", 12), ("landscape.shadows.octaves", 5.0))
ROUNDS_FULL, ROUNDS_QUICK = 7, 2


def cases(quick: bool) -> list[Case]:
    """One case: its run returns a row per variant (they are timed together)."""
    return [Case("look", {"kind": "look"})]


def rows(session: Session, base: Any, frame: int) -> list[Row]:
    """The look rows for the sweep's view ``base`` at ``frame`` (interleaved rounds)."""
    configs = [session.with_overrides(base, [Override.at(k, v) for k, v in
                                             (*SHADOW_KEYS, *sets)])
               for _, sets in VARIANTS]
    rounds = ROUNDS_QUICK if session.quick else ROUNDS_FULL
    times: list[list[float]] = [[] for _ in configs]
    images: list[np.ndarray] = []
    with contextlib.ExitStack() as stack:
        hosts = [stack.enter_context(session.host(c)) for c in configs]
        for host in hosts:
            host.collect_stats = True
            host.frame(frame)                   # warm-up: compiles, first draw
            images.append(host.read_rgb())
        for k in range(rounds):
            for j in range(len(hosts)):              # each round starts one variant later
                i = (j + k) % len(hosts)
                hosts[i].frame(frame)
                times[i].append(next(p.ms for p in hosts[i].stats.passes
                                     if p.name == "landscape"))
    off = statistics.median(times[0])
    out = []
    for (label, sets), spent, image in zip(VARIANTS, times, images, strict=True):
        diff = image.astype(np.float64) - images[0].astype(np.float64)
        ms = statistics.median(spent)
        out.append(Row(label, {"kind": "look", **{k: v for k, v in sets}}, ms / 1000.0,
                       math.nan, {"rmse": float(np.sqrt(np.mean(diff * diff))),
                                  "max_levels": float(np.abs(diff).max()),
                                  "time_ratio": ms / off}))
    return out
