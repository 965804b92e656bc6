"""snapfit.viz."""
