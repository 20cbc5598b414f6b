"""SIGINT and SIGTERM as a flag that the control loop polls between two periods."""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

from walker.control.records import EndReason

_REASONS = {signal.SIGINT: EndReason.SIGINT, signal.SIGTERM: EndReason.SIGTERM}


@contextmanager
def interruption() -> Iterator[Callable[[], EndReason | None]]:
    """Catch SIGINT and SIGTERM while the block runs.

    Yields:
        A function that returns the signal's :class:`EndReason` once one arrived, else
        ``None``. Handlers can only be installed from the main thread; elsewhere the
        block runs with the process's handlers unchanged and the function returns
        ``None``.
    """
    caught: list[EndReason] = []

    def handler(signum: int, frame: FrameType | None) -> None:
        caught.append(_REASONS.get(signal.Signals(signum), EndReason.SIGINT))

    previous: dict[signal.Signals, Any] = {}
    try:
        for sig in _REASONS:
            previous[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread
        pass
    try:
        yield lambda: caught[0] if caught else None
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
