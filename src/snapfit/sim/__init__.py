"""snapfit.sim."""
