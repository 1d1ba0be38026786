"""The ``varistiff`` command line.

Every sub-command lives in its own module and registers itself through ``add_parser``.
Bad input exits with status 2 and exactly one line on stderr (no traceback).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import warnings
from collections.abc import Sequence

from varistiff import __version__
from varistiff.errors import VaristiffError
from varistiff.sim import interrupts

from . import (
    bench_cmd,
    design_cmd,
    gains_cmd,
    identify_cmd,
    joints_cmd,
    mujoco_cmd,
    optimize_cmd,
    preset_cmd,
    reproduce_cmd,
    robots_cmd,
    robustness_cmd,
    simulate_cmd,
    sweep_cmd,
)

_COMMANDS = (
    joints_cmd,
    preset_cmd,
    simulate_cmd,
    gains_cmd,
    reproduce_cmd,
    bench_cmd,
    robustness_cmd,
    robots_cmd,
    identify_cmd,
    design_cmd,
    sweep_cmd,
    optimize_cmd,
    mujoco_cmd,
)


class UsageError(Exception):
    """A command-line usage error (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, raised rather than printed."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: error: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The ``varistiff`` argument parser with every sub-command registered."""
    parser = _Parser(prog="varistiff", description="Variable stiffness actuator toolkit.")
    # the one version, from the workspace Cargo.toml (compiled into the extension)
    parser.add_argument("--version", action="version", version=f"varistiff {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in _COMMANDS:
        module.add_parser(sub)
    return parser


#: Every character ``str.splitlines`` breaks a line at, and how it is shown instead.
_LINE_BREAKS = {c: repr(c)[1:-1] for c in "\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029"}


def _one_line(exc: BaseException) -> str:
    """The message on one line: a line break inside it (e.g. from a file name the user
    typed, also the rarer ones such as \\x1e that ``splitlines`` knows) is shown escaped,
    so that an error stays exactly one line on stderr."""
    return str(exc).translate(str.maketrans(_LINE_BREAKS))


def _caused_by_interrupt(exc: BaseException) -> bool:
    """Whether Ctrl-C is behind ``exc``: an extension module interrupted in its first import
    (SciPy's pybind11 modules) re-raises the KeyboardInterrupt as an ImportError from it."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


def _warning_line(message, category, *_args, **_kw) -> None:
    """A warning as one line on stderr, ``varistiff: warning: ...`` (no source line)."""
    print(f"varistiff: warning: {_one_line(message)}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    interrupts.reset()
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, interrupts.remembering_handler)
    try:
        status = _main(argv)
        try:  # a reader that closed the pipe (`| head`) shows here, not at interpreter exit
            sys.stdout.flush()
        except BrokenPipeError:
            return _reader_gone()
        return status
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def _reader_gone() -> int:
    """stdout's reader closed the pipe (`varistiff ... | head`): stop quietly with the status
    of a process ended by SIGPIPE, as other Unix tools do, and send what Python still flushes
    at exit to /dev/null."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return 128 + signal.SIGPIPE


def _main(argv: Sequence[str] | None) -> int:
    try:
        args = build_parser().parse_args(argv)
        with warnings.catch_warnings():
            warnings.showwarning = _warning_line
            return int(args.func(args) or 0)
    except UsageError as exc:
        print(_one_line(exc), file=sys.stderr)
        return 2
    except VaristiffError as exc:
        print(f"varistiff: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("varistiff: interrupted", file=sys.stderr)
        return 130
    except MemoryError:  # a result too large to write or plot: one line with the remedies
        print(
            "varistiff: error: out of memory: log fewer samples (--log-rate), stream the "
            "trajectory (--stream) or shorten --duration",
            file=sys.stderr,
        )
        return 2
    except BrokenPipeError:
        return _reader_gone()
    except OSError as exc:  # an output path that cannot be written: bad input, one line
        print(f"varistiff: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug, not bad input: one line, status 1 (VARISTIFF_DEBUG=1: raise)
        if _caused_by_interrupt(exc) or interrupts.Seen.flag:
            print("varistiff: interrupted", file=sys.stderr)
            return 130
        if os.environ.get("VARISTIFF_DEBUG"):
            raise
        print(f"varistiff: internal error: {type(exc).__name__}: {_one_line(exc)}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
