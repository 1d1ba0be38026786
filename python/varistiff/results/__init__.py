"""Results: ``SimulationResult`` (``joint``), the one result type of a joint's and a robot's
run (``RobotResult``, in ``robot``, is the same class), the signal buffer and exports,
metrics, decimation and plots.

The package also answers for the former module ``varistiff.results`` (before the layout by
layer, issue 25): ``from varistiff.results import SimulationResult, COLUMNS`` still works."""

from importlib import import_module


def __getattr__(name: str):
    return getattr(import_module("varistiff.results.joint"), name)
