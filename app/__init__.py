"""noisefx: GPU Perlin/simplex noise and the real-time effects built on it."""

__version__ = "0.2.0"
