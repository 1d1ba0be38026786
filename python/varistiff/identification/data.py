"""Measurement tables for identification: reading and validating ``phi, sigma, tau``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from varistiff.errors import ParameterError

REQUIRED = ("phi", "sigma", "tau")
OPTIONAL = ("dphi", "t")


def read_table(source: Any, required=REQUIRED, optional=OPTIONAL, what="data") -> pd.DataFrame:
    """A validated DataFrame from a CSV path or a DataFrame/dict: exactly the ``required``
    columns plus any of ``optional``, every value a finite number."""
    if isinstance(source, (str, Path)):
        try:
            df = pd.read_csv(source)
        except (OSError, ValueError, pd.errors.ParserError) as exc:
            raise ParameterError(f"{what} {source}: cannot be read as CSV ({exc})", what) from None
        label = f"{what} {source}"
    else:
        df = pd.DataFrame(source)
        label = what
    cols = [str(c).strip() for c in df.columns]
    df.columns = cols
    missing = [c for c in required if c not in cols]
    if missing:
        raise ParameterError(
            f"{label}: missing column(s) {', '.join(missing)}: the columns must be "
            f"{', '.join(required)} (optionally {', '.join(optional)})",
            "columns",
        )
    extra = [c for c in cols if c not in required and c not in optional]
    if extra:
        raise ParameterError(
            f"{label}: unknown column(s) {', '.join(extra)}: the columns must be "
            f"{', '.join(required)} (optionally {', '.join(optional)})",
            "columns",
        )
    if len(set(cols)) != len(cols):
        raise ParameterError(f"{label}: a column name is repeated", "columns")
    out = {}
    for c in cols:
        try:
            v = pd.to_numeric(df[c], errors="raise").to_numpy(dtype=float)
        except (ValueError, TypeError):
            raise ParameterError(f"{label}: column {c} holds a non-number", c) from None
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(
                f"{label}: column {c} row {i + 1} is {v[i]} (every value must be finite)",
                c,
                float(v[i]),
            )
        out[c] = v
    return pd.DataFrame(out)


def deflection_rate(df: pd.DataFrame) -> np.ndarray | None:
    """dphi/dt (rad/s): the ``dphi`` column, or the gradient of phi over ``t``."""
    if "dphi" in df:
        return df["dphi"].to_numpy()
    if "t" in df:
        t = df["t"].to_numpy()
        if np.any(np.diff(t) <= 0):
            raise ParameterError("data: column t must be strictly increasing", "t")
        return np.gradient(df["phi"].to_numpy(), t)
    return None
