"""Ctrl-C (SIGINT) handling shared by long runs, sweeps and the CLI.

A long run or a sweep takes the first SIGINT over as a request to stop (it keeps what it
computed) and raises ``KeyboardInterrupt`` on a second one. It does so only over Python's
default handler or over :func:`remembering_handler` (the CLI's), never over a user's own.
"""

from __future__ import annotations

# _signal: the C functions under the signal module, whose wrappers turn every handler into
# an enum (15 us of a 1 ms run's call, docs/performance.md); the handlers are the same
import _signal
import signal
import threading
from collections.abc import Callable


class Seen:
    """Whether a SIGINT arrived since :func:`reset` (any of the handlers here sets it)."""

    flag = False


def reset() -> None:
    """Forgets an earlier SIGINT (the CLI calls it at the start of each command)."""
    Seen.flag = False


def remembering_handler(_signum, _frame) -> None:
    """Python's default (raise ``KeyboardInterrupt``) that also remembers the signal: an
    extension interrupted inside its C code may turn the interrupt into another error
    (matplotlib: "Invalid affine transformation matrix"), which is then still an interrupt."""
    Seen.flag = True
    raise KeyboardInterrupt


def _replaceable(handler) -> bool:
    return handler is signal.default_int_handler or handler is remembering_handler


class FirstSigintStops:
    """While the block runs (main thread only), the first SIGINT sets ``hit`` and calls
    ``on_first`` instead of raising wherever Python happens to be (half-way through a
    streamed segment, inside a Dask finalizer that would swallow it); a second raises."""

    def __init__(self, on_first: Callable[[], None] | None = None) -> None:
        self.hit, self._old, self._on_first = False, None, on_first

    def _handler(self, signum, frame) -> None:
        Seen.flag = True
        if self.hit:
            raise KeyboardInterrupt
        self.hit = True
        if self._on_first is not None:
            self._on_first()

    def __enter__(self) -> FirstSigintStops:
        if threading.current_thread() is threading.main_thread():
            if _replaceable(_signal.getsignal(_signal.SIGINT)):
                self._old = _signal.signal(_signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        if self._old is not None:
            _signal.signal(_signal.SIGINT, self._old)
