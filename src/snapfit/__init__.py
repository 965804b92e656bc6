"""snapfit: dataset and model-zoo tooling for multimodal snap-fit signatures."""

__version__ = "0.1.0"
