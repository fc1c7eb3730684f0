"""The level-set model of floating patches on a pyvista.ImageData (paper section V).

A patch is the region phi <= 0 of a signed distance phi; its edge grows along its normal and
drifts, with land and islands as solid walls.

>>> import numpy as np, solver
>>> domain = solver.Domain(np.zeros((64, 64), dtype=bool), spacing=10.0)
>>> sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(320.0, 320.0, 50.0)]),
...                         growth=0.01, drift=(0.005, 0.0))
>>> sim.advance(3600.0)  # doctest: +SKIP

Choices, and why:

- Transport is semi-Lagrangian (equation 5) with a Catmull-Rom bicubic interpolation by
  default: third order, one pass over a 4 x 4 stencil, and no extra arrays (BFECC would
  need three passes and two more full-grid arrays for a similar order). The paper's
  bilinear scheme stays available (``scheme="bilinear"``); it loses about 12 % of a
  notched disc's area in one rigid turn where the cubic loses under 1 %.
- The backtrace is split: through the drift with the midpoint rule (second order in time,
  the drift callable sampled at mid-step), then through the growth velocity where the
  point came from, also midpoint. A growing patch drifted far in one step so stays exact.
- Reinitialisation measures each point's exact distance to the marching-squares segments
  of the front (a numba scatter from the crossed cells, so its cost follows the front).
  It keeps the sub-cell position of the front; it runs only when the mean of
  ``||grad phi| - 1|`` near the front exceeds 0.1, because every reinitialisation rounds
  sharp corners a little.
- Walls: the paper's rule (zero velocity inside the solid, the wall-normal component
  mirrored on its boundary points). phi is extended into the solid for the normal, but
  the transport reads land as clear water, so a shore never emits a patch; a patch
  pushed onshore is held (slides along the shore, never leaves through it), one drifted
  offshore leaves it whole, and backtraces and interpolation keep to their side of
  walls one point thick (straight or diagonal), however long the step.
- Kernels are numba ``@njit(cache=True)``: compiled once, then loaded from the cache.
"""

from __future__ import annotations

from ._distance import reinitialize, seeds_to_phi, signed_distance
from ._domain import Domain
from ._errors import SolverError
from ._simulation import Scheme, Simulation

__all__ = [
    "Domain",
    "Scheme",
    "Simulation",
    "SolverError",
    "reinitialize",
    "seeds_to_phi",
    "signed_distance",
]
