"""Hydra config groups (YAML). Their structured schemas: ``snapfit.schemas``."""
