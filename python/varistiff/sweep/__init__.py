"""Parameter sweeps on Dask (docs/sweeps.md): study files (:mod:`.study`), the engine
(:mod:`.engine`), the output directory (:mod:`.store`) and the summary plot (:mod:`.plot`).

    from varistiff.sweep import load_study, run_sweep
    result = run_sweep(load_study("study.toml"), "out", workers=2)
"""

from varistiff.sweep.engine import SweepInterrupted, SweepResult, run_sweep
from varistiff.sweep.study import Study, StudyError
from varistiff.sweep.study import load as load_study
from varistiff.sweep.study import loads as loads_study

__all__ = [
    "Study", "StudyError", "SweepInterrupted", "SweepResult", "load_study", "loads_study",
    "run_sweep",
]
