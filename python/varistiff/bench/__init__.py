"""``varistiff bench``: the side-by-side comparison with the baselines (``baselines``), the arm
(``arm``), work-precision (``precision``), result exports (``results``) and stepping
(``stepping``) figures.

The package also answers for the former module ``varistiff.bench`` (before the layout by
layer, issue 25): its names resolve in ``varistiff.bench.baselines``."""

from importlib import import_module


def __getattr__(name: str):
    return getattr(import_module("varistiff.bench.baselines"), name)
