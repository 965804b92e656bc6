"""Hydra config groups. Importing this package registers the structured schemas the YAML
files name in their defaults lists (``snapfit.schemas``)."""

from snapfit.schemas import register

register()
