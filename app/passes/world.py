"""The world's coordinate range, one source for every point a scene names (camera positions
and targets, solids, fire units, emitters, the particles' origin): +-``WORLD_RANGE`` metres.

Everything is drawn relative to the camera (matrices and offsets in float64, the noise's far
origin split per octave), so the range is not bounded by float32: 1e7 m keeps a 1e-9 relative
float64 step (0.01 um) where the noise's lattice and the landscape's patches still align.
"""

from __future__ import annotations

from noisefx.schema.kinds import Float, Vec

WORLD_RANGE = 1e7                                   # metres, on every axis
POINT = Vec(3, Float(-WORLD_RANGE, WORLD_RANGE))    # a world point (metres)
