"""snapfit.models."""
