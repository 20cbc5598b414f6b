"""Checks shared by the configuration dataclasses: one message format for every field.

A failed check raises :class:`~walker.errors.FieldError` with the field's name, so the
scenario parser can name the key at fault (``walk.com_height_m``) and the allowed range.
"""

from __future__ import annotations

import math

from walker.errors import FieldError


def require(ok: bool, key: str, message: str) -> None:
    """Raise :class:`FieldError` for ``key`` unless ``ok``."""
    if not ok:
        raise FieldError(key, message)


def check_range(
    key: str,
    value: float,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> None:
    """Raise unless ``value`` is a finite number inside the interval given by the bounds.

    Args:
        key: The field's name, for the message.
        value: The value to check.
        low: Lower bound, or ``None`` for none.
        high: Upper bound, or ``None`` for none.
        low_open: Exclude ``low`` itself.
        high_open: Exclude ``high`` itself.
        unit: The unit, for the message (``"s"``, ``"m"``).

    Raises:
        FieldError: ``"got 0.3 m; allowed [0.6, 0.76] m"``.
    """
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    opening = "(" if low_open or low is None else "["
    closing = ")" if high_open or high is None else "]"
    interval = f"{opening}{lo}, {hi}{closing}"
    numeric = isinstance(value, int | float) and not isinstance(value, bool)
    ok = numeric and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value < high if high_open else value <= high
    suffix = f" {unit}" if unit else ""
    shown = f"{value:g}" if numeric else repr(value)
    require(ok, key, f"got {shown}{suffix}; allowed {interval}{suffix}")
