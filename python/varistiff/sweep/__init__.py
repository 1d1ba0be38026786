"""Parameter sweeps on Dask (docs/sweeps.md): study files (:mod:`.study`), the engine
(:mod:`.engine`), the output directory (:mod:`.store`) and the summary plot (:mod:`.plot`);
:mod:`.in_process` runs a study's chunks in this process (no cluster).

    from varistiff.sweep import load_study, run_sweep
    result = run_sweep(load_study("study.toml"), "out", workers=2)

The names below are imported on first use, so that the in-process path (``varistiff
robustness``) needs neither pyarrow nor dask.
"""

from importlib import import_module

_NAMES = {
    "SweepInterrupted": ("engine", "SweepInterrupted"),
    "SweepResult": ("engine", "SweepResult"),
    "run_sweep": ("engine", "run_sweep"),
    "Study": ("study", "Study"),
    "StudyError": ("study", "StudyError"),
    "load_study": ("study", "load"),
    "loads_study": ("study", "loads"),
}

__all__ = sorted(_NAMES)


def __getattr__(name: str):
    if name not in _NAMES:
        raise AttributeError(f"module 'varistiff.sweep' has no attribute {name!r}")
    module, attr = _NAMES[name]
    value = getattr(import_module(f"varistiff.sweep.{module}"), attr)
    globals()[name] = value
    return value
