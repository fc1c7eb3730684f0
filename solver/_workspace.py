"""Scratch arrays kept from one solver step to the next.

The congestion projection works on a box of about 100,000 points each step, in a dozen
arrays. Fresh ones cost more than the arithmetic on them: each is new memory from the
system, whose pages fault in one by one as a kernel first writes them (about 0.7 ms a
step in all). A :class:`Workspace` hands out views of buffers it keeps, by name; a
buffer is replaced only when a request outgrows it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Workspace"]

#: A replaced buffer is this much larger than the request, so a mat that grows a little
#: each step does not replace it each step.
ROOM = 1.25


class Workspace:
    """Named scratch arrays, reused between calls.

    An array handed out under a name is valid until the next request for that name: a
    caller keeps nothing from one call to the next but copies.
    """

    def __init__(self) -> None:
        self._buffers: dict[tuple[str, type], np.ndarray] = {}

    def empty(self, name: str, shape: tuple[int, ...], dtype: type = float) -> np.ndarray:
        """Return an array of ``shape`` and ``dtype`` holding anything."""
        size = math.prod(shape)
        buffer = self._buffers.get((name, dtype))
        if buffer is None or buffer.size < size:
            buffer = np.empty(int(ROOM * size) + 1, dtype=dtype)
            self._buffers[name, dtype] = buffer
        return buffer[:size].reshape(shape)

    def zeros(self, name: str, shape: tuple[int, ...], dtype: type = float) -> np.ndarray:
        """Return an array of ``shape`` and ``dtype`` filled with zeros."""
        out = self.empty(name, shape, dtype)
        out.fill(0)
        return out
