"""The fire pass: revolved flame profiles ray marched through 4D turbulence (paper section 4)."""
