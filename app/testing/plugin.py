"""The noisefx pytest plugin (placeholder while the module is written)."""
