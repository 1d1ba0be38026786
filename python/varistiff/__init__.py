"""varistiff: modelling, simulation and control of variable stiffness actuators."""

from varistiff._core import __version__

__all__ = ["__version__"]
