"""SIGTERM and Ctrl-C as interrupts, held back while VTK calls back into Python.

A run stops on SIGTERM (``timeout``, ``docker stop``, a scheduler) as on Ctrl-C: an
exception unwinds it and everything staged is removed. But the frames' furniture and
arrows are placed by observers that VTK calls during each render, and an interrupt raised
inside such a callback makes VTK's wrapping print "Caught a Ctrl-C within python, exiting
program." and exit at once (status 1, the staging folder left behind). So inside
:func:`held` (around a render) a signal is only noted, and raised when the render returns.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator

__all__ = ["Terminated", "held", "interrupts"]


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived: stop as an interrupt does (everything staged is removed)."""


_held = 0
_pending: type[KeyboardInterrupt] | None = None


def _raise(kind: type[KeyboardInterrupt]) -> None:
    global _pending
    if _held:
        _pending = _pending or kind
        return
    raise kind


def _terminate(signum, frame) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one is enough: clean up in peace
    _raise(Terminated)


def _interrupt(signum, frame) -> None:
    _raise(KeyboardInterrupt)


@contextlib.contextmanager
def interrupts() -> Iterator[None]:
    """Make SIGTERM stop the run like Ctrl-C, and both wait for :func:`held` sections."""
    try:
        previous = {sig: signal.signal(sig, handler)
                    for sig, handler in ((signal.SIGTERM, _terminate),
                                         (signal.SIGINT, _interrupt))}
    except ValueError:  # not the main thread: signals are not ours to handle
        yield
        return
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def held() -> Iterator[None]:
    """Hold SIGTERM and Ctrl-C back until the block is done (VTK calls back into Python)."""
    global _held, _pending
    _held += 1
    try:
        yield
    finally:
        _held -= 1
        if not _held and _pending is not None:
            kind, _pending = _pending, None
            raise kind
