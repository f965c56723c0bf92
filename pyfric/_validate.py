"""Argument checks shared by every public function.

Each check raises ``ValueError`` naming the argument and the allowed range,
so that nothing invalid ever reaches a compiled kernel.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = [
    "integer",
    "real",
    "real_array",
    "status_error",
]


def integer(name: str, value, *, minimum: int | None = None) -> int:
    """Return ``value`` as int; it must be an integer (not a float, not bool)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (numbers.Integral, np.integer)
    ):
        raise ValueError(
            f"{name} must be an integer"
            + (f" >= {minimum}" if minimum is not None else "")
            + f", got {value!r}"
        )
    value = int(value)
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value}")
    return value


def _range_text(low, high, low_open, high_open) -> str:
    if low is None and high is None:
        return "a finite number"
    if high is None:
        return f"{'>' if low_open else '>='} {low}"
    if low is None:
        return f"{'<' if high_open else '<='} {high}"
    left = "(" if low_open else "["
    right = ")" if high_open else "]"
    return f"in {left}{low}, {high}{right}"


def real(
    name: str,
    value,
    *,
    low=None,
    high=None,
    low_open: bool = False,
    high_open: bool = False,
    allow_inf: bool = False,
) -> float:
    """Return ``value`` as a finite float within the given bounds."""
    allowed = _range_text(low, high, low_open, high_open)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number {allowed}, got {value!r}")
    if np.isnan(x) or (np.isinf(x) and not allow_inf):
        raise ValueError(f"{name} must be finite and {allowed}, got {x}")
    if low is not None and (x < low or (low_open and x == low)):
        raise ValueError(f"{name} must be {allowed}, got {x}")
    if high is not None and (x > high or (high_open and x == high)):
        raise ValueError(f"{name} must be {allowed}, got {x}")
    return x


def real_array(
    name: str,
    value,
    *,
    ndim: int | None = None,
    low=None,
    high=None,
    low_open: bool = False,
    min_size: int = 1,
) -> np.ndarray:
    """Return a float64 copy of ``value``: finite, within bounds, >= min_size."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers")
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-D, got shape {arr.shape}")
    if arr.size < min_size:
        raise ValueError(f"{name} must hold at least {min_size} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite everywhere (found NaN or inf)")
    allowed = _range_text(low, high, low_open, False)
    if low is not None and (np.any(arr < low) or (low_open and np.any(arr == low))):
        raise ValueError(f"{name} must be {allowed} everywhere, min is {arr.min()}")
    if high is not None and np.any(arr > high):
        raise ValueError(f"{name} must be {allowed} everywhere, max is {arr.max()}")
    return arr


def status_error(kernel: str, status: int) -> RuntimeError:
    """The exception for a non-zero kernel status (a bug if validation passed)."""
    return RuntimeError(
        f"pyfric kernel {kernel} returned status {status}; the arguments were "
        "validated, so this is a bug in pyfric: please report it"
    )
