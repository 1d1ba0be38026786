"""Helpers shared by the CLI sub-commands."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any


def finite_float(name: str):
    """An argparse type that accepts only finite floats, naming the option in its error."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is not a number") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} = {text} is not a finite number")
        return value

    return parse


def fraction(text: str) -> float:
    """A preset fraction in [0, 1]."""
    value = finite_float("--preset")(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"preset = {value} is outside the valid range [0, 1]")
    return value


def _clean(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _clean(obj.tolist())
    return obj


def dumps(obj: Any) -> str:
    """JSON text with non-finite floats made explicit (strict JSON)."""
    return json.dumps(_clean(obj), indent=2, allow_nan=False)
