"""The ``particles`` sweep: integrators and step sizes against position error, a stiff field,
the grid fluid's divergence against pressure iterations and its error at a lower rate - one
module per study - and here its declaration: its cases in order, the columns, how each case
is run (by its study) and the notes of its report.

Issue: "Reference: RK4 at dt/16 over T = 2 s from the same start, in the same field. For Euler
/ RK2 / RK4 x a sweep of dt, record ms per step and mean/max position error; fit the
convergence order (expect ~ 1, 2, 4). A stiff case (high-frequency, high-amplitude vortex
field): Euler without substeps drifts or blows up, the adaptive scheme stays bounded - both in
the table. Also fluid: divergence after projection against iteration count and ms."

- :mod:`~noisefx.effects.particles.studies.common`: the pools, start states and fields the
  studies share;
- :mod:`~noisefx.effects.particles.studies.convergence`: Euler / RK2 / RK4 x dt against RK4
  at dt_min / 16, the fitted orders and their goal;
- :mod:`~noisefx.effects.particles.studies.stiff`: a stiff vortex, no substeps against
  adaptive, and its goal;
- :mod:`~noisefx.effects.particles.studies.fluid`: the fluid's divergence against the
  pressure iterations, and its goal;
- :mod:`~noisefx.effects.particles.studies.fluid_rate`: the fluid advanced every N particle
  steps against every step at half the step, and which rates are safe.

Rows come in this order: the convergence references, the convergence rows (scene field, then
turning), the stiff rows, the fluid rows, the fluid-rate rows, then the goals (orders in the
turning and the scene field, stiff, fluid, fluid rate), which read the rows measured before
them.
"""

from __future__ import annotations

from noisefx.effects.particles.studies import convergence, fluid, fluid_rate, stiff
from noisefx.effects.particles.studies.common import T
from noisefx.effects.particles.studies.convergence import (
    CONVERGENCE_COUNT,
    FIT_POINTS,
    FLOOR_MARGIN,
    TIMING_COUNT,
)
from noisefx.effects.particles.studies.stiff import (
    BOUNDED_ERROR,
    BOUNDED_INDEX,
    STIFF_CFL,
    STIFF_COUNT,
    STIFF_SUBSTEPS,
    STIFF_T,
)
from noisefx.study.harness import Case, Row, Session, Sweep

COLUMNS = ("ms_step", "steps", "mean_err", "max_err", "floor", "fit", "order",
           "err1_mean_lambda", "err1_max_lambda", "dispersion", "nan_respawns",
           "substeps_mean", "substeps_max", "bounded", "max_div", "mean_div", "ms",
           "rel_rms", "mean_rel", "ke_ratio", "goal", "met")
GOALS = {"turning": convergence.goal, "scene": convergence.goal, "stiff": stiff.goal,
         "fluid": fluid.goal, "fluid_rate": fluid_rate.goal}


def cases(quick: bool) -> list[Case]:
    """Every case of the sweep, in the report's order (``quick``: fewer dts and counts)."""
    return [*convergence.reference_cases(), *convergence.cases(quick), *stiff.cases(quick),
            *fluid.cases(quick), *fluid_rate.cases(quick), *convergence.goal_cases(),
            *stiff.goal_cases(), *fluid.goal_cases(), *fluid_rate.goal_cases()]


def run(session: Session, case: Case) -> Row:
    """Measure ``case`` with its study; every row is kept for the goals after it."""
    kind = case.settings["kind"]
    if kind == "convergence":
        row = convergence.row(session, case)
    elif kind == "stiff":
        row = stiff.row(session, case, COLUMNS)
    elif kind == "fluid":
        row = fluid.row(session, case)
    elif kind == "fluid_rate":
        row = fluid_rate.row(session, case)
    else:
        row = GOALS[case.settings["field"]](session, case)
    session.state.setdefault("rows", []).append(row)
    return row


SWEEP = Sweep(
    name="particles",
    doc="particles: Euler/RK2/RK4 x dt against RK4 at dt/16 (convergence orders), a stiff "
        "vortex (no substeps vs adaptive), the fluid's divergence against pressure iterations "
        "and its error at a lower rate",
    cases=cases,
    run=run,
    time_label=f"seconds to simulate T = {T:g} s of the pool (ms per step x T / dt; "
               "200,000 particles, --quick 20,000)",
    error_label="mean position error after T against RK4 at dt_min / 16, metres "
                "(scene vortex field)",
    columns=COLUMNS,
    group_by="integrator",
    needs_gl=True,
    size=lambda quick: (f"{convergence.TIMING_COUNT[quick]:,} particles timed, "
                        f"{convergence.CONVERGENCE_COUNT[quick]:,} for the error"),
    notes=(
        "Every run steps a ParticleSimulation by transform feedback outside a scene "
        "(noisefx.effects.particles.studies.standalone.Standalone; renderer in the header). "
        "Convergence rows "
        f"(`kind = convergence`): {CONVERGENCE_COUNT[False]} particles (--quick "
        f"{CONVERGENCE_COUNT[True]}) uniform in [-1, 1]^3, T = {T:g} s, no substeps, "
        "vortex only; `field` `scene` = the particles scene's vortex, exact (scale 0.6 m, "
        "amplitude 0.7 m/s, 2 octaves; its `grid` bake is left out), `turning` = scale 1 m, "
        "amplitude 0.3 m/s, clock speed 8. "
        "`mean_err` / `max_err`: |x - x_ref| over the particles, metres, against RK4 at "
        "dt_min / 16 (the `reference` row); `floor`: RK4 at dt_min / 8 against it (float32 "
        f"round-off); `fit`: the row is one of the {FIT_POINTS} smallest dts with error >= "
        f"{FLOOR_MARGIN:g} x floor, over which `order` (the least-squares slope of log error "
        "against log dt) was fitted. `ms_step`: median ms of one step of "
        f"{TIMING_COUNT[False]} particles (--quick {TIMING_COUNT[True]}) with that "
        "integrator and field; `seconds` (plotted, scene field only) = ms_step x steps. The "
        "flow noise is C2, its curl C1: RK4's order in the scene field, where particles cross "
        "many noise cells, tends to 3 (see noisefx.effects.particles.studies.convergence); "
        "in the turning field it is 4. "
        "Stiff rows: scale 0.2 m, amplitude 2 m/s (finest wavelength lambda 0.1 m), frame dt "
        f"1/30 s, {STIFF_COUNT[False]} particles (--quick {STIFF_COUNT[True]}) uniform in "
        f"[-1.5, 1.5]^3 for {STIFF_T[False]:g} s (--quick {STIFF_T[True]:g}); `substeps` 1 = "
        f"none, {STIFF_SUBSTEPS} = adaptive (cfl {STIFF_CFL:g}); `err1_*_lambda`: the first "
        "frame's position error against RK4 at dt/16, in lambda; `dispersion`: variance / "
        "mean of the counts in lambda/2 cubes over [-0.5, 0.5]^3 at the end (1 for a "
        "divergence-free flow; the start's is ~1); `substeps_mean` per particle and step; "
        f"`bounded`: one-frame error <= {BOUNDED_ERROR:g} lambda, dispersion <= "
        f"{BOUNDED_INDEX:g}, no NaN respawns. Fluid rows: "
        "noisefx.effects.particles.studies.fluid.divergence_rows on the scene's grid (32 x 48 "
        "x 32 cells over 3.2 x 4.8 x 3.2 m, plume source, 30 warm steps, --quick 10): max / "
        "mean |div u| (1/s) over the fluid "
        "cells after one step with that solver and iteration count from the same state, and "
        "that step's ms (median of 5, --quick 1). Fluid-rate rows "
        "(noisefx.effects.particles.studies.fluid_rate, `fluid.step_every`): the particles scene's "
        "fluid, emitters and ball, 1 s warm-up, then "
        f"{fluid_rate.STEPS[False]} particle steps (--quick {fluid_rate.STEPS[True]}) with "
        "the fluid advanced every `rate` steps and held between, against every step at dt / "
        "2; `rel_rms`: the field the particles see, relative RMS over the "
        "faces and steps; `mean_rel`: the same of the time-mean fields; `ke_ratio`: mean "
        "kinetic energy over the reference's; `ms`: the fluid's ms per particle step. Stiff, "
        "fluid, fluid-rate and goal rows are not plotted."),
)
SWEEPS = (SWEEP,)
