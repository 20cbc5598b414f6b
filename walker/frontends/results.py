"""Small helpers the front ends share to report figures as strict JSON."""

from __future__ import annotations

import math
import statistics
from typing import Any


def json_number(value: Any) -> Any:
    """NaN and infinities as ``None``, so that a result dumps as strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def median(values: list[float]) -> float:
    """The median, or NaN for no values."""
    return float(statistics.median(values)) if values else math.nan
