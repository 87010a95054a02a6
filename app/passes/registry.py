"""Section name -> pass class, in drawing order.

The host builds a pass only for a section the scene file contains; nothing else is compiled or
allocated. A new effect adds one line here and one section in ``app/scene/config.py``.
"""

from __future__ import annotations

from app.passes.base import PassFactory
from app.passes.sky import SkyPass

PASSES: dict[str, PassFactory] = {
    "sky": SkyPass,
}
ORDER: tuple[str, ...] = tuple(PASSES)
