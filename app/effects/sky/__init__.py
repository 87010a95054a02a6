"""The sky pass (background phase): a gradient sky with a sun disc where the light points."""

from noisefx.effects.sky.sky import SPEC, SkyPass, SkySettings

__all__ = ["SPEC", "SkyPass", "SkySettings"]
