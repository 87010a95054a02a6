"""Golden-image testing for anyone's scenes (placeholder while the module is written)."""
