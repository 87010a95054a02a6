"""Choosing one point per effect under a frame budget (pure: no GL).

Each effect has a table of points, each with its cost (ms per frame it adds) and its error
(image RMSE against the effect's reference render, divided by the effect's reference scale:
the largest error in its table, so every effect's errors lie in [0, 1]). A point is dominated
when another costs no more and errs no more (and is better in one); only the Pareto front is
kept. The choice is a multiple-choice knapsack (Funkhouser & Sequin 1993 select levels of
detail this way under a frame time): exactly one point per effect, the summed error smallest,
the summed cost plus the frame's fixed part (sky, depth copy, output: ``base_ms``) at most
``headroom x budget``. Dynamic programming over cost in steps of ``resolution_ms``: costs are
rounded up, so a choice never exceeds the budget it was checked against.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

HEADROOM = 0.9          # of the budget: what is left covers measurement noise
RESOLUTION_MS = 0.25


@dataclass(frozen=True)
class Option:
    """One measured point of one effect: the values of its knobs, ms, normalised error."""

    point: Mapping[str, Any]
    ms: float
    error: float
    raw_error: float = 0.0          # image RMSE, 8-bit levels (before normalising)


@dataclass(frozen=True)
class Choice:
    """The chosen option per effect, the expected frame time and summed error."""

    options: Mapping[str, Option]
    base_ms: float
    budget_ms: float
    expected_ms: float
    error: float
    fronts: Mapping[str, Sequence[Option]] = field(default_factory=dict)


class BudgetError(ValueError):
    """The budget is below the cheapest choice (one line)."""


def pareto(options: Sequence[Option]) -> list[Option]:
    """The options no other option dominates, cheapest first (ties: the smaller error)."""
    front: list[Option] = []
    for o in sorted(options, key=lambda o: (o.ms, o.error)):
        if not front or o.error < front[-1].error:
            front.append(o)
    return front


def choose(tables: Mapping[str, Sequence[Option]], base_ms: float, budget_ms: float,
           headroom: float = HEADROOM, resolution_ms: float = RESOLUTION_MS) -> Choice:
    """One option per effect of ``tables`` minimising the summed error with
    ``base_ms + sum(ms) <= headroom * budget_ms`` (see the module). Raises
    :class:`BudgetError` when even the cheapest options do not fit."""
    fronts = {name: pareto(opts) for name, opts in tables.items() if opts}
    allowed = headroom * budget_ms - base_ms
    cheapest = base_ms + sum(f[0].ms for f in fronts.values())
    too_little = BudgetError(
        f"budget {budget_ms:g} ms is below the cheapest choice: {cheapest:.1f} ms per frame "
        f"on this renderer, {cheapest / headroom:.1f} ms with the "
        f"{round((1 - headroom) * 100)} % headroom")
    if allowed < 0:
        raise too_little
    bins = math.floor(allowed / resolution_ms + 1e-9)
    # best[c] = (error, picks) with cost bins <= c, effect by effect
    best: list[tuple[float, tuple[int, ...]]] = [(0.0, ())] * (bins + 1)
    names = sorted(fronts)
    for name in names:
        costs = [math.ceil(o.ms / resolution_ms - 1e-9) for o in fronts[name]]
        nxt: list[tuple[float, tuple[int, ...]]] = [(math.inf, ())] * (bins + 1)
        for c in range(bins + 1):
            for k, (cost, o) in enumerate(zip(costs, fronts[name], strict=True)):
                if cost > c:
                    break
                err, picks = best[c - cost]
                if err + o.error < nxt[c][0]:
                    nxt[c] = (err + o.error, (*picks, k))
        best = nxt
    err, picks = best[bins]
    if math.isinf(err):
        raise too_little
    options = {name: fronts[name][k] for name, k in zip(names, picks, strict=True)}
    expected = base_ms + sum(o.ms for o in options.values())
    return Choice(options, base_ms, budget_ms, expected, err, fronts)
