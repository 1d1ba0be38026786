"""The signal dispositions of a child process the tests start and interrupt (no test
here: importing it defines no Hypothesis test, so it may be imported inside one)."""

from __future__ import annotations

import signal


def default_sigint() -> None:
    """In the child: SIGINT and SIGQUIT at their defaults, as a shell starts a program. A
    child inherits ignored signals, and a pytest worker has them ignored for a moment
    whenever some thread of it runs C's system() (an orphan of a failed run showed SigIgn
    with exactly SIGINT, SIGQUIT, SIGPIPE and SIGXFSZ); the child would then never see the
    Ctrl-C the test sends."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGQUIT, signal.SIG_DFL)
