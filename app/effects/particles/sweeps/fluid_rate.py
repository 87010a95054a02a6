"""The fluid-rate study of the particles sweep (``kind = fluid_rate``): what advancing the
grid fluid only every N particle steps (``[particles.fluid] step_every``) costs in error and
saves in ms, on the bundled particles scene's own fluid, emitters and solids.

:func:`noisefx.effects.particles.fluid_rate.fluid_rate_rows`: a 1 s warm-up, then 2 s
(--quick 1 s) at each rate against the scene's fluid at every step with half the step. The
goal row reads a rate as safe where its errors (the seen field's, the time-mean field's and
the kinetic energy's) stay within :data:`SAFE_FACTOR` times the scene's own step's (rate 1
against dt / 2; for the energy at least :data:`SAFE_ENERGY`).
"""

from __future__ import annotations

import math
from typing import Any

from noisefx.effects.particles.fluid_rate import fluid_rate_rows
from noisefx.effects.particles.particles import fluid_sources
from noisefx.effects.particles.sweeps.common import FRAME_DT, goal_row, rows_of_kind
from noisefx.passes.study import Case, Row, Session

RATES = {False: (1, 2, 3, 4), True: (1, 2)}
STEPS = {False: 60, True: 30}            # particle steps of 1/30 s after the warm-up
SAFE_FACTOR = 2.0                        # a rate's errors within 2x the scene step's own
SAFE_ENERGY = 0.05                       # the energy: at least 5 % allowed


def cases(quick: bool) -> list[Case]:
    """One row per rate."""
    return [Case(f"fluid rate: every {n} step{'s' if n > 1 else ''}",
                 {"kind": "fluid_rate", "rate": n})
            for n in RATES[quick]]


def goal_cases() -> list[Case]:
    return [Case("GOAL fluid rate", {"kind": "goal", "field": "fluid_rate"})]


def measured(session: Session) -> list[dict[str, Any]]:
    """:func:`fluid_rate_rows` for every rate, once per run."""
    def make() -> list[dict[str, Any]]:
        q = session.quick
        scenes = session.need_scenes()
        config = scenes.load("particles")
        scene = config.passes["particles"]
        build = session.build_context("particles")
        try:
            return fluid_rate_rows(build, scene.fluid, fluid_sources(scene), RATES[q],
                                   steps=STEPS[q], warm_steps=30, dt=FRAME_DT,
                                   repeats=1 if q else 5,
                                   solids=scenes.services(config).solids,
                                   origin=scene.origin)
        finally:
            build.res.release()
    return session.cached("fluid_rate", make)


def row(session: Session, case: Case) -> Row:
    """One rate: the seen field's error, the statistics' and the ms per particle step (not
    plotted: the sweep's axes are the convergence rows' seconds and metres)."""
    s = dict(case.settings)
    got = next(r for r in measured(session) if r["rate"] == s["rate"])
    return Row(case.label, s, math.nan, math.nan,
               {"rel_rms": got["rel_rms"], "mean_rel": got["mean_rel"],
                "ke_ratio": got["ke_ratio"], "ms": got["ms_per_step"]})


def safe(rate: Row, own: Row) -> bool:
    """Whether ``rate``'s errors stay within SAFE_FACTOR x ``own``'s (rate 1's), its energy's
    too (|ratio - 1|, with SAFE_ENERGY allowed however close rate 1 came)."""
    energy = max(SAFE_FACTOR * abs(own.extra["ke_ratio"] - 1.0), SAFE_ENERGY)
    return (all(rate.extra[k] <= SAFE_FACTOR * own.extra[k] for k in ("rel_rms", "mean_rel"))
            and abs(rate.extra["ke_ratio"] - 1.0) <= energy)


def goal(session: Session, case: Case) -> Row:
    """Which rates are safe on the scene's plume; holds when rate 1 is (the measure is sane:
    the scene's own step against dt / 2)."""
    rows = sorted(rows_of_kind(session, "fluid_rate"), key=lambda r: r.settings["rate"])
    want = (f"a rate is safe where its errors (the seen field, the time-mean field, the "
            f"energy) stay within {SAFE_FACTOR:g}x the scene step's own (rate 1 against dt / "
            f"2; the energy within {SAFE_ENERGY:.0%} at least)")
    if not rows or rows[0].settings["rate"] != 1:
        return goal_row(case, f"{want}: no rate-1 row", None)
    own = rows[0]
    ok = [r.settings["rate"] for r in rows if safe(r, own)]
    parts = [f"every {r.settings['rate']}: {r.extra['rel_rms']:.1%} seen, "
             f"{r.extra['mean_rel']:.1%} mean, energy x{r.extra['ke_ratio']:.2f}, "
             f"{r.extra['ms']:.1f} ms/step" for r in rows]
    verdict = "safe: every " + ", ".join(map(str, ok))
    return goal_row(case, f"{want}. {verdict}. " + "; ".join(parts), bool(ok) and ok[0] == 1
                    and not math.isnan(own.extra["rel_rms"]))
