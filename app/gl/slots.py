"""Texture units and uniform-block binding points, allocated by name in one place.

A program's samplers and uniform blocks name a texture unit / a binding point; two users that
pick the same number by hand silently overwrite each other's bindings. :class:`Slots` hands out
one stable number per name instead (allocated on first ask, the same number on every later
ask), so the noise bindings (:mod:`noisefx.noise.bindings`), the noise samplers and the render
passes of one context share a single table and never collide. No other module writes a literal
unit or binding number.

Limits: ``GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS`` and ``GL_MAX_UNIFORM_BUFFER_BINDINGS`` when made
with :meth:`Slots.for_context`, else the constructor's (conservative defaults 16 and 36: every
GL 4.x driver has at least that many). moderngl binds a texture to
``ctx.default_texture_unit`` (the last fragment unit) whenever it creates or writes one, which
would unbind whatever sat there: :meth:`Slots.for_context` reserves that unit.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

DEFAULT_TEXTURE_UNITS = 16
DEFAULT_UNIFORM_BINDINGS = 36


class SlotsExhaustedError(RuntimeError):
    """Every texture unit (or uniform binding point) the GL limit allows is taken."""


class Slots:
    """Name -> texture unit and name -> uniform-block binding point, stable per name."""

    def __init__(self, texture_units: int = DEFAULT_TEXTURE_UNITS,
                 uniform_bindings: int = DEFAULT_UNIFORM_BINDINGS, *,
                 reserved_units: Iterable[int] = ()) -> None:
        if texture_units < 1 or uniform_bindings < 1:
            raise ValueError(f"limits must be positive, got {texture_units} texture units and "
                             f"{uniform_bindings} uniform bindings")
        self.max_texture_units = int(texture_units)
        self.max_uniform_bindings = int(uniform_bindings)
        self.reserved_units = frozenset(int(u) for u in reserved_units)
        self._units: dict[str, int] = {}
        self._bindings: dict[str, int] = {}
        self._storage: dict[str, int] = {}

    @classmethod
    def for_context(cls, ctx: Any) -> Slots:
        """Limits read from ``ctx.info`` (defaults where a key is missing); moderngl's own
        ``default_texture_unit`` reserved."""
        info = getattr(ctx, "info", {}) or {}
        units = int(info.get("GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS", DEFAULT_TEXTURE_UNITS))
        bindings = int(info.get("GL_MAX_UNIFORM_BUFFER_BINDINGS", DEFAULT_UNIFORM_BINDINGS))
        reserved = getattr(ctx, "default_texture_unit", None)
        return cls(units, bindings, reserved_units=() if reserved is None else (reserved,))

    def texture_unit(self, name: str) -> int:
        """The texture unit for ``name`` (allocated on first ask); raises
        :class:`SlotsExhaustedError`."""
        if name not in self._units:
            taken = set(self._units.values()) | self.reserved_units
            free = next((u for u in range(self.max_texture_units) if u not in taken), None)
            if free is None:
                reserved = f"; reserved {sorted(self.reserved_units)}" if self.reserved_units \
                    else ""
                raise SlotsExhaustedError(
                    f"no texture unit left for {name!r}: all {self.max_texture_units} taken "
                    f"({', '.join(sorted(self._units))}{reserved})")
            self._units[name] = free
        return self._units[name]

    def uniform_binding(self, name: str) -> int:
        """The uniform-block binding point for ``name`` (allocated on first ask); raises
        :class:`SlotsExhaustedError`."""
        if name not in self._bindings:
            if len(self._bindings) >= self.max_uniform_bindings:
                raise SlotsExhaustedError(
                    f"no uniform buffer binding left for {name!r}: all "
                    f"{self.max_uniform_bindings} taken ({', '.join(sorted(self._bindings))})")
            self._bindings[name] = len(self._bindings)
        return self._bindings[name]

    def storage_binding(self, name: str) -> int:
        """The shader-storage-block binding point for ``name`` (allocated on first ask; GL 4.3
        guarantees 8 per stage, far more than our passes use)."""
        if name not in self._storage:
            self._storage[name] = len(self._storage)
        return self._storage[name]

    def table(self) -> dict[str, int]:
        """Everything allocated so far: ``"texture:<name>"`` -> unit and
        ``"uniform:<name>"`` / ``"storage:<name>"`` -> binding point, in allocation order."""
        return {**{f"texture:{n}": u for n, u in self._units.items()},
                **{f"uniform:{n}": b for n, b in self._bindings.items()},
                **{f"storage:{n}": b for n, b in self._storage.items()}}
