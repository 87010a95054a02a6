"""The particles pass: transform-feedback particles through a grid fluid and a curl-noise
vortex field, kept out of the occluders (paper section 5)."""
