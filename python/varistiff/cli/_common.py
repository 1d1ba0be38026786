"""Helpers shared by the CLI sub-commands."""

from __future__ import annotations

import argparse
import math

from varistiff.errors import ParameterError
from varistiff.files.jsonio import dumps

__all__ = ["bounded_int", "dumps", "finite_float", "fraction"]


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


def bounded_int(name: str, lo: int, hi: int):
    """An argparse type that accepts only integers in [lo, hi], naming the option."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is not an integer") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(
                f"{name} = {value} is outside the valid range [{lo}, {hi}]"
            )
        return value

    return parse


def band(text: str | None) -> tuple[float, float] | None:
    """``--band LOW:HIGH`` (Hz) as the observer's band-pass ``(low, high)``, None without it;
    the values' ranges are the :class:`varistiff.Observer`'s to check."""
    if text is None:
        return None
    try:
        low, high = (float(v) for v in text.split(":"))
    except ValueError:
        raise ParameterError(
            f"--band = {text!r} is not LOW:HIGH (Hz, e.g. 0.5:20 or 5:inf)", "--band"
        ) from None
    return (low, high)
