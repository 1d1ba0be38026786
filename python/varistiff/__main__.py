"""``python -m varistiff``: the same entry as ``python -m varistiff.cli``."""

import runpy

runpy.run_module("varistiff.cli", run_name="__main__", alter_sys=True)
