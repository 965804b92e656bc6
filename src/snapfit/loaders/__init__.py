"""snapfit.loaders."""
