"""Decimation of long logs for plots: per bucket of samples, the samples where each plotted
signal has its minimum and its maximum (a min/max envelope), so a spike or an end-stop hit
of one sample still shows, while a plot of an hour-long run draws a few thousand points."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: Buckets of a decimated plot: about 2 to 4 points per bucket and signal survive.
PLOT_BUCKETS = 1000


def envelope_indices(signals: Sequence[np.ndarray], buckets: int = PLOT_BUCKETS) -> np.ndarray:
    """Sorted sample indices keeping, per bucket of consecutive samples, the first sample
    and the minimum and maximum of every signal in ``signals`` (equal lengths), plus the
    last sample. All indices when there are at most ``4 * buckets`` samples. NaN samples
    are ignored within their bucket (a bucket of only NaN keeps its first sample)."""
    n = len(signals[0]) if signals else 0
    if n <= 4 * buckets:
        return np.arange(n)
    k = -(-n // buckets)  # samples per bucket
    full = (n // k) * k
    keep = [np.arange(0, n, k), np.array([n - 1])]
    for y in signals:
        y = np.asarray(y, dtype=float)
        body = y[:full].reshape(-1, k)
        starts = np.arange(0, full, k)
        with np.errstate(invalid="ignore"):
            lo = np.where(np.isnan(body), np.inf, body)
            hi = np.where(np.isnan(body), -np.inf, body)
        keep += [starts + np.argmin(lo, axis=1), starts + np.argmax(hi, axis=1)]
        if full < n:
            tail = y[full:]
            if not np.all(np.isnan(tail)):
                keep += [full + np.array([np.nanargmin(tail), np.nanargmax(tail)])]
    return np.unique(np.concatenate(keep))
