"""Ctrl-C stops the CLI with status 130 and one line, also when it lands in an extension
module's first import, which SciPy's pybind11 modules re-raise as an ImportError from the
KeyboardInterrupt (seen in the CLI fuzz test: "internal error: ImportError:
initialization failed")."""

from __future__ import annotations

import pytest
from varistiff import cli


def _raising(exc: BaseException):
    def run(_args):
        raise exc

    return run


def _import_error_from_interrupt() -> ImportError:
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise ImportError("initialization failed") from ki
    except ImportError as e:
        return e


@pytest.mark.parametrize(
    "exc, status",
    [(KeyboardInterrupt(), 130), (_import_error_from_interrupt(), 130),
     (ImportError("no module"), 1), (RuntimeError("bug"), 1)],
)
def test_interrupt_behind_an_import_error_is_an_interrupt(monkeypatch, capsys, exc, status):
    from varistiff.cli import gains_cmd

    monkeypatch.setattr(gains_cmd, "_run", _raising(exc))  # bound when the parser is built
    monkeypatch.delenv("VARISTIFF_DEBUG", raising=False)
    assert cli.main(["gains", "--joint", "vs_joint", "--preset", "0.5"]) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert ("interrupted" in err[0]) == (status == 130), err
