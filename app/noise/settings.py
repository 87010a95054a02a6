"""The shared ``noise`` sub-table of every effect: which function, hash, seed and octaves.

Every pass that evaluates noise declares one field ``noise = setting(..., noise_table(...))``:
the keys, their checks and their documentation are the same everywhere (the generated scene
reference shows the table once); each pass chooses which functions it offers and its own
defaults. Values are validated through :func:`noisefx.noise.params.normalize`, the same function
the GPU sampler and the float64 twins use, so a scene file can only ask for what they accept.

Effects use the pcg hash (back-end 3) by default: it is 3-4x faster than the paper's
permutation texture on CPU rasterizers (texel fetches are dear on llvmpipe) and has no period
below 2^32, and the far-origin path works with it (lattice cells are kept modulo 2^32).
"""

# setting() returns dataclasses.Field objects (like field()); RUF009 cannot see that.

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from noisefx.noise.bindings import noise_params
from noisefx.noise.params import DEFAULT_WEIGHTS, MAX_OCTAVES, NoiseParams, normalize
from noisefx.noise.registry import REGISTRY, get
from noisefx.schema.fields import setting
from noisefx.schema.kinds import Choice, Float, Int, List, Table

FRACTAL_KEYS = ("weights", "lacunarity", "octaves")
TABLE_TITLE = "`noise` sub-table of a pass"
EFFECT_HASH = 3


@dataclass(frozen=True)
class NoiseSettings:
    """The noise an effect evaluates (`[<pass>.noise]`, e.g. `[fire.noise]`), the same table
    in every effect: each pass offers some functions and its own defaults (shown in its row);
    `weights`, `lacunarity` and `octaves` apply to the fractal sums (turbulence, fBm) only, and
    every value is checked by `noisefx.noise.params` like the GPU sampler's and the float64 twins'.
    """

    function: str = setting("simplex3", Choice(tuple(REGISTRY)),
                            "registered noise function (docs/noise.md)")
    hash: int = setting(EFFECT_HASH, Int(1, 3),
                        "hash back-end: 1 permutation texture (the paper's), 2 mod 289, "
                        "3 pcg (fastest on CPU rasterizers)")
    seed: int | None = setting(None, Int(0, 2**32 - 1), "noise seed",
                               default_doc="the pass's seed (from `render.seed` and its name)")
    weights: tuple[float, ...] | None = setting(
        None, List(Float(-16.0, 16.0), 1, MAX_OCTAVES), "octave weights, first = lowest "
        "frequency (fractal sums)", default_doc=f"`{list(DEFAULT_WEIGHTS)}`")
    lacunarity: float | None = setting(None, Float(1.0, 8.0),
                                       "frequency ratio between octaves (fractal sums)",
                                       default_doc="`2.0`")
    octaves: float | None = setting(None, Float(0.0, float(MAX_OCTAVES)),
                                    "octave count, fractional: the last octave fades in "
                                    "(fractal sums)", default_doc="number of weights")
    scale: float = setting(1.0, Float(0.0, 1e6, lo_open=True),
                           "world units per noise lattice unit (the size of the features)")

    def params(self, pass_seed: int, **extra: Any) -> NoiseParams:
        """The validated :class:`NoiseParams` for the far-origin path effects use (seed falls
        back to ``pass_seed``; ``extra``: e.g. ``time`` for flow noise, wrapped in float64 by
        :func:`noisefx.noise.bindings.noise_params` so it stays exact after days)."""
        return noise_params(get(self.function), self._given(pass_seed, extra), far=True)

    def _given(self, pass_seed: int, extra: dict[str, Any]) -> dict[str, Any]:
        fn = get(self.function)
        given: dict[str, Any] = {"seed": pass_seed if self.seed is None else self.seed,
                                 "hash": self.hash, **extra}
        for key in FRACTAL_KEYS:
            value = getattr(self, key)
            if value is not None and key in fn.params:
                given[key] = value
        return given


def noise_table(functions: Sequence[str], **defaults: Any) -> Table:
    """The ``noise`` field kind of a pass: ``functions`` it offers, its defaults (keys of
    :class:`NoiseSettings`; ``function`` defaults to the first offered)."""
    offered = tuple(functions)
    for name in offered:
        get(name)  # KeyError at import for a typo
    default = NoiseSettings(**{"function": offered[0], **defaults})

    def check(obj: NoiseSettings, baseline: NoiseSettings | None = None
              ) -> Iterator[tuple[str, object, str]]:
        # fractal keys on a non-fractal function are an error when the scene gave them: a
        # value that is still the pass's default (``baseline``) came with the pass
        baseline = default if baseline is None else baseline
        if obj.function not in offered:
            yield "function", obj.function, f"one of {', '.join(offered)} for this pass"
            return
        fn = get(obj.function)
        if obj.hash not in fn.hashes:
            yield "hash", obj.hash, f"{obj.function} supports back-ends {fn.hashes}"
            return
        for key in FRACTAL_KEYS:
            value = getattr(obj, key)
            if key not in fn.params and value is not None and value != getattr(baseline, key):
                takers = [n for n in offered if key in get(n).params]
                yield key, value, (f"applies only to the fractal sums "
                                   f"({', '.join(takers) or 'none offered here'}), "
                                   f"not to {obj.function}")
                return
        try:
            normalize(fn, obj._given(0, {}))
        except (TypeError, ValueError) as exc:
            yield "function", obj.function, str(exc)

    problems = list(check(default, NoiseSettings()))
    if problems:
        raise ValueError(f"noise_table defaults: {problems[0]}")
    return Table(NoiseSettings, default, check, doc_title=TABLE_TITLE,
                 note="functions: " + ", ".join(offered))

