"""Reading walker's TOML files (scenarios, sweeps, robot descriptions) within limits.

:func:`load_toml` parses a document and refuses, in one line naming the file and the
dotted key, what no walker file holds and what would crash or hang a reader further on:

* a document over :data:`MAX_BYTES`;
* tables or arrays nested deeper than :data:`MAX_DEPTH` (Python's TOML parser
  recurses, and a few thousand levels exhaust its stack);
* an integer beyond :data:`MAX_INTEGER` in magnitude (it cannot be a float exactly,
  and a 400-digit one overflows the conversion), and a float that is NaN or infinite
  (TOML allows ``nan`` and ``inf``; no walker value is meant to be either);
* an array longer than :data:`MAX_ARRAY`.

The caller names its error type, so a scenario's problems stay a
:class:`~walker.errors.ScenarioError` and a robot description's a
:class:`~walker.errors.DescriptionError`.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from typing import Any

from walker.errors import FileKeyError

MAX_BYTES = 4_000_000
"""The largest TOML document read, bytes (the longest shipped sweep is under 4 kB; a
recorded drive of an hour is under 1 MB)."""
MAX_DEPTH = 16
"""The deepest nesting of tables and arrays (a scenario's deepest is 4)."""
MAX_INTEGER = 2**53
"""The largest integer magnitude: every integer up to it is exactly a float."""
MAX_ARRAY = 100_000
"""The longest array (a recorded drive of an hour holds about 20 000 commands)."""

ErrorType = Callable[[str, str | None, str], FileKeyError]


def load_toml(text: str, path: str, error: ErrorType) -> dict[str, Any]:
    """Parse ``text`` (read from ``path``) and check it against the limits above.

    Raises:
        FileKeyError: Of the type ``error`` builds: invalid TOML, or a value beyond a
            limit, naming the dotted key.
    """
    if len(text) > MAX_BYTES:
        raise error(path, None, f"larger than {MAX_BYTES} bytes; not a walker file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise error(path, None, f"invalid TOML: {err}") from None
    except RecursionError:
        raise error(path, None, f"nested more than {MAX_DEPTH} tables or arrays deep") from None
    except ValueError:  # an integer of more digits than Python converts (4300)
        raise error(path, None, "a number too long to read (over 4300 digits)") from None
    _check(data, path, "", 1, error)
    return data


def _check(value: object, path: str, key: str, depth: int, error: ErrorType) -> None:
    where = key or None
    if isinstance(value, dict | list):
        if depth > MAX_DEPTH:
            raise error(path, where, f"nested more than {MAX_DEPTH} tables or arrays deep")
        if isinstance(value, dict):
            for name, item in value.items():
                _check(item, path, f"{key}.{name}" if key else str(name), depth + 1, error)
            return
        if len(value) > MAX_ARRAY:
            raise error(path, where, f"an array of more than {MAX_ARRAY} items")
        for i, item in enumerate(value):
            _check(item, path, f"{key}[{i}]", depth + 1, error)
    elif isinstance(value, bool):
        return
    elif isinstance(value, int):
        if abs(value) > MAX_INTEGER:
            raise error(path, where, f"integer beyond +-2^53 ({str(value)[:12]}...)")
    elif isinstance(value, float) and not math.isfinite(value):
        raise error(path, where, f"must be a finite number, got {value}")


__all__ = ["MAX_ARRAY", "MAX_BYTES", "MAX_DEPTH", "MAX_INTEGER", "load_toml"]
