"""The interactive window (``noisefx demo``)."""

from noisefx.demo.viewer import DemoOptions, run_demo

__all__ = ["DemoOptions", "run_demo"]
