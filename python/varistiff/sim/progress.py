"""Progress display for long runs: the core releases the GIL, so a helper thread reads the
run's ``RunControl`` and draws a rich bar meanwhile (on stderr, off when not a TTY)."""

from __future__ import annotations

import sys


class SimulationProgress:
    """A progress bar of a running simulation (or batch): simulated time, rate (simulated s
    per wall s) and ETA, read from a ``RunControl``'s period counter by a helper thread
    while the core works (it releases the GIL). Shown on stderr only when stderr is a
    terminal, and only once the run is predicted to last more than ``min_seconds``;
    ``enabled=False`` (``--quiet``) silences it."""

    def __init__(
        self,
        control,
        total_periods: int,
        control_rate: float,
        label: str = "simulating",
        enabled: bool | None = None,
        min_seconds: float = 2.0,
    ) -> None:
        self.control = control
        self.total = max(int(total_periods), 0)
        self.rate = float(control_rate) if control_rate and control_rate > 0 else 1.0
        self.label = label
        self.enabled = sys.stderr.isatty() if enabled is None else bool(enabled)
        self.min_seconds = min_seconds
        self._stop = None
        self._thread = None

    def __enter__(self):
        if self.enabled and self.total > 0:
            import threading

            self._stop = threading.Event()
            self._thread = threading.Thread(target=self._watch, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._thread is not None:
            self._stop.set()
            self._thread.join()

    def predicted_seconds(self, elapsed: float, done: int) -> float:
        """Predicted wall time of the whole run from the progress so far (s)."""
        if done <= 0:
            return float("inf")
        return elapsed * self.total / done

    def _watch(self) -> None:
        import time

        t0 = time.monotonic()
        # decide after a short look whether the run is long enough for a bar
        while not self._stop.wait(0.25):
            elapsed = time.monotonic() - t0
            if elapsed < 0.5:
                continue
            if self.predicted_seconds(elapsed, self.control.periods_done) > self.min_seconds:
                break
            if elapsed > self.min_seconds:
                break
        else:
            return
        self._show()

    def _show(self) -> None:
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        total_s = self.total / self.rate
        with Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            TextColumn("{task.completed:.4g}/{task.total:.4g} s simulated"),
            TextColumn("{task.fields[speed]}"),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=True,
        ) as bar:
            task = bar.add_task(self.label, total=total_s, speed="")
            import time

            t0, d0 = time.monotonic(), self.control.periods_done
            while not self._stop.wait(0.1):
                done = self.control.periods_done
                dt = time.monotonic() - t0
                speed = (done - d0) / self.rate / dt if dt > 0 else 0.0
                bar.update(
                    task, completed=min(done, self.total) / self.rate, speed=f"{speed:.3g} s/s"
                )
